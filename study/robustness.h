/*
 * robustness.h - a robustness study (SPEC 14): a scenario whose inputs
 * scatter (speed, mass, any parameter or design factor, each with a
 * distribution of optim/uq.h), sampled by Monte Carlo, Latin hypercube or
 * the Saltelli design over a Sobol' sequence, every sample run with the
 * model; per metric the mean, deviation and quantiles, P(metric > max)
 * with its Wilson interval for each limit, and (method sobol) the Sobol'
 * first- and total-order indices of each input with bootstrap intervals.
 *
 * Plain structs in and out; api/robustness.c parses and encodes.  The
 * samples run in blocks over c->workers threads (each its own solver); a
 * checkpoint follows each block and holds the metrics of the samples so
 * far, so a resumed study runs only the samples still missing and ends
 * with the same result.  Progress: done / planned runs after each block.
 *
 * On a surface (on_surface): the rows are the design's, the samples go
 * to the surfaces (one per metric, optim/surface.h), which cost no runs;
 * the statistics are the surfaces', with warnings where samples fall
 * far from the design or predictions outside a metric's physical range.
 *
 * Sample rows: monte-carlo and latin-hypercube, N rows; sobol, N (d + 2)
 * rows (A, B, then AB_1..AB_d; uq_saltelli_design), the statistics and
 * probabilities over the 2N rows of A and B (independent draws of the
 * inputs), the indices over all.  A sample whose value a field does not
 * take, or that the model rejects, is counted failed and left out (a
 * Sobol' row j with any failed run is left out of the indices).
 *
 * With an external solver (has_ext) each row is one run of it
 * (study/external.h: {index} the row, ext.parallel at a time), a run
 * that fails twice a failed sample (its reason the solver's), a metric
 * it does not give NAN.
 */
#ifndef CRASHPULSE_ROBUSTNESS_H
#define CRASHPULSE_ROBUSTNESS_H

#include "external.h"
#include "sim.h"
#include "study.h"
#include "../optim/surface.h"
#include "../optim/uq.h"

enum { ROB_MAX_INPUTS = 16, ROB_MAX_LIMITS = 16, ROB_MAX_RUNS = 200000,
       ROB_BOOTSTRAP = 200, ROB_MAX_KEEP = 8, ROB_MAX_KEPT_ROWS = 20000 };

struct rob_input {
	char field[64];                  /* a field scenario_set takes */
	struct uq_dist d;                /* normal_rel resolved (uq.h) */
};

struct rob_limit {
	int metric;                      /* index into metric_names[] */
	double max;
};

struct rob_problem {
	struct scenario base;            /* owned by the caller (api/) */
	int n_in;
	struct rob_input in[ROB_MAX_INPUTS];
	int samples;                     /* N */
	enum uq_method method;
	uint64_t seed;
	int n_lim;
	struct rob_limit lim[ROB_MAX_LIMITS];
	/* "surface": sample a surface fitted to surface_points runs of the
	 * model (a maximin Latin hypercube over each input's 0.1 %..99.9 %
	 * quantiles, the bounds of a uniform) instead of the model */
	int on_surface;
	enum surf_kind surface;
	int surface_points;
	/* "sample_metrics": the metrics (indices into metric_names[]) whose
	 * value at each sample the result lists beside the inputs' (the
	 * encoder's, api/robustness.c; on a surface the study keeps the
	 * samples and their predictions for it: surf_x, surf_y) */
	int n_keep;
	int keep[ROB_MAX_KEEP];
	/* "evaluator": every run by the external solver (its design file
	 * holds the inputs under their field names) instead of the model;
	 * free_inputs: no built-in model, the inputs are the solver's own
	 * names (base carries the speed only) */
	int has_ext, free_inputs;
	struct ext_spec ext;
};

/* The runs p plans: N, or N (d + 2) for sobol; surface_points on a
 * surface. */
long rob_planned(const struct rob_problem *p);

struct rob_prob {
	double p, ci[2];
	int n;                           /* runs counted */
};

struct rob_result {
	int n_rows, n_metrics;           /* n_metrics: every named metric */
	double *raw;                     /* n_rows * n_metrics, NAN failed */
	double *x;                       /* n_rows * n_in, the inputs' values
					  * of the model's runs (NULL on a
					  * surface) */
	int n_failed, n_invalid;
	char *first_failure;             /* malloc'd reason, or NULL */
	struct uq_stats *stats;          /* n_metrics */
	struct rob_prob prob[ROB_MAX_LIMITS];
	int has_sobol, sobol_rows;       /* rows the indices used */
	struct uq_sobol *sobol;          /* n_metrics * n_in (metric-major) */
	long evaluations;                /* runs made (this and earlier
					  * sessions) */
	/* on a surface: per metric the surface fitted (kind, -1 when it
	 * could not be) and its leave-one-out predicted R^2, the samples it
	 * was asked at, and warnings where it is not to be believed */
	int *fit_kind;
	double *fit_r2_pred;
	int n_samples;
	/* on a surface with sample_metrics (n_keep > 0): the samples' inputs
	 * (n_samples * n_in) and every metric's surface prediction at them
	 * (n_samples * n_metrics, NAN where a surface could not be fitted);
	 * NULL otherwise */
	double *surf_x, *surf_y;
	int n_warn;
	char **warn;
	double wall_s;
	int resumed_at;                  /* rows a checkpoint held, -1 */
};

/* The study's runner (study.h): a struct rob_problem in, a malloc'd
 * struct rob_result out (rob_result_free), or NULL with e set
 * (ERR_CANCELLED). */
void *rob_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e);
void rob_result_free(struct rob_result *r);

#endif
