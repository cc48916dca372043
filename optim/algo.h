/*
 * algo.h - the optimiser table: one entry per algorithm (redis's command
 * table and models/registry.c are the model) with its name, the objective
 * counts it takes, the problem fields it reads, its default sizes, its cost
 * model and its driver.
 *
 * A driver solves one problem (one speed) on an evaluator and fills a
 * `struct algo_result`; it talks to whoever runs it (study/optimize.c)
 * only through a `struct algo_host`: its own checkpoint state as bytes
 * (common/blob.h, the phase name first), the state to resume from, and
 * progress with the best point or the current front.  Nothing here knows
 * scenarios, metrics by name, JSON or threads beyond the evaluator.
 *
 * Adding an optimiser: its driver in its own optim/ file, one line in
 * algo_table[] (optim/algo.c), its section in docs/optim.md.
 */
#ifndef CRASHPULSE_ALGO_H
#define CRASHPULSE_ALGO_H

#include <stddef.h>
#include <stdint.h>
#include "problem.h"
#include "../common/blob.h"
#include "../common/strbuf.h"

/* The problem fields an algorithm reads (its canonical problem holds
 * exactly these), and what it produces. */
enum {
	ALGO_POPULATION = 1 << 0, /* population, generations */
	ALGO_STARTS = 1 << 1,     /* starts (and the budget is blamed on it) */
	ALGO_LOCAL = 1 << 2,      /* max_iterations of a local search */
	ALGO_STALL = 1 << 3,      /* stall_generations, tolerance, crossover_fraction */
	ALGO_WEIGHTS = 1 << 4,    /* weights: solves the weighted sum */
	ALGO_FRONT = 1 << 5,      /* a Pareto front; takes "front" */
	ALGO_DEFAULT = 1 << 6     /* the default for its objective counts */
};

/* The sizes and options of a run (checked by the caller). */
struct algo_opts {
	int pop, gens, starts, max_iter, stall;
	int local;                  /* the local method (sqp.h SQP_*; 0 auto) */
	int has_x0;                 /* 1: x0 is a known good point (a smooth
				     * schedule's previous design): sqp's
				     * start 0, the first individual of the
				     * GA's and DE's initial population */
	double x0[OPTIM_MAX_VAR];
	double tol, cx;
	uint64_t seed, stream;      /* stream: the speed index */
	int has_ref;
	double ref[OPTIM_MAX_OBJ];  /* stated hypervolume reference, metric units */
	int hv_exact_max;           /* objectives up to which the hypervolume is
				     * exact (beyond: Monte Carlo); 0: always */
};

/* An evaluated point: design, raw outputs from the evaluator's cache. */
struct algo_point {
	double x[OPTIM_MAX_VAR];
	double raw[OPTIM_MAX_RAW];
	int ok;                     /* raw known: evaluated and not failed */
	int feasible;
};

/* One local run (an SQP start, or the polish of a hybrid). */
struct algo_start {
	double x0[OPTIM_MAX_VAR], x[OPTIM_MAX_VAR];
	double objective;           /* metric units; the weighted sum if weighted */
	int feasible;
	char status[32];
	int iterations;
};

/* What a driver found.  Fields a driver does not set stay as
 * algo_result_init left them (none). */
struct algo_result {
	int has_best;
	struct algo_point best;
	int has_front;
	int n_front;
	struct algo_point *front;   /* malloc'd, sorted by the first objective */
	double hypervolume;
	int hv_monte_carlo;         /* 1: hypervolume is a Monte Carlo estimate */
	double ref[OPTIM_MAX_OBJ];  /* metric units */
	int n_starts;
	struct algo_start *starts;  /* malloc'd */
	int generations;            /* -1: none */
	char stop[32];              /* "": none */
	/* a two-phase run: generations/stop/ga_best are the GA phase's */
	int has_polish;
	struct algo_point ga_best;
	struct algo_start polish;
	int n_scales;
	double scales[OPTIM_MAX_OBJ];
};

void algo_result_init(struct algo_result *r);
void algo_result_release(struct algo_result *r);
/* The result as checkpoint bytes, and back (nv variables, nr raw
 * outputs).  algo_result_get: 0, or -1 when the bytes do not fit. */
void algo_result_put(struct strbuf *sb, const struct algo_result *r, int nv,
		     int nr);
int algo_result_get(struct blob_reader *br, struct algo_result *r, int nv,
		    int nr);

/* What a driver may ask of its runner. */
struct algo_host {
	struct optim_eval *ev;
	const struct algo_opts *o;
	/* The checkpoint state to continue from (as save got it), or NULL. */
	const void *resume;
	size_t resume_len;
	/* Save the driver's state; the runner may stop the evaluator then
	 * (a cancel), so a driver checks optim_eval_stopped afterwards. */
	void (*save)(void *ud, const struct strbuf *state);
	/* Progress at generation (or start) gen with the best point (n 1,
	 * front 0) or the current front; borrowed.  force: now, not at most
	 * once a second. */
	void (*report)(void *ud, int gen, const struct algo_point *pts, int n,
		       int front, int force);
	/* Note that the run is at generation gen; 1 when a report would go
	 * out now (a driver builds a costly snapshot only then). */
	int (*report_due)(void *ud, int gen);
	void *ud;
};

struct algo {
	const char *name;
	int min_obj, max_obj;
	unsigned flags;             /* ALGO_* */
	int default_pop, default_gens;
	/* Planned evaluations for one speed. */
	long (*cost)(const struct algo_opts *o, int n_var);
	/* Adjust the problem before the evaluator is made (may be NULL). */
	void (*prepare)(struct optim_problem *p, struct algo_result *out);
	/* Solve: 0, or -1 when the evaluator was stopped. */
	int (*run)(const struct algo_host *h, struct algo_result *out);
};

extern const struct algo algo_table[];
extern const int algo_count;

/* The entry named name, or NULL. */
const struct algo *algo_find(const char *name);
/* The default entry for n objectives (ALGO_DEFAULT), or NULL. */
const struct algo *algo_default(int n_obj);
/* "a, b, c" (sep ", ") or "a or b" of the entries with all of flags
 * that take n objectives (n < 0: any), into out. */
void algo_names(char *out, size_t n, const char *sep, unsigned flags, int n_obj);

/* The stall rule of the population optimisers (ga, de): 1 when the best
 * point (f, cv) improves on the reference (ref_f, ref_cv) by more than tol
 * (relative to the reference's size above 1): less violation while the
 * reference is infeasible, else a feasible point with a lower f. */
int algo_improves(double f, double cv, double ref_f, double ref_cv, double tol);
/* The index of the best of n points (f[i], cv[i]) by optim_better, the
 * first of equals: a population's best (ga, de). */
int algo_best_index(const double *f, const double *cv, int n);

/* The stall state of a population optimiser (ga, de) in a checkpoint:
 * generation, stall count and the reference point (f, cv), in that order
 * (the byte format both have always written). */
void algo_put_stall(struct strbuf *sb, int gen, int stall, double ref_f, double ref_cv);
void algo_get_stall(struct blob_reader *br, int *gen, int *stall, double *ref_f,
		    double *ref_cv);

/* Helpers for drivers. */
/* Fill pt from the cache at x; feasible from cv. */
void algo_point_of(struct optim_eval *ev, const double *x, double cv,
		   struct algo_point *pt);
/* Start a state: the phase name and the evaluator's counters. */
void algo_state_begin(struct strbuf *sb, struct optim_eval *ev,
		      const char *phase);
/* The resume state if it is of this phase: 1 with br after the header
 * and the counters in req/comp, else 0. */
int algo_state_resume(const struct algo_host *h, const char *phase,
		      struct blob_reader *br, long *req, long *comp);
/* A population (points and raw outputs) into a state, and back: the
 * points (n rows, malloc'd) with the cache seeded, or NULL. */
void algo_put_population(struct strbuf *sb, struct optim_eval *ev,
			 const double *x, int n);
double *algo_get_population(struct blob_reader *br, struct optim_eval *ev,
			    int n);

/* Every point of the evaluator's cache into a state, and back (seeded in
 * the same order): 0, or -1 when the state does not fit (nothing seeded). */
void algo_put_cache(struct strbuf *sb, struct optim_eval *ev);
int algo_get_cache(struct blob_reader *br, struct optim_eval *ev);

/* A niche archive: the best points seen, at most max of them, no two
 * closer than d in the unit box (Euclidean distance of (x - lo) / (hi -
 * lo)).  A point offered near a member replaces it when better; a point
 * far from all joins, or replaces the worst when the archive is full and
 * it is better.  What the hybrid polishes: several distinct good
 * candidates of the whole run, not only the last population's best. */
enum { ALGO_ARCHIVE_MAX = 16 };
/* The hybrid's polishes and their niche radius in the unit box. */
enum { HYBRID_POLISH = 3, HYBRID_SCAN = 32, HYBRID_SCAN_POLISH = 2,
       HYBRID_SCAN_ROUNDS = 2 };
#define HYBRID_NICHE 0.1
struct algo_archive {
	int n, max;
	double d;
	double x[ALGO_ARCHIVE_MAX][OPTIM_MAX_VAR];
	double f[ALGO_ARCHIVE_MAX], cv[ALGO_ARCHIVE_MAX];
};
void algo_archive_init(struct algo_archive *a, int max, double d);
void algo_archive_offer(struct algo_archive *a, const struct optim_problem *p,
			const double *x, double f, double cv);
/* The members best first (feasibility first), into order[a->n]. */
void algo_archive_order(const struct algo_archive *a, int *order);
void algo_archive_put(struct strbuf *sb, const struct algo_archive *a, int nv);
/* 0, or -1 when the bytes do not fit (a left empty). */
int algo_archive_get(struct blob_reader *br, struct algo_archive *a, int nv);

/* Cost models shared by the entries. */
long algo_cost_population(const struct algo_opts *o, int n_var);
long algo_cost_local(const struct algo_opts *o, int n_var);

#endif
