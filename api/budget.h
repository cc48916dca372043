/*
 * budget.h - the size limits of the work one request may ask for, in one
 * table: each limit has a name, a documented default, a daemon flag
 * (crashpulsed --max-population N, ...) and an environment override
 * (CRASHPULSE_MAX_POPULATION=N, read by the daemon and the CLI alike).
 *
 * Limits are checked where a request is parsed, before any work starts
 * (STYLE: every bound checked at the edge), and a request beyond one gets
 * 413 naming the field and the limit.  Precedence: a value set with
 * budget_set (the daemon's flag), else the environment, else the default.
 * Values are set at start-up, before any thread runs, and only read
 * afterwards.  docs/daemon.md "Limits" lists the table.
 */
#ifndef CRASHPULSE_BUDGET_H
#define CRASHPULSE_BUDGET_H

#include "../common/err.h"
#include "../common/strbuf.h"

enum budget_id {
	BUDGET_POPULATION,        /* individuals of a population-based optimiser */
	BUDGET_GENERATION_POINTS, /* population x (generations + 1) */
	BUDGET_EXACT_HV_OBJECTIVES, /* objectives up to which hypervolume is exact */
	BUDGET_SWEEP_SAMPLES,     /* sweep points x samples per run */
	BUDGET_PULSE_SAMPLES,     /* samples of one run (end_time x rate + 1) */
	BUDGET_RESULT_BYTES,      /* bytes stored for one result (pulse.csv) */
	BUDGET_QUEUE,             /* jobs queued (not yet running) at once */
	BUDGET_UPLOAD_BYTES,      /* bytes a test upload unpacks to (counted while inflating) */
	BUDGET_UPLOAD_SAMPLES,    /* samples of one test upload, all channels */
	BUDGET_EVALUATIONS,       /* evaluations one optimisation problem plans */
	BUDGET_JOB_EVALUATIONS,   /* simulations one job of any kind plans */
	BUDGET_SWEEP_POINTS,      /* grid points of one sweep job */
	BUDGET_PREDICT_POINTS,    /* points of one surface prediction request */
	BUDGET_COUNT
};

struct budget {
	const char *name;   /* "population": the flag is --max-NAME, the
			     * environment variable CRASHPULSE_MAX_NAME
			     * (upper case, '-' as '_') */
	long def, lo, hi;   /* default and the range a flag may set */
	const char *doc;    /* one line for --help and docs/daemon.md */
};

extern const struct budget budget_table[BUDGET_COUNT];

/* The limit in force (flag, else environment, else default). */
long budget_get(enum budget_id id);

/* Set a limit (the daemon's flag).  0, or -1 with e (400) when v is
 * outside the row's [lo, hi]. */
int budget_set(enum budget_id id, long v, struct err *e);

/* When flag is "--max-NAME" of a row: set it from val and return 1, or
 * -1 with e when val is not an integer in range; 0 when flag is not a
 * budget flag.  The daemon's flag loop calls it for each argument. */
int budget_flag(const char *flag, const char *val, struct err *e);

/* 0 when value <= the limit; else -1 with e: ERR_TOO_LARGE, the field
 * named, a message giving what was asked, the limit and its flag. */
int budget_check(enum budget_id id, const char *field, double value,
		 struct err *e);

/* The usage lines of every budget flag, for --help. */
void budget_usage(struct strbuf *sb);

#endif
