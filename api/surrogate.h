/*
 * surrogate.h - the codec of surrogate studies (SPEC 10): an optimisation
 * problem with "strategy": "surrogate" is parsed here into a struct
 * opt_study with its surrogate strategy (study/surrogate.h), given its
 * canonical form and cost, and its result encoded.  The "optimization"
 * job kind (api/jobkinds.c) dispatches such a problem here; `crashpulse
 * doe` runs the design and the fit only (doe_only, job_kind_doe).
 *
 * Problem fields beyond SPEC 6's (docs/surrogate.md):
 *   "strategy": "surrogate",
 *   "surrogate": {"design": {"type": "d-optimal" | "latin-hypercube" |
 *                            "full-factorial", "points": N, "seed": S,
 *                            "levels": L | [L1, ...]},
 *                 "surface": "linear" | "quadratic", "verify": true},
 *   "evaluator": {"command": [...], "responses": "json" | "isomme" | "csv",
 *                 "timeout_s": T, "keyword_template": FILE,
 *                 "parallel": N, "workdir": DIR}
 */
#ifndef CRASHPULSE_API_SURROGATE_H
#define CRASHPULSE_API_SURROGATE_H

#include <jansson.h>
#include "../study/external.h"
#include "../study/surrogate.h"
#include "../optim/uq.h"

/* A surrogate problem as parsed: the study (first, so a pointer to the
 * job is one to its study) and the evaluator's storage (st.sp.ext). */
struct surr_job {
	struct opt_study st;
	struct ext_spec ext;
	/* reliability under scattered fields that are not design variables:
	 * the problem the study runs (st.sp.opt), st.opt with those fields
	 * appended as variables over their 0.1 %..99.9 % range (a shallow
	 * copy: st.opt owns the scenario) */
	struct opt_problem aug;
};

/* "evaluator" (an external solver, docs/surrogate.md) into x: 0, or -1
 * with e set (422 unless CRASHPULSE_ALLOW_EXTERNAL is 1); its canonical
 * form. */
int evaluator_parse(json_t *v, struct ext_spec *x, struct err *e);
json_t *evaluator_canonical(const struct ext_spec *x);

/* A study without a built-in model (an external solver's) parses its
 * scenario part on this model; drop_standin takes the stand-in's fields
 * out of a canonical problem c (the speed stays). */
#define SURR_STANDIN_MODEL "eidv"
void drop_standin(const struct scenario *base, json_t *c);

/* One distribution {"normal": [mean, sd]}, {"uniform": [lo, hi]},
 * {"lognormal": [mean, sd]} or {"normal_rel": r} at field f into d
 * (checked, not resolved).  0, or -1 with e set (api/dist_json.c). */
int robustness_parse_dist(json_t *v, const char *f, struct uq_dist *d, struct err *e);

/* 1 when body asks for the surrogate strategy ("strategy" present: a
 * wrong value is reported by surrogate_validate). */
int surrogate_requested(json_t *body);
/* The canonical form of a surrogate problem (doe_only: the design and fit
 * only, "strategy" implied), new reference, or NULL with e set. */
json_t *surrogate_validate(json_t *body, int doe_only, struct err *e);
/* Real runs a canonical problem plans; -1 when it does not parse. */
long surrogate_cost(json_t *canonical, int doe_only);
/* A canonical problem into j (the caller's).  0, or -1 with e set; on
 * success the caller releases j->st.opt.base (scenario_release). */
int surrogate_parse(json_t *canonical, int doe_only, struct surr_job *j,
		    struct err *e);
/* The result (st->sp.doe_only: {"design", "responses", "d_efficiency",
 * "fit"}), new reference. */
json_t *surrogate_result_json(const struct opt_study *st,
			      const struct surr_result *r);

#endif
