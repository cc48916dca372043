/*
 * sensitivity.h - a one-at-a-time sensitivity study as plain structs: each
 * factor of a scenario varied by -range..+range percent in steps of step
 * percent around its value, at each of a list of speeds.  The problem is
 * parsed and validated by api/sensitivity.c, which also encodes the runs.
 *
 * The runs are handed to a sink in study order: for each speed the base
 * run, then for each factor its steps from -range to +range.  A step whose
 * value the field does not take, or that the model rejects, reaches the
 * sink with its error and without a run.
 */
#ifndef CRASHPULSE_SENSITIVITY_H
#define CRASHPULSE_SENSITIVITY_H

#include "sim.h"
#include "study.h"

enum { SENS_MAX_FACTORS = 16, SENS_MAX_STEPS = 201, SENS_MAX_SPEEDS = 16 };

struct sens_problem {
	struct scenario base;            /* owned by the caller (api/) */
	int n_f;
	char factor[SENS_MAX_FACTORS][64]; /* fields scenario_set takes */
	double range_pct, step_pct;
	int n_steps;                     /* odd: 2 floor(range / step) + 1 */
	int n_speeds;
	double speed[SENS_MAX_SPEEDS];
};

/* Runs the problem plans (n_steps x factors x speeds, base runs aside). */
long sens_planned(const struct sens_problem *p);

/* One run of the study. */
struct sens_point {
	int speed_i;                     /* index into speed[] */
	int factor_i;                    /* index into factor[], -1: the base run */
	double speed_kmh;
	double step_pct, value;          /* the step and the factor's value */
	const char *error;               /* NULL, or why the step did not run */
};

/* Called for every run; r (borrowed for the call) is NULL when
 * pt->error is set. */
typedef void (*sens_sink)(void *ud, const struct sens_point *pt,
			  const struct sim *r);

/* Run p, handing every run to sink(ud, ...), reporting progress every 8
 * steps (and once at the end: done = planned) and polling cancellation
 * after every run.  *runs gets the count
 * of steps that ran.  0 / -1 with e set: ERR_CANCELLED, or the error of a
 * base run (the study stops: there is nothing to compare with). */
int sens_run(const struct sens_problem *p, const struct study_ctx *c,
	     sens_sink sink, void *ud, long *runs, struct err *e);

/* One run as the study's result keeps it. */
struct sens_row {
	struct sens_point pt;            /* pt.error: malloc'd, or NULL */
	struct metrics mx;               /* the run's (not when pt.error) */
	int valid;
	/* energy_absorbed_pct.NAME of each element (study/quantity.h),
	 * absorbed_ok[k] 1 when it has one */
	double absorbed_pct[MODEL_MAX_ELEMS];
	unsigned char absorbed_ok[MODEL_MAX_ELEMS];
};

struct sens_result {
	long n_rows;
	struct sens_row *rows;           /* in study order, malloc'd */
	long runs;                       /* steps that ran */
};

/* The study's runner (study.h): sens_run of a struct sens_problem with
 * every run kept as a row of a malloc'd struct sens_result
 * (sens_result_free), or NULL with e set. */
void *sens_study_run(const void *problem, const struct study_ctx *c,
		     struct err *e);
void sens_result_free(struct sens_result *r);

#endif
