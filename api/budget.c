/*
 * This file contains the budget table (api/budget.h): the limits of one
 * request's work, their defaults, flags and environment overrides.  The
 * defaults are sized so one request cannot take the daemon's memory or
 * its job worker for hours: the front sort is O(n) memory but O(n^2)
 * time per generation, exact hypervolume is O(n^(m-1) log n).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "budget.h"
#include "../study/sim.h"
#include "sweep.h"

const struct budget budget_table[BUDGET_COUNT] = {
	[BUDGET_POPULATION] = {"population", 10000, 4, 100000,
		"individuals of a population: nsga2, ga, hybrid"},
	[BUDGET_GENERATION_POINTS] = {"generation-points", 2000000, 4, 1000000000,
		"population x (generations + 1) of one speed"},
	[BUDGET_EXACT_HV_OBJECTIVES] = {"exact-hv-objectives", 3, 2, 4,
		"objectives up to which the hypervolume is exact; beyond, a "
		"seeded Monte Carlo estimate"},
	/* the rows stream to the store, so this bounds the work of one
	 * sweep, not its memory: about a day of one core for bl */
	[BUDGET_SWEEP_SAMPLES] = {"sweep-samples", 200000000000L, 1, 1000000000000000L,
		"sweep points x samples of each run"},
	[BUDGET_PULSE_SAMPLES] = {"pulse-samples", SCENARIO_MAX_SAMPLES, 2,
		SCENARIO_MAX_SAMPLES, "samples of one run, end_time_s x "
		"sample_rate_hz + 1"},
	[BUDGET_RESULT_BYTES] = {"result-bytes", 32L << 20, 1024, 1L << 30,
		"bytes of one stored pulse.csv; a larger one is served, not kept"},
	[BUDGET_QUEUE] = {"queue-jobs", 1000, 1, 1000000,
		"jobs waiting to run at once; beyond, 429"},
	/* a test upload is analysed in memory: its unpacked files, then
	 * its samples as doubles; both far below the daemon's memory */
	[BUDGET_UPLOAD_BYTES] = {"upload-bytes", 32L << 20, 4096, 1L << 30,
		"bytes a test upload unpacks to (tar, zip, gzip), counted while "
		"inflating"},
	[BUDGET_UPLOAD_SAMPLES] = {"upload-samples", 4000000, 1000, 100000000,
		"samples of one test upload, all channels together"},
	/* CRASHPULSE_MAX_EVALUATIONS, as before it was a row */
	[BUDGET_EVALUATIONS] = {"evaluations", 2000000, 1, 1000000000000L,
		"evaluations one optimisation problem plans (every speed)"},
	[BUDGET_JOB_EVALUATIONS] = {"job-evaluations", 50000000, 1, 1000000000000L,
		"simulations one job of any kind plans"},
	/* a CLI sweep may go up to the row's hi (SWEEP_MAX_POINTS) */
	[BUDGET_SWEEP_POINTS] = {"sweep-points", 200000, 1, SWEEP_MAX_POINTS,
		"grid points of one sweep job"},
	/* a kriging prediction with its deviation costs O(N^2) for N design
	 * points: 20000 at N = 300 take 0.7 s of one core (bench/surfaces.c) */
	[BUDGET_PREDICT_POINTS] = {"predict-points", 20000, 1, 1000000,
		"points of one surface prediction request (POST /api/v1/jobs/{id}/predict)"},
};

/* 0: not set by a flag. */
static long set_value[BUDGET_COUNT];

/* CRASHPULSE_MAX_ + the name in upper case, '-' as '_'. */
static void env_name(const struct budget *b, char *out, size_t n)
{
	size_t k = (size_t)snprintf(out, n, "CRASHPULSE_MAX_");
	for (const char *c = b->name; *c && k + 1 < n; c++)
		out[k++] = *c == '-' ? '_' : (char)(*c - ('a' <= *c && *c <= 'z' ? 32 : 0));
	out[k] = 0;
}

/* An integer in [lo, hi] from s, or -1 (limits are >= 1). */
static long parse_in_range(const char *s, long lo, long hi)
{
	char *end;
	long v;

	if (!s || !*s)
		return -1;
	errno = 0;
	v = strtol(s, &end, 10);
	return *end || errno || v < lo || v > hi ? -1 : v;
}

long budget_get(enum budget_id id)
{
	const struct budget *b = &budget_table[id];
	char name[64];
	long v;

	if (set_value[id] > 0)
		return set_value[id];
	env_name(b, name, sizeof name);
	v = parse_in_range(getenv(name), b->lo, b->hi);
	return v > 0 ? v : b->def;
}

int budget_set(enum budget_id id, long v, struct err *e)
{
	const struct budget *b = &budget_table[id];

	if (v < b->lo || v > b->hi)
		return err_set(e, ERR_BAD_INPUT, "--max-%s wants an integer in [%ld, %ld]",
			       b->name, b->lo, b->hi);
	set_value[id] = v;
	return 0;
}

int budget_flag(const char *flag, const char *val, struct err *e)
{
	if (strncmp(flag, "--max-", 6))
		return 0;
	for (int i = 0; i < BUDGET_COUNT; i++) {
		const struct budget *b = &budget_table[i];
		long v;
		if (strcmp(flag + 6, b->name))
			continue;
		v = parse_in_range(val, b->lo, b->hi);
		if (v < 0)
			return err_set(e, ERR_BAD_INPUT, "%s wants an integer in [%ld, %ld]",
				       flag, b->lo, b->hi);
		set_value[i] = v;
		return 1;
	}
	return 0;
}

int budget_check(enum budget_id id, const char *field, double value,
		 struct err *e)
{
	const struct budget *b = &budget_table[id];
	long lim = budget_get(id);

	/* NaN is not within the limit either */
	if (value <= lim)
		return 0;
	char env[64];

	env_name(b, env, sizeof env);
	return err_field(e, ERR_TOO_LARGE, field, "'%s': %.6g (%s) is more than the "
			 "limit of %ld (crashpulsed --max-%s N, or %s)", field, value,
			 b->doc, lim, b->name, env);
}

void budget_usage(struct strbuf *sb)
{
	for (int i = 0; i < BUDGET_COUNT; i++) {
		const struct budget *b = &budget_table[i];
		char env[64];
		env_name(b, env, sizeof env);
		strbuf_addf(sb, "  --max-%s N  %s\n      (default %ld; $%s)\n", b->name,
			    b->doc, b->def, env);
	}
}
