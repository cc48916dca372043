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

enum {
	OPTIMIZATION_MAX_SPEEDS = OPT_MAX_SPEEDS,
	OPTIMIZATION_MAX_POP = OPT_MAX_POP
};

/* The "optimization" job kind (api/jobkinds.c): this file's direct
 * strategy or a surrogate study (api/surrogate.h). */
extern const struct job_kind job_kind_optimization;
/* `crashpulse doe`: a surrogate problem's design and fit only, {"design",
 * "responses", "d_efficiency", "fit"} (api/jobkinds.c). */
extern const struct job_kind job_kind_doe;

/* Parse an optimisation problem (SPEC 6 fields only) into s; 0, or -1
 * with e set.  On success the caller releases s->base (scenario_release). */
int optimization_parse(json_t *body, struct opt_problem *s, struct err *e);
/* The same with free variables (s->free_vars: a study without a model,
 * any solver name): body carries a stand-in "model" for the scenario
 * part (api/surrogate.c). */
int optimization_parse_free(json_t *body, struct opt_problem *s, struct err *e);
/* The direct strategy's canonical problem (new reference, or NULL with e
 * set) and planned evaluations (-1 when it does not parse). */
json_t *optimization_validate(json_t *body, struct err *e);
long optimization_cost(json_t *canonical);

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
 * {"front": [points]}.  New reference. */
json_t *optimization_snapshot_json(const struct opt_problem *p,
				   const void *snapshot);

/* The front (or best points) of a result as CSV: speed_kmh, the design
 * variables, then every scalar metric; malloc'd, caller frees. */
char *optimization_result_csv(json_t *result);

#endif
