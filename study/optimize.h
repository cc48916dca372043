/*
 * optimize.h - the optimisation study (SPEC 6): a scenario whose fields
 * `variables` vary inside their bounds, objectives and constraints on its
 * scalar metrics (metric_names[] of models/metrics.h), solved by one
 * algorithm of the optimiser table (optim/algo.h), once per speed.
 *
 * Plain structs in and out: api/optimization.c parses and checks the
 * problem and encodes the result; nothing here knows JSON.  The run talks
 * to its runner through a struct study_ctx: progress with a struct
 * opt_snapshot, cancellation, checkpoints as bytes (common/blob.h: the
 * speeds already solved, the counters, and the algorithm's own state),
 * so a resumed run ends with the same result as an uninterrupted one.
 */
#ifndef CRASHPULSE_OPTIMIZE_H
#define CRASHPULSE_OPTIMIZE_H

#include "sim.h"
#include "study.h"
#include "../optim/algo.h"
#include "../optim/uq.h"

enum { OPT_MAX_SPEEDS = 64, OPT_MAX_POP = 100000, OPT_MAX_CASES = 8 };

/* The load cases of a problem across crashes (struct scenario_case of
 * sim.h): one design serves every case. */

/* What an objective or a constraint reads across the load cases: 0 the
 * metric itself (without load_cases) or its largest value over the cases
 * (with them: "over": "max", the worst case), OPT_OVER_MEAN its mean,
 * c + 1 load case c alone ("hic15@NAME"). */
#define OPT_OVER_MEAN (-1)

struct opt_problem {
	struct scenario base;             /* the fixed part, prepared */
	const struct algo *algo;          /* its entry in algo_table[] */
	int n_var;
	char var[OPTIM_MAX_VAR][64];      /* scenario_set names, sorted */
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];
	int n_obj;
	int obj_metric[OPTIM_MAX_OBJ];    /* index into metric_names[] */
	int obj_max[OPTIM_MAX_OBJ];       /* 1: "-name", maximised */
	double weights[OPTIM_MAX_OBJ];    /* 1 unless the algorithm takes weights */
	int anti;                         /* an anti-Pareto front */
	int n_con;
	int con_metric[OPTIM_MAX_CON];
	double con_min[OPTIM_MAX_CON], con_max[OPTIM_MAX_CON]; /* NAN: none */
	int pop, gens, starts, max_iter, stall;
	int local_method;                 /* optim/sqp.h SQP_*: 0 (auto) unless
					   * "local_method" was given */
	double smoothing;                 /* > 0: also a smooth schedule over
					   * speeds_kmh (opt_result.smooth) */
	double tol, cx;
	long long seed;
	int n_speed;                      /* 0: the scenario's speed only */
	double speeds[OPT_MAX_SPEEDS];
	int has_ref;
	double ref[OPTIM_MAX_OBJ];        /* hypervolume reference, metric units */
	int n_case;                       /* 0: the scenario's own crash */
	struct scenario_case cases[OPT_MAX_CASES];
	int obj_over[OPTIM_MAX_OBJ];      /* 0, OPT_OVER_MEAN or case + 1 */
	int con_over[OPTIM_MAX_CON];
	int adaptive;                     /* 1: also each case's own optimum
					   * (one objective, load cases) */
	int require_valid;                /* 1 (default): a run that is not
					   * valid (models/validity.h) violates
					   * an implicit constraint */
	int free_vars;                    /* 1: no built-in model (an external
					   * solver's study): the variables are
					   * the solver's own names, base only
					   * carries speed_kmh */
	/* "metrics" (issue 24): the metrics each point reports besides its
	 * objectives and constraints (named metrics only); empty (the
	 * default): every metric.  The runs compute only the metric parts
	 * these need (opt_metrics_skip). */
	struct metric_list metrics;
	int hv_exact_max;                 /* exact hypervolume up to this many
					   * objectives, Monte Carlo beyond; 0:
					   * always exact (set from api/budget.h,
					   * not part of the canonical problem) */
	/* Reliability constraints (SPEC 14) in the direct strategy:
	 * constraint rel_con[k] must hold with probability rel_prob[k] under
	 * the scatter of the fields unc_field[] (sorted): a design variable
	 * (unc_var[i] its index) as x (1 + b z) (unc[i] a normal_rel, a
	 * unset), any other field of the scenario by its distribution unc[i]
	 * (resolved around the scenario's value).  Each candidate runs once
	 * as designed (its metrics, objectives and other constraints) and at
	 * rel_samples draws common to every candidate (rel_method, seeded by
	 * seed); the constraint reads the metric's rel_prob quantile over
	 * them (1 - rel_prob against a min).  Each result point is verified
	 * by rel_verify independent Monte Carlo runs (opt_speed.rel). */
	int n_rel;
	int rel_con[OPTIM_MAX_CON];
	double rel_prob[OPTIM_MAX_CON];
	int n_unc;
	char unc_field[OPTIM_MAX_VAR][64];
	int unc_var[OPTIM_MAX_VAR];       /* design variable index, -1: a field */
	struct uq_dist unc[OPTIM_MAX_VAR];
	int rel_samples, rel_verify;
	enum uq_method rel_method;        /* monte-carlo or latin-hypercube */
};

/* Zeroes p, sets the scenario's defaults (scenario_init) and
 * require_valid 1. */
void opt_problem_init(struct opt_problem *p);
/* Whether a point of p reports named metric k (an index into
 * metric_names): always without a "metrics" list, else when k is listed,
 * an objective or a constraint. */
int opt_metric_written(const struct opt_problem *p, int k);
/* The metric parts (models/metrics.h) none of the metrics a point of p
 * reports needs: what its runs leave out (0 without a "metrics" list). */
unsigned opt_metrics_skip(const struct opt_problem *p);
/* The metric parts the search's runs leave out (issue 24): every part
 * the objectives and the constraints do not need.  The points a result
 * reports (best, front, the GA's best) are run again after the search
 * with opt_metrics_skip, so they carry their metrics bit for bit as a
 * full search would; a progress snapshot carries what the search knows
 * (opt_metric_searched). */
unsigned opt_search_skip(const struct opt_problem *p);
/* Whether a progress snapshot's point knows named metric k: reported
 * (opt_metric_written) and of a part the search computes. */
int opt_metric_searched(const struct opt_problem *p, int k);
/* Planned model runs of the whole problem: every speed and load case,
 * a reliability problem's draws and verification runs too. */
long opt_problem_cost(const struct opt_problem *p);
/* The sign the optimiser minimises objective i with: -1 for a maximised
 * metric, and again for an anti-Pareto front. */
int opt_sign(const struct opt_problem *p, int i);

/* One speed's answer (the algorithm's result in r). */
struct opt_speed {
	double speed_kmh;
	struct algo_result r;
	long evaluations;                 /* points asked for */
	long computed;                    /* points simulated (cache misses) */
	/* With load cases, each result point in every case, as `crashpulse
	 * run` of that case gives it: row 0 the best point, row 1 the GA
	 * phase's best (a two-phase run), rows 2.. the front; a row holds,
	 * per case, every metric of metric_names[] then the validity (1 / 0;
	 * -1 and NAN metrics: the run failed).  case_stride doubles a row;
	 * malloc'd, NULL without load cases.  Not checkpointed: opt_run
	 * computes them at its end, after the search. */
	int case_stride;
	double *cases;
	/* With reliability constraints, each result point's verification
	 * (rows as for cases): per constraint P, its Wilson 95 % interval
	 * (lo, hi), the runs and the runs that failed (counted as not met),
	 * over rel_verify scattered runs (OPT_REL_STRIDE doubles each);
	 * malloc'd, NULL without them.  Not checkpointed (as cases). */
	int rel_stride;
	double *rel;
};

enum { OPT_REL_STRIDE = 5 };

/* An adaptive problem's answer for one load case: the design tuned to
 * that case alone (its own solve, the objective read in that case), and
 * the objective in that case at that design and at the passive one. */
struct opt_adapt {
	struct opt_speed sp;
	double own, passive;              /* the objective's metric, its units */
	double gain;                      /* what adapting saves (>= 0 better) */
};

struct opt_result {
	const struct algo *algo;
	int n_adapt;                      /* adaptive: one per load case */
	struct opt_adapt *adapt;          /* malloc'd */
	int per_speed;                    /* 1: the problem gave speeds_kmh */
	int n_speed;
	struct opt_speed *speeds;         /* malloc'd */
	long evaluations, computed;       /* totals */
	double wall_s;                    /* this run and the runs it resumed */
	int resumed_from;                 /* speed index resumed at, -1: fresh */
	/* A smooth schedule (problem smoothing > 0): one entry a speed, in
	 * speed order.  Speed 0's is its optimum; speed j's minimises the
	 * objective (minimised form) plus smoothing * |f_j*| * sum over the
	 * factors of ((x - x_{j-1}) / range)^2, x_{j-1} the smooth design of
	 * speed j - 1 and f_j* speed j's own optimum (speeds[j]). */
	int n_smooth;
	struct opt_speed *smooth;         /* malloc'd */
};

/* The progress snapshot (study_progress.snapshot): the best point so far
 * (front 0, n 1) or the current first front, borrowed. */
struct opt_snapshot {
	int speed_index;
	int front;
	int n;
	const struct algo_point *pts;
};

/* Solve p (checked: api/optimization.c).  0 with res filled (release it
 * with opt_result_release), or -1 with e set: ERR_CANCELLED when c asked
 * to stop, ERR_BAD_INPUT when a speed cannot be set, ERR_INTERNAL. */
int opt_run(const struct opt_problem *p, const struct study_ctx *c,
	    struct opt_result *res, struct err *e);
void opt_result_release(struct opt_result *res);

/* With load cases the raw outputs are: every metric's largest value over
 * the cases (what a point's metrics report: the worst case), the
 * validity of all of them (1 / 0), then one output per objective, then
 * per constraint, that reads a single case or the mean. */

/* Load case c of s with the design x into sc (a shallow copy of s->base:
 * it shares the model data, never release it): the scenario of that case
 * that a point's per-case row ran.  0 / -1 with e set. */
int opt_case_scenario(const struct opt_problem *s, int c, const double *x,
		      struct scenario *sc, struct err *e);
/* Doubles per row of opt_speed.cases: n_case * (metrics + 1). */
int opt_case_stride(const struct opt_problem *s);
/* The per-case row of pt (&sp->r.best, &sp->r.ga_best or a point of
 * sp->r.front), borrowed; NULL when sp has none. */
const double *opt_point_cases(const struct opt_speed *sp,
			      const struct algo_point *pt);

/* The problem an adaptive run solves for load case c alone: s with
 * every objective read in that case (not adaptive). */
void opt_adapt_problem(const struct opt_problem *s, int c, struct opt_problem *q);
/* The verification row of pt (as opt_point_cases), borrowed; NULL when
 * sp has none. */
const double *opt_point_rel(const struct opt_speed *sp,
			    const struct algo_point *pt);
/* The raw output of a point that holds reliability constraint k's
 * fraction of the common draws that met it (its quantile is the slot
 * before the n_rel of these). */
int opt_rel_raw(const struct opt_problem *s, int k);
/* Model runs of one candidate: 1 + rel_samples with reliability
 * constraints (times the load cases), else the load cases (or 1). */
long opt_runs_per_point(const struct opt_problem *s);

/* Hooks for studies built on a problem (study/surrogate.c). */
struct opt_binding;
/* s at its scenario's own speed as an optim/ problem into p: bounds,
 * objectives, constraints (with require_valid, one more after s's own:
 * the validity raw output at least 1), raw outputs = every metric of
 * metric_names[] then the run's validity (1 / 0), and an eval that runs
 * the model.  The binding holds what eval reads;
 * free it (opt_binding_free) after the last evaluator on p. */
struct opt_binding *opt_bind(const struct opt_problem *s,
			     struct optim_problem *p);
void opt_binding_free(struct opt_binding *b);
/* The sizes and options s gives its algorithm at speed index k. */
void opt_algo_opts(const struct opt_problem *s, int k, struct algo_opts *o);

#endif
