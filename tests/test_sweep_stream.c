/*
 * Output at the speed of the solver (issue 24): a sweep's JSON Lines are
 * written by a streaming writer (api/sweep.c's sweep_line_write, no
 * jansson tree per line).  Its text must be byte for byte the tree's
 * (sweep_line dumped with json_dump_exact, the path every line took
 * before): checked here over a sweep of every model of the registry
 * (speed, vehicle mass, a design factor, a parameter), over load cases,
 * with a "metrics" list, and for a failed run's line.  And the canonical
 * text a line's id hashes (api/scenario_text.c, no tree) against
 * scenario_canonical's tree, over every model and the scenario fields
 * that change it; the writer declines what it leaves to the tree.
 */
#include <string.h>
#include "test.h"
#include "../api/sweep.h"

/* Every point of spec: the writer's line equals the tree's. */
static void compare_sweep(json_t *spec, const char *what)
{
	struct sweep sw;
	struct solver *s = solver_new();
	struct sim r;
	struct err e;

	err_clear(&e);
	if (sweep_from_json(spec, 1000, &sw, &e)) {
		CHECK(0, "%s: spec parses: %s", what, e.msg);
		sweep_release(&sw);
		solver_free(s);
		return;
	}
	sim_init(&r);
	r.metrics_skip = sw.metrics_skip;
	int same = 0;
	for (long i = 0; i < sw.total; i++) {
		struct scenario sc;
		sweep_point(&sw, i, &sc);
		err_clear(&e);
		int ok = sim_run(&sc, s, &r, &e) == 0;
		char *a = sweep_line_text(&sw, i, &sc, ok ? &r : NULL, &e);
		char *b = sweep_line_text_tree(&sw, i, &sc, ok ? &r : NULL, &e);
		if (strcmp(a, b) == 0)
			same++;
		else
			CHECK(0, "%s point %ld:\n  writer %s\n  tree   %s", what, i, a, b);
		free(a);
		free(b);
	}
	CHECK(same == sw.total && sw.total > 1, "%s: %d of %ld lines the same bytes",
	      what, same, sw.total);
	sim_release(&r);
	solver_free(s);
	sweep_release(&sw);
}

static void every_model(void)
{
	for (int i = 0; model_table[i]; i++) {
		const struct model *m = model_table[i];
		json_t *spec = json_pack("{s:s, s:f, s:{s:[f, f], s:[f]}}", "model", m->id,
					 "speed_kmh", 50.0, "grid", "speed_kmh", 40.0, 56.5,
					 "vehicle_mass_kg", 1300.0);
		json_t *g = json_object_get(spec, "grid");
		if (m->n_design) {
			const struct model_param *d = &m->design[0];
			json_object_set_new(g, d->name, json_pack("[f, f]", d->def,
				d->min + 0.25 * (d->max - d->min)));
		}
		/* a parameter, by its bare name and as params.NAME: one key */
		const struct model_param *p = &m->params[m->n_params - 1];
		char pn[80];
		snprintf(pn, sizeof pn, "params.%s", p->name);
		json_object_set_new(g, p->name, json_pack("[f]", p->def));
		json_object_set_new(g, pn, json_pack("[f]", p->def));
		compare_sweep(spec, m->id);
		/* the same with a metrics list */
		json_object_set_new(spec, "metrics", json_pack("[s, s, s]", "rebound_velocity_kmh",
							       "hic15_t1_s", "asi"));
		char what[80];
		snprintf(what, sizeof what, "%s with metrics", m->id);
		compare_sweep(spec, what);
		json_decref(spec);
	}
}

static void load_cases(void)
{
	json_t *spec = json_loads(
		"{\"model\": \"eidv\", \"speed_kmh\": 56, \"grid\": {\"mu2\": [1, 3], \"load_cases\": ["
		"{\"name\": \"FW56\", \"speed_kmh\": 56}, {\"name\": \"MPDB\", \"speed_kmh\": 50, "
		"\"load_case\": {\"type\": \"moving_barrier\", \"mass_kg\": 1400, \"speed_kmh\": 50, "
		"\"face\": \"mpdb\", \"overlap\": 0.5}}]}}", 0, NULL);
	compare_sweep(spec, "eidv over load cases");
	json_decref(spec);
}

/* A failed run's line ({"error", "field", "index"}), with text that
 * needs escapes. */
static void failed_line(void)
{
	struct sweep sw;
	struct scenario sc;
	struct err e;
	json_t *spec = json_loads("{\"model\": \"bl\", \"grid\": {\"speed_kmh\": [40]}}", 0, NULL);

	sweep_from_json(spec, 10, &sw, &e);
	sweep_point(&sw, 0, &sc);
	err_field(&e, ERR_BAD_INPUT, "params.k_L", "a \"quoted\" \\ tab\t and \x01 in it");
	char *a = sweep_line_text(&sw, 123456789012L, &sc, NULL, &e);
	char *b = sweep_line_text_tree(&sw, 123456789012L, &sc, NULL, &e);
	CHECK(!strcmp(a, b), "failed run:\n  writer %s\n  tree   %s", a, b);
	free(a);
	free(b);
	sweep_release(&sw);
	json_decref(spec);
}

/* The writer's canonical text against the tree's for the scenario
 * text (a JSON scenario); want_tree: the writer must decline. */
static void canonical(const char *text, int want_tree, const char *what)
{
	struct scenario sc;
	struct err e;
	struct strbuf b = STRBUF_INIT;
	json_t *j = json_loads(text, 0, NULL);

	err_clear(&e);
	if (scenario_from_json(j, NULL, &sc, &e)) {
		CHECK(0, "%s parses: %s", what, e.msg);
		json_decref(j);
		return;
	}
	char *tree = scenario_canonical_text(&sc);
	int rc = scenario_canonical_write(&b, &sc);
	if (want_tree)
		CHECK(rc < 0 && b.len == 0, "%s: left to the tree", what);
	else
		CHECK(rc == 0 && !strcmp(b.buf, tree), "%s:\n  writer %s\n  tree   %s", what,
		      b.buf, tree);
	free(tree);
	strbuf_release(&b);
	scenario_release(&sc);
	json_decref(j);
}

static void canonical_every_model(void)
{
	static const char *const extra[] = {
		"", ", \"scale_with_mass\": false, \"vehicle_mass_kg\": 1800",
		", \"solver\": {\"integrator\": \"cvode\"}, \"pulse\": true",
		", \"end_time_s\": 0.15, \"sample_rate_hz\": 20000, \"vehicle_mass_kg\": 950.5",
		", \"target\": {\"name\": \"a \\\"mine\\\"\", \"points\": [[0, 0], [0.01, 30.25], "
		"[0.05, 0]], \"phases_s\": [0, 0.02, 0.05]}",
	};
	for (int i = 0; model_table[i]; i++) {
		const struct model *m = model_table[i];
		for (size_t k = 0; k < sizeof extra / sizeof extra[0]; k++) {
			char text[1024], what[96];
			const struct model_param *p = &m->params[0];
			snprintf(text, sizeof text, "{\"model\": \"%s\", \"speed_kmh\": 47.3, "
				 "\"params\": {\"%s\": %.17g}%s}", m->id, p->name,
				 p->min + 0.37 * (p->max - p->min), extra[k]);
			snprintf(what, sizeof what, "%s, variant %zu", m->id, k);
			canonical(text, 0, what);
		}
	}
	canonical("{\"model\": \"eidv\", \"speed_kmh\": 50, \"load_case\": {\"type\": "
		  "\"moving_barrier\", \"mass_kg\": 1400, \"face\": \"mpdb\"}}", 1,
		  "a load case");
	canonical("{\"model\": \"bl\", \"speed_kmh\": 50, \"structure\": "
		  "{\"unloading\": \"plastic\"}}", 1, "a plastic structure");
}

int main(void)
{
	canonical_every_model();
	every_model();
	load_cases();
	failed_line();
	TEST_MAIN_END();
}
