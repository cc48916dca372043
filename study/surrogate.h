/*
 * surrogate.h - the surrogate study (SPEC 10): an optimisation problem
 * (study/optimize.h) solved on response surfaces.  The design of
 * experiments (optim/doe.h) is evaluated with the real model (or an
 * external solver, study/external.h), a surface (optim/rsm.h) is fitted
 * to each objective and constrained metric, the problem's algorithm runs
 * on the surfaces, and with verify the optimum (or every front point) is
 * run again with the real model.
 *
 * Plain structs in and out; api/surrogate.c parses and encodes.  Progress
 * goes out per design point (study_progress: done / planned real runs,
 * stage 0 the design, 1 the optimisation on the surfaces, 2 the
 * verification; no snapshot); a checkpoint follows each batch of design
 * points (one batch = as many points as the study has workers) and holds
 * the responses so far, so a resumed study runs only the points still
 * missing and ends with the same result.
 */
#ifndef CRASHPULSE_SURROGATE_H
#define CRASHPULSE_SURROGATE_H

#include "optimize.h"
#include "../optim/rsm.h"

enum surr_design { SURR_D_OPTIMAL, SURR_LATIN_HYPERCUBE, SURR_FULL_FACTORIAL };

/* Coordinate-exchange starts of a D-optimal design, and swap trials of a
 * maximin Latin hypercube. */
enum { SURR_DOPT_STARTS = 40, SURR_LHS_ITERS = 20000,
       SURR_MAX_FIT = OPTIM_MAX_OBJ + OPTIM_MAX_CON };

struct surr_spec {
	enum surr_design design;
	int points;                   /* N (d-optimal, latin-hypercube) */
	long long seed;
	int levels[OPTIM_MAX_VAR];    /* full-factorial: per variable;
				       * d-optimal: levels[0], the grid */
	enum doe_model surface;
	int verify;
};

struct ext_spec;
struct surr_remote;
struct surr_result;

struct surr_problem {
	const struct opt_problem *opt;   /* borrowed; n_speed 0 */
	struct surr_spec sp;
	int doe_only;                    /* 1: design and fit only */
	const struct ext_spec *ext;      /* NULL: the built-in model */
	const struct surr_remote *remote;/* NULL: this process runs the
					  * design points */
};

/* The design points run elsewhere (a Slurm job array, api/surrogate_
 * slurm.c): run fills res->raw, res->ok and res->why (malloc'd reasons
 * of failed points, or NULL) of every point 0..res->N-1 of res->x, as
 * surr_eval_range gives them, reporting progress and honouring
 * cancellation through c (its checkpoint too: surr_run checkpoints its
 * own state only once the design is complete).  0, or -1 with e set.
 * Only the design goes out: the surfaces, the optimisation on them and
 * the verification run in the calling process. */
struct surr_remote {
	int (*run)(void *ud, const struct surr_problem *p, struct surr_result *res,
		   const struct study_ctx *c, struct err *e);
	void *ud;
};

/* Number of design points p plans (checked problem). */
int surr_points(const struct surr_problem *p);
/* Real runs p plans: the design, and the verification (one, or the
 * algorithm's population for a front). */
long surr_cost(const struct surr_problem *p);
/* The metrics fitted: each objective's, then each constraint's not
 * already among them, into m[SURR_MAX_FIT]; returns how many. */
int surr_fit_metrics(const struct opt_problem *s, int *m);

struct surr_result {
	int n, N, nr;                 /* variables, design points, raw outputs */
	double *x;                    /* N * n, the variables' units */
	double *u;                    /* N * n, coded */
	double *raw;                  /* N * nr, every metric */
	int *ok;                      /* N: 0 failed (counted infeasible) */
	int n_failed;
	char **why;                   /* N: a failed point's reason (malloc'd,
				       * external solvers), else NULL */
	double d_efficiency;
	int n_fit;
	int fit_metric[SURR_MAX_FIT];
	struct rsm_fit fit[SURR_MAX_FIT];
	int best_doe;                 /* index of the best feasible design
				       * point (one objective), -1 none */
	int has_opt;                  /* the optimisation ran */
	struct algo_result r;         /* on the surfaces: raw = predicted */
	int n_ver;                    /* verified points (best, or front) */
	struct algo_point *ver;       /* malloc'd, the real runs */
	long evaluations;             /* real runs (design + verification) */
	double wall_s;
	int resumed_at;               /* design points a checkpoint held, -1 */
};

/* Run p.  0 with res filled (surr_result_release), or -1 with e set:
 * ERR_CANCELLED when c asked to stop, ERR_UNUSABLE when the surfaces
 * cannot be fitted (too many failed points), ERR_INTERNAL. */
int surr_run(const struct surr_problem *p, const struct study_ctx *c,
	     struct surr_result *res, struct err *e);
void surr_result_release(struct surr_result *res);

/* Raw outputs per design point: every metric, then the run's validity. */
int surr_n_raw(void);
/* Design points first..end-1 of p (the design surr_run makes) evaluated
 * here, workers at a time (an external solver: its "parallel"), into
 * raw[(k - first) * surr_n_raw()], ok[k - first] and why[k - first] (a
 * failed point's reason, malloc'd, or NULL): one shard of a design on an
 * executor (`crashpulse shard`).  0, or -1 with e set. */
int surr_eval_range(const struct surr_problem *p, int first, int end, int workers,
		    double *raw, int *ok, char **why, struct err *e);

/* The design of p in coded units into u (surr_points(p) * n rows);
 * returns its D-efficiency for p's surface. */
double surr_design_coded(const struct surr_problem *p, double *u);

/* The "optimization" study with its strategy: the problem solved
 * directly (opt_run) or, with "strategy": "surrogate", on response
 * surfaces (surr_run; `crashpulse doe`: the design and fit only). */
struct opt_study {
	struct opt_problem opt;
	int surrogate;                   /* 1: the surrogate strategy */
	struct surr_problem sp;          /* surrogate: sp.opt == &opt */
};

struct opt_study_result {
	int surrogate;
	struct opt_result opt;           /* direct */
	struct surr_result surr;         /* surrogate */
};

/* The study's runner (study.h): problem a struct opt_study, the result a
 * struct opt_study_result (opt_study_result_free).  Progress snapshots
 * are struct opt_snapshot (direct; none with the surrogate strategy). */
void *opt_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e);
void opt_study_result_free(struct opt_study_result *r);

#endif
