/*
 * optimization_rel.h - reliability constraints of the direct strategy
 * (SPEC 14; docs/optim.md): a constraint's "probability", the problem's
 * "uncertainty" and "reliability" parsed into struct opt_problem (every
 * error names its field), their canonical form, and each result point's
 * reliability as JSON.  Internal to api/optimization*.c.
 */
#ifndef CRASHPULSE_OPTIMIZATION_REL_H
#define CRASHPULSE_OPTIMIZATION_REL_H

#include <jansson.h>
#include "../study/optimize.h"

/* The "probability" of constraint k (the object o, field name f), if
 * any, into s's reliability constraints.  0 / -1 with e set. */
int optimization_rel_constraint(json_t *o, int k, const char *f,
				struct opt_problem *s, struct err *e);
/* "uncertainty" and "reliability" of body b (after the variables, the
 * constraints and the load cases).  0 / -1 with e set. */
int optimization_rel_parse(json_t *b, struct opt_problem *s, struct err *e);
/* The field a problem over the run budget is blamed on when its
 * reliability draws make it so (NULL: not them). */
const char *optimization_rel_blame(const struct opt_problem *s, long limit);
/* The canonical fields (only with reliability constraints). */
void optimization_rel_canonical(const struct opt_problem *s, json_t *c);
/* Model runs of a result: each candidate computed, at every draw and
 * load case, and the verification runs. */
long optimization_rel_runs(const struct opt_problem *s, const struct opt_result *res);
/* A point's "reliability" array from its raw outputs and verification
 * row (opt_point_rel; NULL: none), new reference. */
json_t *optimization_rel_json(const struct opt_problem *s,
			      const struct algo_point *pt, const double *row);

#endif
