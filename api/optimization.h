/*
 * optimization.h - the "optimization" job kind (SPEC 6): a scenario plus
 * the optimisation fields, validated into a canonical problem, solved by
 * optim/ (sqp, ga, hybrid, weighted, nsga2) over every model, once per
 * speed of `speeds_kmh`, and encoded as `best` or `front`.
 *
 * The kind is shared by the daemon's job workers and `crashpulse
 * optimize`; docs/optim.md is the reference of the problem fields.
 */
#ifndef CRASHPULSE_OPTIMIZATION_H
#define CRASHPULSE_OPTIMIZATION_H

#include "job.h"

/* Planned evaluations a problem may have at most; the environment
 * variable CRASHPULSE_MAX_EVALUATIONS overrides it. */
#define OPTIMIZATION_MAX_EVALUATIONS 2000000L
enum { OPTIMIZATION_MAX_SPEEDS = 64, OPTIMIZATION_MAX_POP = 100000 };

extern const struct job_kind job_kind_optimization;

/* The front (or best points) of a result as CSV: speed_kmh, the design
 * variables, then every scalar metric; malloc'd, caller frees. */
char *optimization_result_csv(json_t *result);

#endif
