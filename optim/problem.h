/*
 * problem.h - an optimisation problem and its evaluator.
 *
 * A problem is a box of variables, a function that maps a point to a
 * vector of raw outputs (for a crash model: every scalar metric of
 * metric_names[]), objectives and constraints that pick raw outputs by
 * index, and per-thread contexts for the function (a struct solver per
 * thread for the models).  optim/ knows nothing of scenarios or JSON: the
 * caller (study/optimize.c, study/surrogate.c, study/external.c) binds variables to scenario
 * fields.
 *
 * Objectives are minimised: f_i = sign_i * raw[obj_raw[i]], sign -1 for a
 * maximised metric (and for every objective of an anti-Pareto front).  A
 * weighted problem has one objective, sum_i w_i sign_i raw_i / scale_i.
 * Constraint j holds when lo_j <= raw[con_raw[j]] <= hi_j (NAN: no
 * bound); its violation is normalised by |bound| (or 1 for a zero bound)
 * so constraints on HIC and on metres weigh alike.
 *
 * The evaluator runs batches of points on a fixed pool of threads and
 * caches every result by the exact bits of the point: a point asked for
 * twice is computed once.  Results do not depend on the number of
 * threads: the function is deterministic, duplicates are resolved before
 * the batch is dispatched, and nothing random happens off the driving
 * thread.
 */
#ifndef CRASHPULSE_PROBLEM_H
#define CRASHPULSE_PROBLEM_H

#include <stdint.h>

enum {
	OPTIM_MAX_VAR = 32,
	OPTIM_MAX_OBJ = 4,
	OPTIM_MAX_CON = 16,
	OPTIM_MAX_RAW = 64
};

/* Total normalised violation below which a point counts as feasible
 * (optim_map reports 0 then): SLSQP ends on active constraints to about
 * this accuracy. */
#define OPTIM_CV_TOL 1e-6

/* A value standing for "failed": the simulation did not run. */
#define OPTIM_FAILED 1e30

struct optim_problem {
	int n_var;
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];
	int n_raw;
	int n_obj;
	int obj_raw[OPTIM_MAX_OBJ];
	double obj_sign[OPTIM_MAX_OBJ];
	int weighted;                     /* 1: one objective, the weighted sum */
	double obj_weight[OPTIM_MAX_OBJ];
	double obj_scale[OPTIM_MAX_OBJ];  /* > 0 */
	int n_con;
	int con_raw[OPTIM_MAX_CON];
	double con_lo[OPTIM_MAX_CON], con_hi[OPTIM_MAX_CON]; /* NAN: none */
	/* 1: an objective or a constraint is not smooth in x (kinks,
	 * jumps: the caller knows, e.g. from the metric table's smooth
	 * column); a local search then goes derivative-free (sqp.h) */
	int nonsmooth;
	/* Raw outputs at x on a thread's context; 0 ok, -1 failed (the
	 * point then counts as infeasible).  Must be deterministic and
	 * thread-safe across distinct contexts. */
	int (*eval)(void *ud, void *tctx, const double *x, double *raw);
	void *(*tctx_new)(void *ud);      /* may be NULL */
	void (*tctx_free)(void *ud, void *tctx);
	void *ud;
};

/* Number of objectives the optimiser sees (1 when weighted). */
int optim_nf(const struct optim_problem *p);

/* n points drawn uniformly inside the bounds into x[n * n_var], from the
 * random stream (seed, stream) -- the initial population of GA and
 * NSGA-II. */
void optim_sample_uniform(const struct optim_problem *p, uint64_t seed,
			  uint64_t stream, int n, double *x);
/* Map raw outputs to objectives f[optim_nf], constraint values g[n_con]
 * (<= 0 holds) and the total violation (sum of positive g).  A failed
 * point gets OPTIM_FAILED everywhere. */
void optim_map(const struct optim_problem *p, const double *raw, int ok,
	       double *f, double *g, double *cv);

struct optim_eval;

/* Called on the driving thread after each batch and, during a long batch,
 * about every tick_s seconds; nonzero return stops the evaluator: later
 * batches return failed points at once and optim_eval_stopped() is 1. */
typedef int (*optim_tick_fn)(void *ud);

/* workers >= 1 threads (the driving thread is one of them).  The problem
 * is copied. */
struct optim_eval *optim_eval_new(const struct optim_problem *p, int workers);
void optim_eval_free(struct optim_eval *ev);
const struct optim_problem *optim_eval_problem(const struct optim_eval *ev);
void optim_eval_set_tick(struct optim_eval *ev, optim_tick_fn fn, void *ud,
			 double tick_s);
int optim_eval_stopped(const struct optim_eval *ev);
/* Stop from the driving thread (as a tick returning nonzero does). */
void optim_eval_stop(struct optim_eval *ev);
/* For long work between batches on the driving thread (a hypervolume):
 * call the tick if it is due, as a batch would.  Returns
 * optim_eval_stopped(). */
int optim_eval_poll(struct optim_eval *ev);

/* Evaluate n points x[i * n_var]: raw[i * n_raw] (may be NULL), f[i * nf],
 * g[i * n_con] (may be NULL), cv[i] (may be NULL). */
void optim_eval_points(struct optim_eval *ev, int n, const double *x,
		       double *raw, double *f, double *g, double *cv);
/* Raw outputs of an evaluated point from the cache: 1 found (ok in *ok),
 * 0 not cached. */
int optim_eval_lookup(struct optim_eval *ev, const double *x, double *raw,
		      int *ok);
/* Put a known result in the cache (a resumed run's population), without
 * counting it. */
void optim_eval_seed(struct optim_eval *ev, const double *x,
		     const double *raw, int ok);

/* The cache in the order it was filled: how many points, and point k
 * (x and raw borrowed until the next evaluation).  A checkpoint that
 * keeps them and seeds them back makes later cache hits, and so the
 * counters, those of an uninterrupted run. */
int optim_eval_n_cached(const struct optim_eval *ev);
void optim_eval_cached(const struct optim_eval *ev, int k, const double **x,
		       const double **raw, int *ok);

/* Points asked for, and points actually computed (cache misses). */
long optim_eval_requested(const struct optim_eval *ev);
long optim_eval_computed(const struct optim_eval *ev);
/* Restore both counters (resume). */
void optim_eval_set_counts(struct optim_eval *ev, long requested,
			   long computed);

/* Feasibility-first comparison of two mapped single-objective points:
 * < 0 when a is better. */
int optim_better(double fa, double cva, double fb, double cvb);

/* x = lo + u (hi - lo), kept in [lo, hi]. */
double optim_clamp(double v, double lo, double hi);

#endif
