/*
 * calibrate.h - fitting model parameters to published responses by
 * weighted least squares (optim/lsq.h), as plain structs: the problem
 * (parsed and validated by api/calibration.c), the run, the result.
 *
 * A problem is a base scenario, variables (fields scenario_set takes,
 * each with bounds and a start) and cases (a speed, fixed fields, and
 * targets).  Target k of a case has the residual
 *     weight (model - value) / scale
 * for a response quantity (study/quantity.h), or for a target pulse
 *     weight rms(body deceleration at the pulse's times - pulse) / scale,
 * one residual whatever the number of rows; with the objective iso18571
 *     weight (1 - R) / scale,
 * R the ISO/TS 18571 rating (signal/iso18571.h) of the body deceleration
 * against the pulse on the run's samples within the pulse's span (SPEC
 * 13), so the fit maximises the rating.  A point the model rejects
 * (a field out of range, curves that break the model's rules) scores
 * CAL_REJECTED, and so does a run that is not valid (models/validity.h)
 * when the problem says require_valid.
 */
#ifndef CRASHPULSE_CALIBRATE_H
#define CRASHPULSE_CALIBRATE_H

#include "sim.h"
#include "study.h"
#include "../optim/lsq.h"
#include "../signal/iso18571.h"

enum { CAL_MAX_VARS = LSQ_MAX_VAR, CAL_MAX_CASES = LSQ_MAX_GROUPS,
       CAL_MAX_TARGETS = LSQ_MAX_RES, CAL_MAX_PULSE_ROWS = 20000,
       CAL_MAX_SETS = 16 };
#define CAL_REJECTED 1e6 /* objective of a point the model rejects */

struct cal_target {
	char quantity[64];               /* a quantity name, or "pulse" */
	double value, weight, scale, tol;
	int has_tol;                     /* tol given: report "within" */
	int pulse_n;                     /* > 0: a target pulse of n rows */
	int cfc;                         /* > 0: the model pulse filtered with
					  * this SAE J211 class first (the
					  * class the target was filtered with) */
	double *pulse_t, *pulse_g;       /* owned (cal_problem_release) */
	int iso18571;                    /* a pulse: 1 - the ISO/TS 18571
					  * rating is the residual */
};

struct cal_case {
	double speed_kmh;
	int n_set;                       /* fields fixed for this case */
	char set_name[CAL_MAX_SETS][64];
	double set_value[CAL_MAX_SETS];
	int n_targets;
	struct cal_target tg[CAL_MAX_TARGETS];
};

struct cal_problem {
	struct scenario base;            /* owned by the caller (api/) */
	int n_vars;
	char var[CAL_MAX_VARS][64];
	double lo[CAL_MAX_VARS], hi[CAL_MAX_VARS], x0[CAL_MAX_VARS];
	int n_cases;
	struct cal_case cs[CAL_MAX_CASES];
	struct lsq_options opt;
	/* The model carries data (a kamal vehicle): a variable naming one of
	 * its first data_rows parameters also writes the scenario's copy of
	 * the data, and the result holds the fitted rows. */
	int has_data;
	int data_rows;
	int require_valid;               /* 1: an invalid run is rejected */
};

/* Free the target pulses (not the base scenario, which api/ owns). */
void cal_problem_release(struct cal_problem *p);

/* The scenario case c runs at variables x (a shallow copy of p->base:
 * never released): the case's speed and fixed fields, the variables.
 * When the model carries data (p->has_data and a base model_data), data
 * (p->base.model->data_size bytes) receives the run's copy of it -- the
 * base's with the variables naming its rows written -- and sc->model_data
 * points at it; else data is not touched (may be NULL).  0, or -1 when
 * the model rejects a value. */
int cal_case_scenario(const struct cal_problem *p, int c, const double *x,
		      struct scenario *sc, double *data);

/* The snapshot of a calibration's progress reports. */
struct cal_snapshot {
	double objective;                /* best so far */
	long evaluations;
};

struct cal_residual {
	double model;                    /* the quantity, or a pulse's RMS error (g) */
	double residual;
	int has_relative;                /* a quantity with a nonzero value */
	double relative_error;           /* (model - value) / |value| */
	int within;                      /* -1 no tolerance, else 0 / 1 */
	int has_rating;                  /* a pulse: its ISO/TS 18571 rating */
	struct iso18571 rating;
};

struct cal_case_result {
	struct cal_residual res[CAL_MAX_TARGETS];
	struct model_inst mi;            /* the run at the fitted values */
	struct metrics mx;
	int valid;                       /* the run at the fitted values */
};

struct cal_result {
	double x[CAL_MAX_VARS];          /* fitted variables */
	double objective;                /* sum of squared residuals there */
	double objective_start;          /* ... at the start */
	long evaluations;
	long invalid_runs;               /* case runs that were not valid */
	int valid;                       /* every case's run at the fit */
	int status;                      /* NLopt's result of the last phase */
	struct cal_case_result *cases;   /* [n_cases], owned */
	/* has_data: the fitted parameter values (n_params, full size, scale
	 * factors not folded in), owned; else NULL */
	double *data;
	double wall_s;
};

void cal_result_init(struct cal_result *r);
void cal_result_release(struct cal_result *r);

/* Fit p with c's workers, reporting progress (snapshot: a struct
 * cal_snapshot) about every second, polling cancellation after every
 * evaluation and checkpointing after every phase; resumes from
 * c->resume when it is a checkpoint of the same problem size.  0 with res
 * filled; -1 with e set: ERR_CANCELLED, ERR_UNUSABLE when the model
 * rejects the start or the fitted values, or the run's own error. */
int cal_run(const struct cal_problem *p, const struct study_ctx *c,
	    struct cal_result *res, struct err *e);
/* The study's runner (study.h): cal_run of a struct cal_problem into a
 * malloc'd struct cal_result (cal_result_free), or NULL with e set. */
void *cal_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e);
void cal_result_free(struct cal_result *r);

#endif
