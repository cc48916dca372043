/*
 * This file contains the encoders of SPEC 5: metrics (their scalars from
 * the one metric table of models/metrics.c), the whole result, the pulse
 * as JSON arrays or CSV (the one column table and rounding of
 * report/pulse.h serve both and the report, so they can never disagree),
 * and the model and metric catalogue.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scenario.h"
#include "model_data.h"
#include "../common/csv.h"
#include "../report/pulse.h"

json_t *metrics_encode(const struct model_inst *mi, const struct metrics *mx)
{
	const struct model *m = mi->m;
	json_t *o = json_object(), *en = json_object(), *el = json_object();
	json_t *st = json_object();

	for (const struct metric_def *d = metric_table; d->name; d++)
		json_object_set_new(o, d->name, json_real(metric_value(mx, d)));

	json_object_set_new(en, "initial", json_real(mx->energy_initial_j));
	json_object_set_new(en, "kinetic_end", json_real(mx->energy_kinetic_end_j));
	json_object_set_new(en, "balance_error", json_real(mx->energy_balance_error));
	for (int k = 0; k < m->n_elems; k++) {
		double e0 = mx->energy_initial_j;
		json_t *x = json_object();
		json_object_set_new(x, "stored", json_real(mx->elem[k].stored_j));
		json_object_set_new(x, "dissipated", json_real(mx->elem[k].dissipated_j));
		json_object_set_new(x, "dissipated_pct",
				    json_real(e0 > 0 ? 100 * mx->elem[k].dissipated_j / e0 : 0));
		json_object_set_new(el, m->elems[k].name, x);
	}
	json_object_set_new(en, "elements", el);
	json_object_set_new(o, "energy_j", en);
	for (int f = 0; f < m->n_flags; f++)
		json_object_set_new(st, m->flag_names[f],
				    json_boolean(mx->stops_reached & (1u << f)));
	json_object_set_new(o, "stops_reached", st);
	return o;
}

json_t *validity_encode(const struct validity *v)
{
	json_t *a = json_array();
	for (int i = 0; i < v->n; i++)
		json_array_append_new(a, json_pack("{s:s, s:s, s:b}", "code", v->items[i].code,
			"message", v->items[i].message,
			"invalid", v->items[i].kind == VALIDITY_INVALID));
	return a;
}

static json_t *pair(double v, double p)
{
	return json_pack("{s:f,s:f}", "vehicle", v, "partner", p);
}

/* The partner's metrics and the collision figures (SPEC 12). */
static void collision_encode(const struct scenario *sc, const struct sim *r,
			     json_t *o)
{
	const struct sim_collision *cx = r->coll;
	const struct collision_summary *s = &cx->sum;
	json_t *pa = json_object(), *c = json_object();
	static const char *const kinds[] = {"rigid_barrier", "moving_barrier",
					    "deformable_barrier", "vehicle"};

	json_object_set_new(pa, "type", json_string(kinds[sc->load_case.spec.type]));
	if (sc->load_case.spec.type == COLLISION_VEHICLE) {
		json_object_set_new(pa, "model", json_string(cx->pmi.m->id));
		json_object_set_new(pa, "metrics", metrics_encode(&cx->pmi, &cx->pmx));
	}
	json_object_set_new(o, "partner", pa);
	json_object_set_new(c, "closing_speed_kmh", json_real(s->closing_speed_kmh));
	json_object_set_new(c, "delta_v_kmh", pair(s->delta_v_kmh[0], s->delta_v_kmh[1]));
	json_object_set_new(c, "final_velocity_kmh",
			    pair(s->final_velocity_kmh[0], s->final_velocity_kmh[1]));
	json_object_set_new(c, "energy_absorbed_j",
			    pair(s->energy_absorbed_j[0], s->energy_absorbed_j[1]));
	json_object_set_new(c, "restitution", json_real(s->restitution));
	json_object_set_new(c, "ees_kmh", pair(s->ees_kmh[0], s->ees_kmh[1]));
	json_object_set_new(c, "overlap", json_real(sc->load_case.overlap));
	json_object_set_new(c, "note", json_string(
		"1-D collision: head-on along one axis, no yaw; an overlap engages "
		"that share of each chain model's structure and add-ons"));
	json_object_set_new(o, "collision", c);
}

/* The pulse arrays a collision adds (report/pulse.h's columns, shared
 * with the CSV and the report). */
static void collision_pulse(const struct sim *r, json_t *p)
{
	for (int k = 0; k < PULSE_COLLISION_COLS; k++) {
		json_t *a = json_array();
		for (int i = 0; i < r->coll->ctr.n; i++)
			json_array_append_new(a, json_real(pulse_collision_value(r, k, i)));
		json_object_set_new(p, pulse_collision_names[k], a);
	}
}

json_t *result_encode(const struct scenario *sc, const struct sim *r)
{
	char id[65];
	json_t *o = json_object(), *sv = json_object();

	scenario_id(sc, id);
	json_object_set_new(o, "id", json_string(id));
	json_object_set_new(o, "version", json_string(CRASHPULSE_VERSION));
	json_object_set_new(o, "model_version", json_string(sc->model->version));
	json_object_set_new(o, "scenario", scenario_canonical(sc));
	json_t *mx = metrics_encode(&r->mi, &r->mx);
	const struct model_data_hooks *h = model_data_hooks(sc->model);
	if (h && h->metrics)
		h->metrics(r, mx);
	json_object_set_new(o, "metrics", mx);
	json_object_set_new(o, "valid", json_boolean(r->val.valid));
	json_object_set_new(o, "warnings", validity_encode(&r->val));
	if (r->coll)
		collision_encode(sc, r, o);
	if (sc->pulse) {
		struct pulse_column c[PULSE_MAX_COLS];
		int nc = pulse_columns(r, c, PULSE_MAX_COLS);
		json_t *p = json_object();
		for (int k = 0; k < nc; k++) {
			json_t *a = json_array();
			for (int i = 0; i < r->tr.n; i++)
				json_array_append_new(a, json_real(pulse_value(&c[k], i)));
			json_object_set_new(p, c[k].name, a);
		}
		if (r->coll)
			collision_pulse(r, p);
		json_object_set_new(o, "pulse", p);
	}
	json_object_set_new(sv, "integrator", json_string(r->tr.method ? r->tr.method : ""));
	json_object_set_new(sv, "rtol", json_real(r->tr.rtol));
	json_object_set_new(sv, "atol", json_real(r->tr.atol));
	json_object_set_new(sv, "steps", json_integer(r->tr.steps));
	json_object_set_new(sv, "rhs_evals", json_integer(r->tr.rhs_evals));
	json_object_set_new(sv, "switches", json_integer(r->tr.switches));
	json_object_set_new(sv, "samples", json_integer(r->tr.n));
	json_object_set_new(sv, "wall_s", json_real(r->tr.wall_s));
	json_object_set_new(o, "solver", sv);
	return o;
}

char *pulse_csv(const struct sim *r)
{
	struct pulse_column c[PULSE_MAX_COLS];
	int nc = pulse_columns(r, c, PULSE_MAX_COLS);
	struct strbuf sb = STRBUF_INIT;
	struct csv w;

	/* about 12 bytes a cell: room for the whole table at once */
	strbuf_init(&sb, (size_t)(r->tr.n + 1) * (size_t)nc * 12 + 1024);
	csv_init(&w, &sb);
	int ncc = r->coll ? PULSE_COLLISION_COLS : 0;
	for (int k = 0; k < nc; k++)
		csv_str(&w, c[k].name);
	for (int k = 0; k < ncc; k++)
		csv_str(&w, pulse_collision_names[k]);
	csv_end_row(&w);
	for (int i = 0; i < r->tr.n; i++) {
		for (int k = 0; k < nc; k++)
			csv_num(&w, pulse_value(&c[k], i));
		for (int k = 0; k < ncc; k++)
			csv_num(&w, pulse_collision_value(r, k, i));
		csv_end_row(&w);
	}
	return strbuf_detach(&sb, NULL);
}

/* The scalar metrics' table (models/metrics.c) as [{name, unit, label,
 * doc, objective}]; objective: a named metric, one an optimisation may
 * minimise, maximise or constrain. */
static json_t *metrics_catalogue(void)
{
	json_t *a = json_array();
	for (const struct metric_def *d = metric_table; d->name; d++)
		json_array_append_new(a, json_pack("{s:s, s:s, s:s, s:s, s:b}",
			"name", d->name, "unit", d->unit, "label", d->label,
			"doc", d->doc, "objective", d->named));
	return a;
}

static json_t *param_table(const struct model_param *t, int n)
{
	json_t *a = json_array();
	for (int i = 0; i < n; i++)
		json_array_append_new(a, json_pack("{s:s, s:s, s:s, s:f, s:f, s:f}",
			"name", t[i].name, "unit", t[i].unit, "doc", t[i].doc,
			"default", t[i].def, "min", t[i].min, "max", t[i].max));
	return a;
}

/* What max_deformation_m measures on m, from its mass table: behind a
 * bumper (the extended element's carrier) the crush of the structure
 * between bumper and vehicle, else the vehicle's travel into the
 * barrier, which is the crush of the members in front of it. */
static json_t *deformation_note(const struct model *m)
{
	const char *veh = m->mass_names[0];
	char s[400];

	for (int k = 0; k < m->n_masses; k++)
		if (!strcmp(m->mass_names[k], "bumper")) {
			snprintf(s, sizeof s, "the largest crush of the structure between "
				 "bumper and %s, x_%s - x_bumper (m); the extended "
				 "element's own stroke x_bumper is not vehicle "
				 "deformation and is not included", veh, veh);
			return json_string(s);
		}
	snprintf(s, sizeof s, "the largest travel of the %s into the barrier, x_%s "
		 "(m): the crush of everything in front of it", veh, veh);
	return json_string(s);
}

json_t *models_encode(void)
{
	json_t *a = json_array();

	for (int i = 0; model_table[i]; i++) {
		const struct model *m = model_table[i];
		json_t *o = json_object(), *ms = json_array(), *el = json_array();
		json_t *fl = json_array();
		json_object_set_new(o, "id", json_string(m->id));
		json_object_set_new(o, "title", json_string(m->title));
		json_object_set_new(o, "doc", json_string(m->doc));
		json_object_set_new(o, "version", json_string(m->version));
		json_object_set_new(o, "vehicle_mass_kg", json_real(model_own_mass(m)));
		for (int k = 0; k < m->n_masses; k++)
			json_array_append_new(ms, json_string(m->mass_names[k]));
		for (int k = 0; k < m->n_elems; k++)
			json_array_append_new(el, json_pack("{s:s, s:s, s:b}",
				"name", m->elems[k].name, "doc", m->elems[k].doc,
				"addon", m->elems[k].addon));
		for (int k = 0; k < m->n_flags; k++)
			json_array_append_new(fl, json_string(m->flag_names[k]));
		json_object_set_new(o, "masses", ms);
		json_object_set_new(o, "elements", el);
		json_object_set_new(o, "flags", fl);
		json_object_set_new(o, "params", param_table(m->params, m->n_params));
		json_object_set_new(o, "design", param_table(m->design, m->n_design));
		json_object_set_new(o, "metric_notes", json_pack("{s:o}",
				    "max_deformation_m", deformation_note(m)));
		json_array_append_new(a, o);
	}
	json_t *r = json_object();
	json_object_set_new(r, "models", a);
	json_object_set_new(r, "metrics", metrics_catalogue());
	json_t *sf = json_array();
	for (const struct scenario_field_doc *d = scenario_field_docs; d->name; d++)
		json_array_append_new(sf, json_pack("{s:s, s:s, s:s}", "name", d->name,
						    "unit", d->unit, "doc", d->doc));
	json_object_set_new(r, "scenario_fields", sf);
	/* the load-case face presets (SPEC 12, docs/load_cases.md) */
	json_t *faces = json_array();
	for (int i = 0; collision_face_presets[i]; i++) {
		struct collision_face f;
		json_t *pts = json_array();
		collision_face_preset(collision_face_presets[i], &f);
		for (int k = 0; k < f.n; k++)
			json_array_append_new(pts, json_pack("[ff]", f.d_m[k], f.f_n[k]));
		json_array_append_new(faces, json_pack(
			"{s:s,s:s,s:o,s:f,s:f}", "name", collision_face_presets[i],
			"doc", collision_face_preset_docs[i], "force_deflection_n", pts,
			"unloading_slope_n_per_m", f.unload_k, "mass_kg", f.mass_kg));
	}
	json_object_set_new(r, "load_case_faces", faces);
	json_object_set_new(r, "version", json_string(CRASHPULSE_VERSION));
	return r;
}
