/*
 * This file contains the scenario contract of SPEC 5: parsing and
 * validation (every error names the field, the value and the allowed
 * range; unknown keys are errors), defaults, the canonical form and its
 * SHA-256 id, and running a scenario.
 *
 * Canonical form: every field present with the value actually used --
 * all parameters (after mass scaling) and all design factors, the target
 * pulse -- printed by json_dump_exact (sorted keys, shortest exact reals).
 * Re-parsing a canonical scenario gives the same canonical text, so the
 * id of a stored result is stable.  Numbers given as integers or reals
 * are the same number.
 */
#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <nettle/sha2.h>
#include "budget.h"
#include "scenario.h"
#include "model_data.h"
#include "../study/testref.h"
#include "../signal/j211.h"

static const char *const scenario_keys[] = {
	"model", "speed_kmh", "vehicle_mass_kg", "design", "params",
	"end_time_s", "sample_rate_hz", "pulse", "target", "solver",
	"scale_with_mass", "structure", "load_case", NULL,
};

const struct scenario_field_doc scenario_field_docs[] = {
	{"model", "", "the model id (required)"},
	{"speed_kmh", "km/h", "impact speed, 0 to 120 (required)"},
	{"vehicle_mass_kg", "kg", "vehicle mass without occupant, 100 to 10000; default "
	 "the model's own mass M. By default it scales the model (SPEC 7): with "
	 "B = (m/M)^(1/3) masses x B^3, lengths, strokes and stiffness x B, cubic "
	 "stiffness x 1/B, damping x B^2; occupant and restraint unscaled; "
	 "parameters given in params are used as given"},
	{"scale_with_mass", "", "default true. false: vehicle_mass_kg changes only the "
	 "vehicle masses (each times m/M, so they keep their shares); stiffness, "
	 "damping and strokes stay the model's own. Not with a kamal 'vehicle'"},
	{"end_time_s", "s", "simulated duration, 0.001 to 2, default 0.2; a crash "
	 "still moving toward the barrier at the end makes the result invalid"},
	{"sample_rate_hz", "Hz", "output sampling rate, 100 to 100000, default 10000"},
	{"pulse", "", "default false; true includes the sampled time histories"},
	{"design", "", "design factors of the model (lambda1, mu1, ...)"},
	{"params", "", "parameter overrides, each range-checked, used unscaled"},
	{"target", "", "own target pulse for delta_err_g {name, points, phases_s}; "
	 "default by speed band"},
	{"solver", "", "{\"integrator\": \"dopri5\" (default) | \"cvode\"}"},
	{"structure", "", "the chain models' structure: {\"unloading\": \"elastic\" "
	 "(default: it gives back almost all it took, the vehicle rebounds at almost "
	 "its impact speed) | \"plastic\", \"unloading_slope_n_per_m\": k (default "
	 "5e7 x B)}"},
	{"load_case", "", "the collision partner (SPEC 12, docs/load_cases.md): "
	 "{\"type\": \"rigid_barrier\" (default) | \"moving_barrier\" (mass_kg, "
	 "speed_kmh, face) | \"deformable_barrier\" (face) | \"vehicle\" (partner "
	 "{model, vehicle_mass_kg, design, params, structure, vehicle}, speed_kmh), "
	 "\"overlap\": (0, 1] (a 1-D reading, no yaw)}; a face is \"odb\", "
	 "\"mpdb\" or {force_deflection_n, unloading_slope_n_per_m, mass_kg}"},
	{NULL, NULL, NULL},
};

void scenario_release(struct scenario *sc)
{
	if (sc->model_data && sc->model_data_free)
		sc->model_data_free(sc->model_data);
	json_decref(sc->model_data_json);
	sc->model_data = NULL;
	sc->model_data_json = NULL;
}

int scenario_copy(struct scenario *dst, const struct scenario *src,
		  struct err *e)
{
	*dst = *src;
	dst->model_data = NULL;
	dst->model_data_free = NULL;
	dst->model_data_json = NULL;
	if (!src->model_data)
		return 0;
	/* the data as bytes, of the size the model's table declares; its
	 * canonical JSON (for the id) copied beside it */
	size_t n = src->model->data_size;
	if (!n)
		return err_set(e, ERR_INTERNAL, "model '%s' carries data but declares "
			       "no data_size", src->model->id);
	dst->model_data = xmalloc(n);
	memcpy(dst->model_data, src->model_data, n);
	dst->model_data_free = free;
	dst->model_data_json = json_deep_copy(src->model_data_json);
	return 0;
}

static int in_list(const char *const *list, const char *key)
{
	for (int i = 0; list && list[i]; i++)
		if (strcmp(list[i], key) == 0)
			return 1;
	return 0;
}

/* A number field within [lo, hi]; 0 ok, -1 with e naming it. */
static int get_number(json_t *v, const char *field, double lo, double hi,
		      double *out, struct err *e)
{
	if (!json_is_number(v))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a number, got %s",
				 field, json_is_string(v) ? "a string"
				 : json_is_boolean(v) ? "a boolean"
				 : json_is_null(v) ? "null"
				 : json_is_object(v) ? "an object" : "an array");
	double x = json_number_value(v);
	if (!isfinite(x))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be finite", field);
	if (x < lo || x > hi)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be in [%g, %g], got %g",
				 field, lo, hi, x);
	*out = x + 0.0; /* -0.0 is 0: one number, one canonical text, one id */
	return 0;
}

static int parse_map(json_t *obj, const char *what, const struct model *m,
		     const struct model_param *table, int n, double *vals,
		     unsigned char *set, struct err *e)
{
	const char *key;
	json_t *v;
	char field[96];

	if (!json_is_object(obj))
		return err_field(e, ERR_BAD_INPUT, what, "'%s' must be an object", what);
	json_object_foreach(obj, key, v) {
		int i;
		for (i = 0; i < n; i++)
			if (strcmp(table[i].name, key) == 0)
				break;
		snprintf(field, sizeof(field), "%s.%s", what, key);
		if (i == n) {
			char names[256] = "";
			for (int k = 0; k < n; k++) {
				if (strlen(names) + strlen(table[k].name) + 3 >= sizeof(names))
					break;
				if (k)
					strcat(names, ", ");
				strcat(names, table[k].name);
			}
			return err_field(e, ERR_BAD_INPUT, field,
					 "'%s': model '%s' has no %s '%s' (it has: %s)",
					 field, m->id, strstr(what, "design") ? "design factor"
					 : "parameter", key, n ? names : "none");
		}
		if (get_number(v, field, table[i].min, table[i].max, &vals[i], e))
			return -1;
		if (set)
			set[i] = 1;
	}
	return 0;
}

/* "phases_s" of a target (absent: one phase over the points). */
static int target_phases(json_t *ph, struct target_pulse *tp, struct err *e)
{
	if (!ph) {
		tp->n_phases = 1;
		tp->phase_s[0] = tp->t_s[0];
		tp->phase_s[1] = tp->t_s[tp->n - 1];
		return 0;
	}
	if (!json_is_array(ph) || json_array_size(ph) < 2 ||
	    json_array_size(ph) > TARGET_MAX_PHASES + 1)
		return err_field(e, ERR_BAD_INPUT, "target.phases_s", "'target.phases_s' must be "
				 "an array of 2 to %d increasing boundary times",
				 TARGET_MAX_PHASES + 1);
	for (size_t i = 0; i < json_array_size(ph); i++) {
		char f[64];
		snprintf(f, sizeof(f), "target.phases_s[%zu]", i);
		if (get_number(json_array_get(ph, i), f, 0, SCENARIO_MAX_END_TIME_S,
			       &tp->phase_s[i], e))
			return -1;
		if (i && tp->phase_s[i] <= tp->phase_s[i - 1])
			return err_field(e, ERR_BAD_INPUT, f, "'%s': boundaries must increase", f);
	}
	tp->n_phases = (int)json_array_size(ph) - 1;
	return 0;
}

/* Where "test" references are resolved (scenario_set_test_source). */
static const struct test_source *test_source;

void scenario_set_test_source(const struct test_source *src)
{
	test_source = src;
}

const struct test_source *scenario_test_source(void)
{
	return test_source;
}

/* A target from a measured test: {"test": REF, "channel": SEL, "cfc": 60
 * (default), "name", "phases_s"}: the test REF names (resolved by the
 * installed test source: a stored test's id in the daemon, a path in the
 * CLI), its vehicle pulse from time zero, filtered, as TARGET_MAX_POINTS
 * points (the canonical scenario holds the points, so its id follows the
 * test's content). */
static int target_from_test(json_t *t, struct target_pulse *tp, struct err *e)
{
	json_t *ref = json_object_get(t, "test"), *ch = json_object_get(t, "channel");
	struct sig_test st;
	double cfc = 60;
	int rc;

	if (!json_is_string(ref))
		return err_field(e, ERR_BAD_INPUT, "target.test", "'target.test' must be a path or a "
				 "stored test's id");
	if (ch && !json_is_string(ch))
		return err_field(e, ERR_BAD_INPUT, "target.channel", "'target.channel' must be a "
				 "channel selector");
	if (json_object_get(t, "points"))
		return err_field(e, ERR_BAD_INPUT, "target.points", "'target' takes points or a test, "
				 "not both");
	if (json_object_get(t, "cfc") &&
	    (get_number(json_object_get(t, "cfc"), "target.cfc", 0, 1000, &cfc, e) ||
	     (cfc != 0 && !j211_valid_cfc((int)cfc))))
		return err_field(e, ERR_BAD_INPUT, "target.cfc", "'target.cfc' must be 60, 180, 600 or "
				 "1000 (0: none)");
	sig_test_init(&st);
	rc = testref_load(test_source, json_string_value(ref), &st, e);
	if (rc == 0)
		rc = testref_pulse_points(&st, json_string_value(ref), ch ? json_string_value(ch)
					  : NULL, (int)cfc, TARGET_MAX_POINTS, tp->t_s,
					  tp->decel_g, &tp->n, tp->name, sizeof tp->name, e);
	sig_test_release(&st);
	if (rc) {
		char msg[sizeof e->msg];
		snprintf(msg, sizeof msg, "%s", e->msg);
		return err_field(e, ERR_BAD_INPUT, e->field[0] ? e->field : "target.test", "'target.test': %s",
				 msg);
	}
	for (int i = 0; i < tp->n; i++)   /* what the canonical form must read back */
		if (!(tp->t_s[i] <= SCENARIO_MAX_END_TIME_S) || !(fabs(tp->decel_g[i]) <= 500))
			return err_field(e, ERR_BAD_INPUT, "target.test", "'target.test': the pulse must "
					 "lie within %g s of time zero and 500 g",
					 SCENARIO_MAX_END_TIME_S);
	return 0;
}

static int parse_target(json_t *t, struct scenario *sc, struct err *e)
{
	json_t *pts;
	const char *key;
	json_t *v;
	struct target_pulse *tp = &sc->target;

	if (!json_is_object(t))
		return err_field(e, ERR_BAD_INPUT, "target", "'target' must be an object "
				 "{\"points\": [[t_s, decel_g], ...], \"phases_s\": [...]}");
	json_object_foreach(t, key, v) {
		if (strcmp(key, "points") && strcmp(key, "phases_s") &&
		    strcmp(key, "name") && strcmp(key, "test") && strcmp(key, "channel") &&
		    strcmp(key, "cfc"))
			return err_field(e, ERR_BAD_INPUT, "target", "'target.%s' is not a field (points, "
					 "phases_s, name; or test, channel, cfc)", key);
	}
	memset(tp, 0, sizeof(*tp));
	json_t *name = json_object_get(t, "name");
	if (name && !json_is_string(name))
		return err_field(e, ERR_BAD_INPUT, "target.name", "'target.name' must be a string");
	snprintf(tp->name, sizeof(tp->name), "%s", name ? json_string_value(name) : "user");
	if (json_object_get(t, "test")) {
		if (target_from_test(t, tp, e))
			return -1;
		if (name)
			snprintf(tp->name, sizeof(tp->name), "%s", json_string_value(name));
		return target_phases(json_object_get(t, "phases_s"), tp, e);
	}
	pts = json_object_get(t, "points");
	if (!json_is_array(pts) || json_array_size(pts) < 2 ||
	    json_array_size(pts) > TARGET_MAX_POINTS)
		return err_field(e, ERR_BAD_INPUT, "target.points", "'target.points' must be "
				 "an array of 2 to %d [t_s, decel_g] pairs", TARGET_MAX_POINTS);
	for (size_t i = 0; i < json_array_size(pts); i++) {
		json_t *p = json_array_get(pts, i);
		char f[64];
		snprintf(f, sizeof(f), "target.points[%zu]", i);
		if (!json_is_array(p) || json_array_size(p) != 2)
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a pair [t_s, decel_g]", f);
		if (get_number(json_array_get(p, 0), f, 0, SCENARIO_MAX_END_TIME_S,
			       &tp->t_s[i], e) ||
		    get_number(json_array_get(p, 1), f, -500, 500, &tp->decel_g[i], e))
			return -1;
		if (i && tp->t_s[i] < tp->t_s[i - 1])
			return err_field(e, ERR_BAD_INPUT, f, "'%s': times must not decrease", f);
	}
	tp->n = (int)json_array_size(pts);
	return target_phases(json_object_get(t, "phases_s"), tp, e);
}

/* The number fields of a scenario, read in this order. */
static const struct {
	const char *name;
	double lo, hi;
	size_t off;
	int required;
} scenario_numbers[] = {
	{"speed_kmh", 0, SCENARIO_MAX_SPEED_KMH, offsetof(struct scenario, speed_kmh), 1},
	{"vehicle_mass_kg", 100, 10000, offsetof(struct scenario, vehicle_mass_kg), 0},
	{"end_time_s", 1e-3, SCENARIO_MAX_END_TIME_S, offsetof(struct scenario, end_time_s), 0},
	{"sample_rate_hz", SCENARIO_MIN_RATE_HZ, SCENARIO_MAX_RATE_HZ,
	 offsetof(struct scenario, sample_rate_hz), 0},
};

static int check_keys(json_t *obj, const char *const *allow_extra, struct err *e)
{
	const char *key;
	json_t *v;

	if (!json_is_object(obj))
		return err_field(e, ERR_BAD_INPUT, "", "a scenario must be a JSON object");
	json_object_foreach(obj, key, v) {
		if (!in_list(scenario_keys, key) && !in_list(allow_extra, key) &&
		    strcmp(key, "vehicle"))
			return err_field(e, ERR_BAD_INPUT, key, "'%s' is not a scenario field "
					 "(model, speed_kmh, vehicle_mass_kg, scale_with_mass, "
					 "design, params, end_time_s, sample_rate_hz, pulse, "
					 "target, solver, structure, load_case)", key);
	}
	return 0;
}

/* The model, with every parameter and design factor at its default. */
static int parse_model(json_t *obj, struct scenario *sc, struct err *e)
{
	json_t *v = json_object_get(obj, "model");
	const struct model *m;

	if (!v)
		return err_field(e, ERR_BAD_INPUT, "model", "'model' is required");
	if (!json_is_string(v))
		return err_field(e, ERR_BAD_INPUT, "model", "'model' must be a string");
	m = model_find(json_string_value(v));
	if (!m) {
		char ids[256] = "";
		for (int i = 0; model_table[i]; i++) {
			if (i)
				strcat(ids, ", ");
			strncat(ids, model_table[i]->id, sizeof(ids) - strlen(ids) - 3);
		}
		return err_field(e, ERR_BAD_INPUT, "model", "'model': unknown model '%.40s' "
				 "(known: %s)", json_string_value(v), ids);
	}
	sc->model = m;
	for (int i = 0; i < m->n_params; i++)
		sc->params[i] = m->params[i].def;
	for (int i = 0; i < m->n_design; i++)
		sc->design[i] = m->design[i].def;
	sc->vehicle_mass_kg = model_own_mass(m);
	return 0;
}

static int parse_numbers(json_t *obj, struct scenario *sc, struct err *e)
{
	size_t n = sizeof scenario_numbers / sizeof scenario_numbers[0];

	for (size_t i = 0; i < n; i++) {
		const char *name = scenario_numbers[i].name;
		json_t *v = json_object_get(obj, name);
		if (!v && scenario_numbers[i].required)
			return err_field(e, ERR_BAD_INPUT, name, "'%s' is required", name);
		if (v && get_number(v, name, scenario_numbers[i].lo, scenario_numbers[i].hi,
				    (double *)((char *)sc + scenario_numbers[i].off), e))
			return -1;
	}
	return budget_check(BUDGET_PULSE_SAMPLES, "sample_rate_hz",
			    sc->end_time_s * sc->sample_rate_hz + 1, e);
}

/* "solver": {"integrator": "dopri5" | "cvode"}. */
static int parse_solver(json_t *v, struct scenario *sc, struct err *e)
{
	const char *key, *name;
	json_t *x;

	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, "solver", "'solver' must be an object "
				 "{\"integrator\": \"dopri5\" | \"cvode\"}");
	json_object_foreach(v, key, x)
		if (strcmp(key, "integrator"))
			return err_field(e, ERR_BAD_INPUT, "solver", "'solver.%s' is not a field "
					 "(integrator)", key);
	x = json_object_get(v, "integrator");
	name = json_string_value(x);
	if (x && (!name || (sc->integrator = solve_integrator_find(name)) < 0)) {
		sc->integrator = SOLVE_DOPRI5;
		return err_field(e, ERR_BAD_INPUT, "solver.integrator", "'solver.integrator' must be "
				 "one of dopri5, cvode, got %s%.40s%s", name ? "'" : "",
				 name ? name : "a non-string", name ? "'" : "");
	}
	return 0;
}

/* "structure": {"unloading": "elastic" | "plastic",
 * "unloading_slope_n_per_m": k} at path what. */
static int parse_structure(json_t *v, const char *what,
			   struct scenario_structure *st, struct err *e)
{
	const char *key;
	json_t *x;
	char f[96];

	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, what, "'%s' must be an object {\"unloading\": "
				 "\"elastic\" | \"plastic\", \"unloading_slope_n_per_m\": k}",
				 what);
	json_object_foreach(v, key, x) {
		if (strcmp(key, "unloading") && strcmp(key, "unloading_slope_n_per_m")) {
			snprintf(f, sizeof(f), "%s.%s", what, key);
			return err_field(e, ERR_BAD_INPUT, f, "'%s' is not a field (unloading, "
					 "unloading_slope_n_per_m)", f);
		}
	}
	snprintf(f, sizeof(f), "%s.unloading", what);
	x = json_object_get(v, "unloading");
	if (x) {
		const char *u = json_string_value(x);
		if (!u || (strcmp(u, "elastic") && strcmp(u, "plastic")))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be \"elastic\" or \"plastic\"", f);
		st->plastic = strcmp(u, "plastic") == 0;
	}
	snprintf(f, sizeof(f), "%s.unloading_slope_n_per_m", what);
	x = json_object_get(v, "unloading_slope_n_per_m");
	if (x) {
		if (!st->plastic)
			return err_field(e, ERR_BAD_INPUT, f, "'%s' needs \"unloading\": \"plastic\"", f);
		if (get_number(x, f, 1e3, 1e11, &st->unload_k, e))
			return -1;
	}
	return 0;
}

/* A face: a preset name or {force_deflection_n, unloading_slope_n_per_m,
 * mass_kg}. */
static int parse_face(json_t *v, struct collision_face *f, struct err *e)
{
	const char *fld = "load_case.face", *key;
	json_t *x;

	if (json_is_string(v)) {
		if (collision_face_preset(json_string_value(v), f) == 0)
			return 0;
		return err_field(e, ERR_BAD_INPUT, fld, "'%s': unknown preset '%.40s' (odb, mpdb)",
				 fld, json_string_value(v));
	}
	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, fld, "'%s' must be \"odb\", \"mpdb\" or an object "
				 "{force_deflection_n, unloading_slope_n_per_m, mass_kg}", fld);
	json_object_foreach(v, key, x)
		if (strcmp(key, "force_deflection_n") && strcmp(key, "unloading_slope_n_per_m") &&
		    strcmp(key, "mass_kg"))
			return err_field(e, ERR_BAD_INPUT, fld, "'%s.%s' is not a field "
					 "(force_deflection_n, unloading_slope_n_per_m, mass_kg)",
					 fld, key);
	memset(f, 0, sizeof(*f));
	x = json_object_get(v, "force_deflection_n");
	if (!json_is_array(x) || json_array_size(x) < 1 ||
	    json_array_size(x) > FACE_MAX_POINTS)
		return err_field(e, ERR_BAD_INPUT, "load_case.face.force_deflection_n",
				 "'load_case.face.force_deflection_n' must be an array of 1 "
				 "to %d [d_m, F_n] points", FACE_MAX_POINTS);
	for (size_t i = 0; i < json_array_size(x); i++) {
		json_t *p = json_array_get(x, i);
		char pf[80];
		snprintf(pf, sizeof(pf), "load_case.face.force_deflection_n[%zu]", i);
		if (!json_is_array(p) || json_array_size(p) != 2)
			return err_field(e, ERR_BAD_INPUT, pf, "'%s' must be [d_m, F_n]", pf);
		if (get_number(json_array_get(p, 0), pf, 0, 10, &f->d_m[i], e) ||
		    get_number(json_array_get(p, 1), pf, -1e12, 1e12, &f->f_n[i], e))
			return -1;
	}
	f->n = (int)json_array_size(x);
	if (!(x = json_object_get(v, "unloading_slope_n_per_m")))
		return err_field(e, ERR_BAD_INPUT, "load_case.face.unloading_slope_n_per_m",
				 "'load_case.face.unloading_slope_n_per_m' is required");
	if (get_number(x, "load_case.face.unloading_slope_n_per_m", 0, 1e11,
		       &f->unload_k, e))
		return -1;
	if (!(x = json_object_get(v, "mass_kg")))
		return err_field(e, ERR_BAD_INPUT, "load_case.face.mass_kg",
				 "'load_case.face.mass_kg' is required");
	if (get_number(x, "load_case.face.mass_kg", 0.1, 1e4, &f->mass_kg, e))
		return -1;
	/* increasing deflections, forces >= 0, the slope at least the
	 * curve's steepest (the core's check names the point) */
	if (collision_face_check(f, "load_case.face", e)) {
		const char *b = strchr(e->msg, '\''), *q = b ? strchr(b + 1, '\'') : NULL;
		if (b && q && (size_t)(q - b - 1) < sizeof(e->field))
			snprintf(e->field, sizeof(e->field), "%.*s", (int)(q - b - 1), b + 1);
		return -1;
	}
	return 0;
}

/* A partner's own model data (a kamal "vehicle" file), parsed by its
 * format's hook on a scenario of the partner's model and kept by value;
 * errors named "load_case.partner.vehicle...".  As for the subject, a
 * partner mass left at the model's own becomes the vehicle's own. */
static int parse_partner_data(json_t *x, struct scenario_partner *p, int mass_given,
			      struct err *e)
{
	const struct model_data_hooks *h = model_data_hooks(p->model);
	struct scenario *sc;
	int rc;

	if (!h || !h->from_json)
		return err_field(e, ERR_BAD_INPUT, "load_case.partner.vehicle",
				 "'load_case.partner.vehicle': model '%s' takes no "
				 "vehicle data", p->model->id);
	if (p->model->data_size > sizeof(p->data))
		return err_field(e, ERR_INTERNAL, "load_case.partner.vehicle", "model '%s' "
				 "carries %zu bytes of data, a partner holds %zu",
				 p->model->id, p->model->data_size, sizeof(p->data));
	sc = xmalloc(sizeof(*sc));
	scenario_init(sc);
	sc->model = p->model;
	sc->vehicle_mass_kg = mass_given ? p->vehicle_mass_kg : model_own_mass(p->model);
	rc = h->from_json(x, sc, e);
	if (rc == 0) {
		memcpy(p->data, sc->model_data, p->model->data_size);
		p->has_data = 1;
		p->vehicle_mass_kg = sc->vehicle_mass_kg;
	} else {
		char fld[sizeof(e->field)], msg[sizeof(e->msg)];
		snprintf(fld, sizeof(fld), "load_case.partner.%.70s", e->field);
		snprintf(msg, sizeof(msg), "'load_case.partner.%.190s", e->msg[0] == '\'' ?
			 e->msg + 1 : e->msg);
		err_field(e, e->status, fld, "%s", msg);
	}
	scenario_release(sc);
	free(sc);
	return rc;
}

/* The partner of a vehicle load case, any model with its own mass,
 * design, params, structure and model data (a kamal partner's own
 * vehicle file). */
static int parse_partner(json_t *v, struct scenario_partner *p, struct err *e)
{
	static const char *const keys[] = {"model", "vehicle_mass_kg", "design",
					   "params", "structure", "vehicle", NULL};
	const char *key;
	json_t *x;
	char f[96];

	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, "load_case.partner", "'load_case.partner' must "
				 "be an object {model, vehicle_mass_kg, design, params, "
				 "structure, vehicle}");
	json_object_foreach(v, key, x)
		if (!in_list(keys, key)) {
			snprintf(f, sizeof(f), "load_case.partner.%s", key);
			return err_field(e, ERR_BAD_INPUT, f, "'%s' is not a partner field (model, "
					 "vehicle_mass_kg, design, params, structure, vehicle)", f);
		}
	x = json_object_get(v, "model");
	if (!json_is_string(x) || !(p->model = model_find(json_string_value(x))))
		return err_field(e, ERR_BAD_INPUT, "load_case.partner.model", "'load_case.partner."
				 "model' must name a model (crashpulse models)");
	const struct model *m = p->model;
	for (int i = 0; i < m->n_params; i++)
		p->params[i] = m->params[i].def;
	for (int i = 0; i < m->n_design; i++)
		p->design[i] = m->design[i].def;
	p->vehicle_mass_kg = model_own_mass(m);
	if ((x = json_object_get(v, "vehicle_mass_kg")) &&
	    get_number(x, "load_case.partner.vehicle_mass_kg", 100, 10000,
		       &p->vehicle_mass_kg, e))
		return -1;
	if ((x = json_object_get(v, "design")) &&
	    parse_map(x, "load_case.partner.design", m, m->design, m->n_design,
		      p->design, NULL, e))
		return -1;
	if ((x = json_object_get(v, "params")) &&
	    parse_map(x, "load_case.partner.params", m, m->params, m->n_params,
		      p->params, p->params_set, e))
		return -1;
	if ((x = json_object_get(v, "structure")) &&
	    parse_structure(x, "load_case.partner.structure", &p->structure, e))
		return -1;
	if ((x = json_object_get(v, "vehicle")) &&
	    parse_partner_data(x, p, json_object_get(v, "vehicle_mass_kg") != NULL, e))
		return -1;
	return 0;
}

/* The load case's keys and its type: the type's index, or -1 with e set
 * (an unknown key, an unknown type, a field the type does not take). */
static int load_case_type(json_t *v, struct err *e)
{
	static const char *const types[] = {"rigid_barrier", "moving_barrier",
					    "deformable_barrier", "vehicle", NULL};
	static const char *const keys[] = {"type", "mass_kg", "speed_kmh", "face",
					   "partner", "overlap", NULL};
	const char *key;
	json_t *x;
	char f[64];
	int t;

	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, "load_case", "'load_case' must be an object "
				 "{\"type\": ...}");
	json_object_foreach(v, key, x)
		if (!in_list(keys, key)) {
			snprintf(f, sizeof(f), "load_case.%.40s", key);
			return err_field(e, ERR_BAD_INPUT, f, "'%s' is not a load_case field (type, "
					 "mass_kg, speed_kmh, face, partner, overlap)", f);
		}
	x = json_object_get(v, "type");
	const char *tn = json_string_value(x);
	for (t = 0; tn && types[t]; t++)
		if (strcmp(types[t], tn) == 0)
			break;
	if (!tn || !types[t])
		return err_field(e, ERR_BAD_INPUT, "load_case.type", "'load_case.type' must be one "
				 "of rigid_barrier, moving_barrier, deformable_barrier, "
				 "vehicle");
	/* the fields each type takes */
	const struct { const char *k; int ok; } allowed[] = {
		{"mass_kg", t == COLLISION_MOVING_BARRIER},
		{"speed_kmh", t == COLLISION_MOVING_BARRIER || t == COLLISION_VEHICLE},
		{"face", t == COLLISION_MOVING_BARRIER || t == COLLISION_DEFORMABLE_BARRIER},
		{"partner", t == COLLISION_VEHICLE},
		{"overlap", t != COLLISION_RIGID_BARRIER}};
	for (size_t i = 0; i < sizeof allowed / sizeof *allowed; i++)
		if (json_object_get(v, allowed[i].k) && !allowed[i].ok) {
			snprintf(f, sizeof(f), "load_case.%s", allowed[i].k);
			return err_field(e, ERR_BAD_INPUT, f, "'%s' does not apply to a %s", f, tn);
		}
	return t;
}

/* A moving barrier's mass (required). */
static int parse_trolley_mass(json_t *v, struct scenario_load_case *lc, struct err *e)
{
	json_t *x = json_object_get(v, "mass_kg");

	if (!x)
		return err_field(e, ERR_BAD_INPUT, "load_case.mass_kg", "'load_case.mass_kg' "
				 "is required for a moving barrier");
	if (!json_is_number(x))
		return err_field(e, ERR_BAD_INPUT, "load_case.mass_kg", "'load_case.mass_kg' "
				 "must be a number");
	double M = json_number_value(x);
	if (!(M > 0) || M > COLLISION_MAX_TROLLEY_KG)
		return err_field(e, ERR_BAD_INPUT, "load_case.mass_kg", "'load_case.mass_kg' "
				 "must be in (0, 1e8] kg, got %g", M);
	lc->spec.trolley_mass_kg = M + 0.0;
	return 0;
}

static int parse_load_case(json_t *v, struct scenario *sc, struct err *e)
{
	struct scenario_load_case *lc = &sc->load_case;
	json_t *x;
	int t = load_case_type(v, e);

	if (t < 0)
		return -1;
	lc->spec.type = t;
	if (t == COLLISION_MOVING_BARRIER && parse_trolley_mass(v, lc, e))
		return -1;
	if ((x = json_object_get(v, "speed_kmh")) &&
	    get_number(x, "load_case.speed_kmh", 0, SCENARIO_MAX_SPEED_KMH,
		       &lc->spec.partner_speed_kmh, e))
		return -1;
	if ((x = json_object_get(v, "face")) && parse_face(x, &lc->spec.face, e))
		return -1;
	if (t == COLLISION_DEFORMABLE_BARRIER && !lc->spec.face.n)
		return err_field(e, ERR_BAD_INPUT, "load_case.face", "'load_case.face' is required "
				 "for a deformable barrier (\"odb\", \"mpdb\" or a curve)");
	if (t == COLLISION_VEHICLE) {
		if (!(x = json_object_get(v, "partner")))
			return err_field(e, ERR_BAD_INPUT, "load_case.partner", "'load_case.partner' "
					 "is required for a vehicle load case");
		if (parse_partner(x, &lc->partner, e))
			return -1;
	}
	if ((x = json_object_get(v, "overlap"))) {
		if (!json_is_number(x) || !(json_number_value(x) > 0) ||
		    json_number_value(x) > 1)
			return err_field(e, ERR_BAD_INPUT, "load_case.overlap", "'load_case.overlap' "
					 "must be a number in (0, 1]");
		lc->overlap = json_number_value(x) + 0.0;
	}
	return 0;
}

int scenario_load_case_from_json(json_t *v, struct scenario_load_case *lc,
				  struct err *e)
{
	struct scenario *sc = xmalloc(sizeof(*sc));
	int rc;

	scenario_init(sc);
	rc = parse_load_case(v, sc, e);
	*lc = sc->load_case;
	free(sc);
	return rc;
}

int load_cases_from_json(json_t *v, const char *field,
			 struct scenario_case *cases, int max, int *n_out,
			 struct err *e)
{
	*n_out = 0;
	if (!json_is_array(v) || json_array_size(v) < 1 ||
	    json_array_size(v) > (size_t)max)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be an array of 1 "
				 "to %d {\"name\", \"speed_kmh\", \"load_case\"}", field,
				 max);
	for (size_t i = 0; i < json_array_size(v); i++) {
		json_t *c = json_array_get(v, i), *x;
		struct scenario_case *oc = &cases[i];
		const char *key, *n;
		char f[64];
		snprintf(f, sizeof(f), "%.40s[%zu]", field, i);
		if (!json_is_object(c))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be an object", f);
		json_object_foreach(c, key, x)
			if (strcmp(key, "name") && strcmp(key, "speed_kmh") &&
			    strcmp(key, "load_case"))
				return err_field(e, ERR_BAD_INPUT, f, "'%s.%.40s' is not a "
						 "field (name, speed_kmh, load_case)", f, key);
		n = json_string_value(json_object_get(c, "name"));
		size_t len = n ? strlen(n) : 0;
		int okname = len > 0 && len < sizeof(oc->name);
		for (size_t k = 0; okname && k < len; k++)
			okname = isalnum((unsigned char)n[k]) || strchr("._-", n[k]);
		if (!okname)
			return err_field(e, ERR_BAD_INPUT, f, "'%s.name' must be 1 to %zu "
					 "letters, digits, '.', '_' or '-'", f,
					 sizeof(oc->name) - 1);
		for (size_t k = 0; k < i; k++)
			if (strcmp(cases[k].name, n) == 0)
				return err_field(e, ERR_BAD_INPUT, f, "'%s.name': '%s' is a "
						 "duplicate", f, n);
		snprintf(oc->name, sizeof(oc->name), "%s", n);
		x = json_object_get(c, "speed_kmh");
		if (!json_is_number(x) || !(json_number_value(x) >= 0) ||
		    json_number_value(x) > SCENARIO_MAX_SPEED_KMH)
			return err_field(e, ERR_BAD_INPUT, f, "'%s.speed_kmh' must be a "
					 "number in [0, %g]", f, SCENARIO_MAX_SPEED_KMH);
		oc->speed_kmh = json_number_value(x) + 0.0;
		memset(&oc->lc, 0, sizeof(oc->lc));
		oc->lc.overlap = 1;
		if ((x = json_object_get(c, "load_case")) &&
		    scenario_load_case_from_json(x, &oc->lc, e)) {
			char fld[sizeof(e->field)], msg[sizeof(e->msg)];
			snprintf(fld, sizeof(fld), "%.20s.%.70s", f, e->field);
			snprintf(msg, sizeof(msg), "%.20s: %.200s", f, e->msg);
			return err_field(e, ERR_BAD_INPUT, fld, "%s", msg);
		}
		(*n_out)++;
	}
	return 0;
}


/* pulse, design, params, target and the model's own data. */
static int parse_rest(json_t *obj, struct scenario *sc, struct err *e)
{
	const struct model *m = sc->model;
	json_t *v;

	if ((v = json_object_get(obj, "solver")) && parse_solver(v, sc, e))
		return -1;
	if ((v = json_object_get(obj, "pulse"))) {
		if (!json_is_boolean(v))
			return err_field(e, ERR_BAD_INPUT, "pulse", "'pulse' must be true or false");
		sc->pulse = json_is_true(v);
	}
	if ((v = json_object_get(obj, "scale_with_mass"))) {
		if (!json_is_boolean(v))
			return err_field(e, ERR_BAD_INPUT, "scale_with_mass", "'scale_with_mass' "
					 "must be true or false");
		sc->scale_with_mass = json_is_true(v);
	}
	if ((v = json_object_get(obj, "design")) &&
	    parse_map(v, "design", m, m->design, m->n_design, sc->design, NULL, e))
		return -1;
	if ((v = json_object_get(obj, "params")) &&
	    parse_map(v, "params", m, m->params, m->n_params, sc->params,
		      sc->params_set, e))
		return -1;
	if ((v = json_object_get(obj, "target"))) {
		if (parse_target(v, sc, e))
			return -1;
		sc->target_set = 1;
	} else {
		target_pulse_default(sc->speed_kmh, &sc->target);
	}
	if ((v = json_object_get(obj, "structure"))) {
		if (m->data_format)
			return err_field(e, ERR_BAD_INPUT, "structure", "'structure': model '%s' "
					 "has its own member laws (only the chain models bl, "
					 "id, iv, ed, eidv, evis take it)", m->id);
		if (parse_structure(v, "structure", &sc->structure, e))
			return -1;
	}
	if ((v = json_object_get(obj, "load_case")) && parse_load_case(v, sc, e))
		return -1;
	if ((v = json_object_get(obj, "vehicle"))) {
		const struct model_data_hooks *h = model_data_hooks(m);
		if (!h || strcmp(h->field, "vehicle"))
			return err_field(e, ERR_BAD_INPUT, "vehicle", "'vehicle': model '%s' takes "
					 "no vehicle data (only the kamal models do)", m->id);
		if (h->from_json(v, sc, e))
			return -1;
		/* a user's vehicle is scaled from its own mass (kamal_data.c),
		 * which "only the masses" would undo */
		if (!sc->scale_with_mass)
			return err_field(e, ERR_BAD_INPUT, "scale_with_mass", "'scale_with_mass': "
					 "false is not available with 'vehicle' (set its "
					 "masses in the vehicle instead)");
	}
	return 0;
}

int scenario_from_json(json_t *obj, const char *const *allow_extra,
		       struct scenario *sc, struct err *e)
{
	scenario_init(sc);
	if (check_keys(obj, allow_extra, e) || parse_model(obj, sc, e) ||
	    parse_numbers(obj, sc, e) || parse_rest(obj, sc, e))
		return -1;
	return 0;
}

int scenario_parse(const char *text, size_t len, struct scenario *sc,
		   struct err *e)
{
	json_t *j = json_parse_bounded(text, len, JSON_MAX_DEPTH, e);
	if (!j)
		return -1;
	int rc = scenario_from_json(j, NULL, sc, e);
	json_decref(j);
	if (rc)
		scenario_release(sc);
	return rc;
}

static json_t *structure_canonical(const struct scenario_structure *st,
				   const struct model_inst *mi)
{
	return json_pack("{s:s,s:f}", "unloading", "plastic",
			 "unloading_slope_n_per_m",
			 st->unload_k > 0 ? st->unload_k
			 : STRUCTURE_UNLOAD_K_DEFAULT * mi->scale_b);
}

static json_t *face_canonical(const struct collision_face *f)
{
	json_t *pts = json_array();
	for (int i = 0; i < f->n; i++)
		json_array_append_new(pts, json_pack("[ff]", f->d_m[i], f->f_n[i]));
	return json_pack("{s:o,s:f,s:f}", "force_deflection_n", pts,
			 "unloading_slope_n_per_m", f->unload_k, "mass_kg", f->mass_kg);
}

/* The load case with every field it uses (only when not the wall). */
json_t *scenario_load_case_canonical(const struct scenario_load_case *lc)
{
	static const char *const types[] = {"rigid_barrier", "moving_barrier",
					    "deformable_barrier", "vehicle"};
	json_t *o = json_object();

	json_object_set_new(o, "type", json_string(types[lc->spec.type]));
	json_object_set_new(o, "overlap", json_real(lc->overlap));
	if (lc->spec.type == COLLISION_MOVING_BARRIER)
		json_object_set_new(o, "mass_kg", json_real(lc->spec.trolley_mass_kg));
	if (lc->spec.type != COLLISION_DEFORMABLE_BARRIER)
		json_object_set_new(o, "speed_kmh", json_real(lc->spec.partner_speed_kmh));
	if (lc->spec.face.n)
		json_object_set_new(o, "face", face_canonical(&lc->spec.face));
	if (lc->spec.type == COLLISION_VEHICLE) {
		const struct scenario_partner *p = &lc->partner;
		const struct model *m = p->model;
		struct model_inst *mi = xmalloc(sizeof(*mi));
		json_t *po = json_object(), *d = json_object(), *pp = json_object();
		model_inst_prepare(mi, m, lc->spec.partner_speed_kmh, p->vehicle_mass_kg,
				   p->params, p->params_set, p->design,
				   p->has_data ? p->data : NULL);
		json_object_set_new(po, "model", json_string(m->id));
		json_object_set_new(po, "vehicle_mass_kg", json_real(p->vehicle_mass_kg));
		for (int i = 0; i < m->n_design; i++)
			json_object_set_new(d, m->design[i].name, json_real(p->design[i]));
		for (int i = 0; i < m->n_params; i++)
			json_object_set_new(pp, m->params[i].name, json_real(mi->p[i]));
		json_object_set_new(po, "design", d);
		json_object_set_new(po, "params", pp);
		if (p->structure.plastic)
			json_object_set_new(po, "structure",
					    structure_canonical(&p->structure, mi));
		const struct model_data_hooks *h = model_data_hooks(m);
		if (p->has_data && h && h->data_json)
			json_object_set_new(po, "vehicle", h->data_json(m, p->data));
		json_object_set_new(o, "partner", po);
		free(mi);
	}
	return o;
}

json_t *load_cases_canonical(const struct scenario_case *cases, int n)
{
	json_t *a = json_array();
	for (int k = 0; k < n; k++) {
		json_t *o = json_pack("{s:s,s:f}", "name", cases[k].name,
				      "speed_kmh", cases[k].speed_kmh);
		if (cases[k].lc.spec.type != COLLISION_RIGID_BARRIER)
			json_object_set_new(o, "load_case",
					    scenario_load_case_canonical(&cases[k].lc));
		json_array_append_new(a, o);
	}
	return a;
}

json_t *scenario_canonical(const struct scenario *sc)
{
	const struct model *m = sc->model;
	struct model_inst *mi = xmalloc(sizeof(*mi));
	json_t *o = json_object(), *d = json_object(), *p = json_object();
	json_t *t = json_object(), *pts = json_array(), *ph = json_array();

	scenario_prepare(sc, mi);
	json_object_set_new(o, "model", json_string(m->id));
	json_object_set_new(o, "speed_kmh", json_real(sc->speed_kmh));
	json_object_set_new(o, "vehicle_mass_kg", json_real(sc->vehicle_mass_kg));
	json_object_set_new(o, "end_time_s", json_real(sc->end_time_s));
	json_object_set_new(o, "sample_rate_hz", json_real(sc->sample_rate_hz));
	json_object_set_new(o, "pulse", json_boolean(sc->pulse));
	for (int i = 0; i < m->n_design; i++)
		json_object_set_new(d, m->design[i].name, json_real(sc->design[i]));
	for (int i = 0; i < m->n_params; i++)
		json_object_set_new(p, m->params[i].name, json_real(mi->p[i]));
	json_object_set_new(o, "design", d);
	json_object_set_new(o, "params", p);
	for (int i = 0; i < sc->target.n; i++)
		json_array_append_new(pts, json_pack("[ff]", sc->target.t_s[i],
						     sc->target.decel_g[i]));
	for (int i = 0; i <= sc->target.n_phases; i++)
		json_array_append_new(ph, json_real(sc->target.phase_s[i]));
	json_object_set_new(t, "name", json_string(sc->target.name));
	json_object_set_new(t, "points", pts);
	json_object_set_new(t, "phases_s", ph);
	json_object_set_new(o, "target", t);
	if (sc->model_data_json)
		json_object_set(o, "vehicle", sc->model_data_json);
	/* only when not the default, so the ids of default runs stay */
	if (!sc->scale_with_mass)
		json_object_set_new(o, "scale_with_mass", json_false());
	if (sc->integrator != SOLVE_DOPRI5)
		json_object_set_new(o, "solver", json_pack("{s:s}", "integrator",
				    solve_integrator_names[sc->integrator]));
	if (sc->structure.plastic)
		json_object_set_new(o, "structure", structure_canonical(&sc->structure, mi));
	if (sc->load_case.spec.type != COLLISION_RIGID_BARRIER)
		json_object_set_new(o, "load_case",
				    scenario_load_case_canonical(&sc->load_case));
	free(mi);
	return o;
}

char *scenario_canonical_text(const struct scenario *sc)
{
	json_t *c = scenario_canonical(sc);
	char *text = json_dump_exact(c, 0);

	json_decref(c);
	return text;
}

void scenario_id(const struct scenario *sc, char hex[65])
{
	struct sha256_ctx ctx;
	uint8_t digest[SHA256_DIGEST_SIZE];
	struct strbuf sb;
	char *text;

	/* the text without a tree when the scenario is a plain one */
	strbuf_init(&sb, 1024);
	if (scenario_canonical_write(&sb, sc) == 0) {
		text = strbuf_detach(&sb, NULL);
	} else {
		strbuf_release(&sb);
		text = scenario_canonical_text(sc);
	}

	sha256_init(&ctx);
	sha256_update(&ctx, strlen(CRASHPULSE_VERSION), (const uint8_t *)CRASHPULSE_VERSION);
	sha256_update(&ctx, 1, (const uint8_t *)"\n");
	sha256_update(&ctx, strlen(sc->model->version), (const uint8_t *)sc->model->version);
	sha256_update(&ctx, 1, (const uint8_t *)"\n");
	if (sc->load_case.spec.type == COLLISION_VEHICLE) {
		/* the partner's physics too (only then: today's ids stay) */
		const char *pv = sc->load_case.partner.model->version;
		sha256_update(&ctx, strlen(pv), (const uint8_t *)pv);
		sha256_update(&ctx, 1, (const uint8_t *)"\n");
	}
	sha256_update(&ctx, strlen(text), (const uint8_t *)text);
	sha256_digest(&ctx, SHA256_DIGEST_SIZE, digest);
	static const char xd[] = "0123456789abcdef";
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++) {
		hex[2 * i] = xd[digest[i] >> 4];
		hex[2 * i + 1] = xd[digest[i] & 15];
	}
	hex[64] = 0;
	free(text);
}
