/*
 * scenario.h - the scenario contract (SPEC 5), shared by the CLI and the
 * daemon: parse and validate with jansson, fill defaults, canonicalise,
 * hash, run, and encode the result.  jansson stops at api/.
 */
#ifndef CRASHPULSE_SCENARIO_H
#define CRASHPULSE_SCENARIO_H

#include <jansson.h>
#include "../common/err.h"
#include "../common/strbuf.h"
#include "../study/sim.h"

/* Version of the result format and physics as a whole; the model's own
 * version string is hashed too, so a physics change invalidates cached
 * results. */
#define CRASHPULSE_VERSION "0.1.0"

/* One top-level scenario field as users read it (`crashpulse models`,
 * GET /api/v1/models, the OpenAPI Scenario schema): name, unit ("" for
 * none) and what it does, default included. */
struct scenario_field_doc {
	const char *name, *unit, *doc;
};
/* Terminated by a NULL name. */
extern const struct scenario_field_doc scenario_field_docs[];

void scenario_release(struct scenario *sc);
/* Deep copy: the model data as bytes (model.data_size), its canonical
 * JSON beside it.  0 ok, -1 with e set (a model with data but no size). */
int scenario_copy(struct scenario *dst, const struct scenario *src,
		  struct err *e);

/* Parse a scenario object.  Unknown keys are errors unless listed in
 * allow_extra (NULL-terminated, may be NULL): that lets an optimisation
 * problem or a sweep spec carry its own fields.  Every error names the
 * field (e->field, JSON-pointer-like "design.mu1"), the value and the
 * allowed range; status 400.  0 ok, -1 error. */
int scenario_from_json(json_t *obj, const char *const *allow_extra,
		       struct scenario *sc, struct err *e);
/* A "load_case" object alone (SPEC 12) into lc (errors name
 * "load_case..."), and its canonical form (the wall's too). */
int scenario_load_case_from_json(json_t *v, struct scenario_load_case *lc,
				 struct err *e);
json_t *scenario_load_case_canonical(const struct scenario_load_case *lc);
/* A list of named load cases [{"name", "speed_kmh", "load_case"}] at
 * field (names unique, of letters, digits, '.', '_', '-'), at most max;
 * and its canonical form. */
int load_cases_from_json(json_t *v, const char *field,
			 struct scenario_case *cases, int max, int *n,
			 struct err *e);
json_t *load_cases_canonical(const struct scenario_case *cases, int n);

/* Parse text (at most max_depth nesting, see json_parse_bounded). */
int scenario_parse(const char *text, size_t len, struct scenario *sc,
		   struct err *e);

/* The test source (study/testref.h) that "test" references of targets --
 * a scenario's "target": {"test": REF}, a calibration target's "test" --
 * are resolved with: the parser itself opens nothing.  Set once at start,
 * before any thread parses: the daemon installs the store's (stored ids
 * only, a path refused unseen), the CLI its own (paths).  NULL, the
 * default: every reference is refused.  src is borrowed for good. */
struct test_source;
void scenario_set_test_source(const struct test_source *src);
const struct test_source *scenario_test_source(void);

/* The canonical scenario: every field with defaults filled (all
 * parameters and design factors), new reference. */
json_t *scenario_canonical(const struct scenario *sc);
/* The text json_dump_exact gives for scenario_canonical(sc), written
 * straight into b without the tree (api/scenario_text.c): 0, or -1 with
 * nothing written for a scenario with model data, a plastic structure or
 * a load case (their canonical parts are the tree's). */
int scenario_canonical_write(struct strbuf *b, const struct scenario *sc);
/* The same text by the tree (scenario_canonical, json_dump_exact):
 * what scenario_id hashes when the writer declines; malloc'd. */
char *scenario_canonical_text(const struct scenario *sc);
/* Hex SHA-256 of version, model version and the canonical text. */
void scenario_id(const struct scenario *sc, char hex[65]);

/* Metrics as JSON (SPEC 4 names), new reference. */
json_t *metrics_encode(const struct model_inst *mi, const struct metrics *mx);
/* "metrics" of a sweep or an optimisation (issue 24): v a non-empty
 * list of names from the metric table (models/metrics.h), or NULL for
 * the default (l empty: every metric).  0, or -1 with e set (400 naming
 * field, or field[i] for an unknown or repeated name). */
int metric_list_from_json(json_t *v, const char *field, struct metric_list *l,
			  struct err *e);
/* Its canonical form: the names in the table's order; new reference. */
json_t *metric_list_canonical(const struct metric_list *l);
/* metrics_encode for the metrics in l only (l empty: metrics_encode),
 * new reference. */
json_t *metrics_encode_list(const struct model_inst *mi, const struct metrics *mx,
			    const struct metric_list *l);
/* The text json_dump_exact gives for metrics_encode_list(mi, mx, l),
 * written straight into b (no JSON tree): the streaming writer of
 * sweep lines. */
void metrics_write(struct strbuf *b, const struct model_inst *mi,
		   const struct metrics *mx, const struct metric_list *l);
/* A run's validity checks as [{"code", "message", "invalid"}], new
 * reference. */
json_t *validity_encode(const struct validity *v);
/* The whole result of SPEC 5 (id, scenario, metrics, pulse on request,
 * solver, version), new reference. */
json_t *result_encode(const struct scenario *sc, const struct sim *r);
/* The pulse as CSV with a header naming each column and its unit;
 * malloc'd, caller frees. */
char *pulse_csv(const struct sim *r);
/* Every model with parameters, defaults, units and ranges (for
 * `crashpulse models` and GET /api/v1/models), new reference. */
json_t *models_encode(void);

/* Dump JSON with sorted keys (flags as jansson's) and reals printed in
 * the shortest form that reads back exactly; malloc'd. */
char *json_dump_exact(const json_t *j, size_t flags);
/* Parse with a nesting bound: deeper documents are rejected (400) before
 * jansson sees them.  New reference or NULL with e set. */
json_t *json_parse_bounded(const char *text, size_t len, int max_depth,
			   struct err *e);
#define JSON_MAX_DEPTH 32
/* One value as json_dump_exact writes it: a real (null when not finite,
 * ".0" added to an integral value), a string with its escapes. */
void json_put_real(struct strbuf *b, double x);
void json_put_string(struct strbuf *b, const char *s);
/* The order json_dump_exact writes an object's keys names[0..n) in:
 * strcmp order into ord; a name given twice keeps its last index, as a
 * JSON object set twice does.  Returns how many are left. */
int json_key_order(const char *const *names, int n, int *ord);

#endif
