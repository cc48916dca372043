/*
 * This file contains the canonical text of a plain scenario written
 * straight into a buffer (issue 24: a sweep's line hashes one per point):
 * the bytes json_dump_exact gives for scenario_canonical's tree -- keys in
 * strcmp order, numbers in the one format -- without the tree.  Scenarios
 * with parts of their own canonical codecs (model data, a plastic
 * structure, a load case) are left to the tree.  tests/test_sweep_stream.c
 * holds the two to the same bytes over every model.
 */
#include <stdlib.h>
#include <string.h>
#include "scenario.h"

/* {"name": value, ...} of a parameter table's values v, sorted. */
static void put_table(struct strbuf *b, const struct model_param *t, int n,
		      const double *v)
{
	int ord[MODEL_MAX_PARAMS];
	const char *names[MODEL_MAX_PARAMS];

	for (int j = 0; j < n; j++)
		names[j] = t[j].name;
	n = json_key_order(names, n, ord);
	strbuf_addch(b, '{');
	for (int j = 0; j < n; j++) {
		if (j)
			strbuf_addch(b, ',');
		json_put_string(b, t[ord[j]].name);
		strbuf_addch(b, ':');
		json_put_real(b, v[ord[j]]);
	}
	strbuf_addch(b, '}');
}

static void put_target(struct strbuf *b, const struct target_pulse *tp)
{
	strbuf_addstr(b, "{\"name\":");
	json_put_string(b, tp->name);
	strbuf_addstr(b, ",\"phases_s\":[");
	for (int i = 0; i <= tp->n_phases; i++) {
		if (i)
			strbuf_addch(b, ',');
		json_put_real(b, tp->phase_s[i]);
	}
	strbuf_addstr(b, "],\"points\":[");
	for (int i = 0; i < tp->n; i++) {
		strbuf_addstr(b, i ? ",[" : "[");
		json_put_real(b, tp->t_s[i]);
		strbuf_addch(b, ',');
		json_put_real(b, tp->decel_g[i]);
		strbuf_addch(b, ']');
	}
	strbuf_addstr(b, "]}");
}

int scenario_canonical_write(struct strbuf *b, const struct scenario *sc)
{
	const struct model *m = sc->model;

	if (sc->model_data_json || sc->structure.plastic ||
	    sc->load_case.spec.type != COLLISION_RIGID_BARRIER)
		return -1;
	struct model_inst *mi = xmalloc(sizeof(*mi));
	scenario_prepare(sc, mi);
	/* design, end_time_s, model, params, pulse, sample_rate_hz,
	 * scale_with_mass, solver, speed_kmh, target, vehicle_mass_kg */
	strbuf_addstr(b, "{\"design\":");
	put_table(b, m->design, m->n_design, sc->design);
	strbuf_addstr(b, ",\"end_time_s\":");
	json_put_real(b, sc->end_time_s);
	strbuf_addstr(b, ",\"model\":");
	json_put_string(b, m->id);
	strbuf_addstr(b, ",\"params\":");
	put_table(b, m->params, m->n_params, mi->p);
	strbuf_addstr(b, sc->pulse ? ",\"pulse\":true" : ",\"pulse\":false");
	strbuf_addstr(b, ",\"sample_rate_hz\":");
	json_put_real(b, sc->sample_rate_hz);
	if (!sc->scale_with_mass)
		strbuf_addstr(b, ",\"scale_with_mass\":false");
	if (sc->integrator != SOLVE_DOPRI5) {
		strbuf_addstr(b, ",\"solver\":{\"integrator\":");
		json_put_string(b, solve_integrator_names[sc->integrator]);
		strbuf_addch(b, '}');
	}
	strbuf_addstr(b, ",\"speed_kmh\":");
	json_put_real(b, sc->speed_kmh);
	strbuf_addstr(b, ",\"target\":");
	put_target(b, &sc->target);
	strbuf_addstr(b, ",\"vehicle_mass_kg\":");
	json_put_real(b, sc->vehicle_mass_kg);
	strbuf_addch(b, '}');
	free(mi);
	return 0;
}
