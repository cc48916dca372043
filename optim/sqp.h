/*
 * sqp.h - SLSQP (NLopt's NLOPT_LD_SLSQP, Kraft 1988) on one objective with
 * the problem's inequality constraints, from one start point or from a
 * seeded Latin hypercube of starts; or a derivative-free local method for
 * non-smooth problems: COBYLA (NLOPT_LN_COBYLA, Powell 1994: linear
 * approximations of objective and constraints, the constraints kept as
 * constraints) or BOBYQA (NLOPT_LN_BOBYQA, Powell 2009: quadratic models,
 * bounds only -- the constraints enter as the exact penalty f + rho * cv,
 * rho = 1e3 (1 + |f(x0)|)).
 *
 * Gradients are finite differences in the unit box (u = (x - lo) / (hi -
 * lo)): central with step fd_step, one-sided at a bound.  The base point
 * and its 2n neighbours go to the evaluator as one batch, so they run in
 * parallel, and the constraint callback at the same point is served from
 * the last batch.  Start k of a multi-start is drawn from the stream
 * (seed, stream, k), so a resumed run picks up at start k.
 */
#ifndef CRASHPULSE_SQP_H
#define CRASHPULSE_SQP_H

#include <stdint.h>
#include "algo.h"
#include "problem.h"

/* The local method (SQP_AUTO: SLSQP for a smooth problem, COBYLA for one
 * whose objective or constraints the caller marked non-smooth). */
enum { SQP_AUTO, SQP_SLSQP, SQP_COBYLA, SQP_BOBYQA };

struct sqp_opts {
	int method;          /* SQP_* (SQP_AUTO) */
	double init_step;    /* derivative-free first step, unit box (0.1) */
	int starts;          /* Latin-hypercube starts (8) */
	int max_iter;        /* NLopt evaluations per start (100) */
	double xtol;         /* in the unit box (1e-6) */
	double ftol_rel;     /* (1e-10) */
	double fd_step;      /* in the unit box (1e-4) */
	uint64_t seed, stream;
	const double *x0;    /* NULL, or start 0 (a known good point) */
};

void sqp_opts_default(struct sqp_opts *o);

struct sqp_point {
	double x0[OPTIM_MAX_VAR];
	double x[OPTIM_MAX_VAR];
	double f, cv;
	int status;          /* NLopt's result code */
	int iterations;      /* NLopt evaluations (each a gradient batch) */
};

/* Start k of a multi-start: o->x0 for k = 0 when set, else a Latin hypercube of o->starts points in the
 * box (each variable's range cut into `starts` equal strata, one start in
 * each, the strata permuted per variable), drawn from (seed, stream). */
void sqp_start_point(const struct optim_problem *p, const struct sqp_opts *o,
		     int k, double *x0);
/* The method a run uses on p: o->method, or for SQP_AUTO COBYLA when
 * p->nonsmooth, else SLSQP. */
int sqp_method(const struct optim_problem *p, const struct sqp_opts *o);
/* The name of a method ("auto", "slsqp", "cobyla", "bobyqa"), and back
 * (-1: unknown). */
const char *sqp_method_name(int method);
int sqp_method_find(const char *name);
/* One local run from x0 (the method of sqp_method).  Derivative-free
 * methods spend up to max_iter * (2 n + 1) single evaluations, the budget
 * of max_iter SLSQP gradient batches.  0 ok (out filled, even when not converged),
 * -1 the run could not start (out->status says why). */
int sqp_local(struct optim_eval *ev, const struct sqp_opts *o,
	      const double *x0, struct sqp_point *out);
/* All o->starts local runs, pts[o->starts]; returns the best index
 * (feasibility first). */
int sqp_multistart(struct optim_eval *ev, const struct sqp_opts *o,
		   struct sqp_point *pts);
/* Best of n end points, feasibility first. */
int sqp_best(const struct sqp_point *pts, int n);
/* A short name of an NLopt result code ("xtol_reached", "maxeval", ...). */
const char *sqp_status_name(int status);

/* Options from a run's sizes (starts, max_iterations, seed, stream). */
void sqp_opts_from(const struct algo_opts *a, struct sqp_opts *o);
/* A local run as the result reports it: the objective in metric units
 * (the weighted sum as minimised for a weighted problem). */
void sqp_start_record(const struct optim_problem *p, const struct sqp_point *pt,
		      struct algo_start *s);

#endif
