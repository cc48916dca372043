/*
 * optimization.h - the "optimization" job kind (SPEC 6): a scenario plus
 * the optimisation fields, validated into a canonical problem (struct
 * opt_problem), solved by study/optimize.h with an algorithm of the
 * optimiser table (optim/algo.h) over every model, once per speed of
 * `speeds_kmh`, and encoded as `best` or `front`.
 *
 * The kind is shared by the daemon's job workers and `crashpulse
 * optimize`; docs/optim.md is the reference of the problem fields.
 */
#ifndef CRASHPULSE_OPTIMIZATION_H
#define CRASHPULSE_OPTIMIZATION_H

#include "job.h"
#include "../study/optimize.h"

/* Planned evaluations a problem may have at most; the environment
 * variable CRASHPULSE_MAX_EVALUATIONS overrides it. */
#define OPTIMIZATION_MAX_EVALUATIONS 2000000L
enum {
	OPTIMIZATION_MAX_SPEEDS = OPT_MAX_SPEEDS,
	OPTIMIZATION_MAX_POP = OPT_MAX_POP
};

extern const struct job_kind job_kind_optimization;

/* The canonical problem (defaults filled, only the fields its algorithm
 * reads; parsing it gives p again), new reference. */
json_t *optimization_canonical(const struct opt_problem *p);
/* The canonical scenario of design x at speed (so one POST, or the
 * daemon's /points/{k}, gets its pulse), new reference; NULL when it
 * does not set. */
json_t *optimization_point_scenario(const struct opt_problem *p,
				    const double *x, double speed);
/* The result as JSON (the kind's result, docs/optim.md), new reference;
 * wall_s is the only field that differs between runs of one problem. */
json_t *optimization_result_json(const struct opt_problem *p,
				 const struct opt_result *res);
/* A progress snapshot (struct opt_snapshot) as {"best": point} or
 * {"front": [points]}; arg is the problem.  New reference. */
json_t *optimization_snapshot_json(const void *snapshot, void *arg);

/* The front (or best points) of a result as CSV: speed_kmh, the design
 * variables, then every scalar metric; malloc'd, caller frees. */
char *optimization_result_csv(json_t *result);

#endif
