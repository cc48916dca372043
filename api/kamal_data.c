/*
 * This file contains the kamal vehicle file (kamal_data.h): the mapping
 * between its JSON layout and the vehicle rows of the kamal models'
 * parameter table, the scenario hook for a user's vehicle, the embedded
 * default file and the per-member energy account.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "kamal_data.h"
#include "model_data.h"

/* build/gen/kamal_json.c, generated from models/data/kamal.json */
extern const char kamal_default_json[];

enum { KD_NPT = 6, KD_NMEM = 8 };

static const char *const member_ids[KD_NMEM] = {
	"F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8"};
static const char *const member_names[KD_NMEM] = {
	"torque box", "front frame", "driveline", "sheet metal", "firewall",
	"radiator", "engine mount", "transmission mount"};
/* The fixed layout of the model (kamal.c): what each member lies between. */
static const char *const member_between[KD_NMEM][2] = {
	{"body", "cross_member"}, {"barrier", "cross_member"},
	{"body", "engine"}, {"barrier", "body"}, {"body", "engine"},
	{"barrier", "engine"}, {"engine", "cross_member"}, {"engine", "body"}};
static const char *const mass_keys[3] = {"body", "engine", "cross_member"};
static const char *const mass_params[3] = {"m1", "m2", "m3"};

static int kamal_is_model(const struct model *m)
{
	return m && m->data_format && strcmp(m->data_format, "kamal_vehicle") == 0;
}

int kamal_vehicle_rows(const struct model *m)
{
	int i = kamal_is_model(m) ? model_param_index(m, "m_o") : -1;
	return i > 0 ? i : 0;
}

void kamal_fold_scales(const struct model *m, double *vals)
{
	char name[32];

	for (int j = 0; j < KD_NMEM; j++) {
		snprintf(name, sizeof(name), "%s_scale", member_ids[j]);
		int is = model_param_index(m, name);
		double s = vals[is];
		for (int r = 0; r < (j >= 6 ? 2 : 1); r++) {
			for (int k = 1; k <= KD_NPT; k++) {
				snprintf(name, sizeof(name), "%s%s_f%d", member_ids[j],
					 r ? "r" : "", k);
				vals[model_param_index(m, name)] *= s;
			}
		}
		vals[is] = 1;
	}
}

/* Set parameter `name` from JSON number v (range-checked by the table). */
static int put(const struct model *m, double *vals, const char *name, json_t *v,
	       const char *field, struct err *e)
{
	int i = model_param_index(m, name);

	if (i < 0)
		return err_field(e, 500, field, "model '%s' has no parameter '%s'",
				 m->id, name);
	if (!json_is_number(v))
		return err_field(e, 400, field, "'%s' must be a number", field);
	double x = json_number_value(v);
	const struct model_param *p = &m->params[i];
	if (!isfinite(x) || x < p->min || x > p->max)
		return err_field(e, 400, field, "'%s' must be in [%g, %g] %s, got %g",
				 field, p->min, p->max, p->unit, x);
	vals[i] = x + 0.0; /* -0.0 is 0 */
	return 0;
}

static int only_keys(json_t *o, const char *field, const char *const *keys,
		     struct err *e)
{
	const char *k;
	json_t *v;

	if (!json_is_object(o))
		return err_field(e, 400, field, "'%s' must be an object", field);
	json_object_foreach(o, k, v) {
		int ok = 0;
		for (int i = 0; keys[i]; i++)
			ok |= strcmp(keys[i], k) == 0;
		if (!ok)
			return err_field(e, 400, field, "'%s.%s' is not a field", field, k);
	}
	return 0;
}

static int parse_curve(json_t *c, const struct model *m, double *vals,
		       const char *law, const char *field, struct err *e)
{
	/* force_N: the spelling before newtons were _n everywhere, still
	 * read (shipped and users' vehicle files use it) */
	static const char *const keys[] = {"deflection_m", "force_n", "force_N", NULL};
	char f[160], name[32];
	int any_force = 0;

	if (only_keys(c, field, keys, e))
		return -1;
	const char *fk = json_object_get(c, "force_n") ? "force_n" : "force_N";
	json_t *d = json_object_get(c, "deflection_m"), *F = json_object_get(c, fk);
	size_t n = json_array_size(d);
	if (json_object_get(c, "force_n") && json_object_get(c, "force_N"))
		return err_field(e, 400, field, "'%s': force_n and its old spelling "
				 "force_N both given", field);
	if (!json_is_array(d) || !json_is_array(F) || n < 1 || n > KD_NPT ||
	    json_array_size(F) != n)
		return err_field(e, 400, field, "'%s' needs arrays deflection_m and "
				 "force_n of equal length 1 to %d", field, KD_NPT);
	snprintf(name, sizeof(name), "%s_n", law);
	json_t *jn = json_integer((json_int_t)n);
	int rc = put(m, vals, name, jn, field, e);
	json_decref(jn);
	if (rc)
		return -1;
	for (size_t i = 0; i < KD_NPT; i++) {
		snprintf(name, sizeof(name), "%s_d%zu", law, i + 1);
		vals[model_param_index(m, name)] = 0;
		snprintf(name, sizeof(name), "%s_f%zu", law, i + 1);
		vals[model_param_index(m, name)] = 0;
	}
	for (size_t i = 0; i < n; i++) {
		snprintf(name, sizeof(name), "%s_d%zu", law, i + 1);
		snprintf(f, sizeof(f), "%s.deflection_m[%zu]", field, i);
		if (put(m, vals, name, json_array_get(d, i), f, e))
			return -1;
		if (i && !(json_number_value(json_array_get(d, i)) >
			   json_number_value(json_array_get(d, i - 1))))
			return err_field(e, 400, f, "'%s': deflections must increase", f);
		if (!(json_number_value(json_array_get(d, i)) > 0))
			return err_field(e, 400, f, "'%s' must be > 0 (the curve "
					 "starts at (0, 0))", f);
		snprintf(name, sizeof(name), "%s_f%zu", law, i + 1);
		snprintf(f, sizeof(f), "%s.%s[%zu]", field, fk, i);
		if (put(m, vals, name, json_array_get(F, i), f, e))
			return -1;
		if (json_number_value(json_array_get(F, i)) > 0)
			any_force = 1;
	}
	if (!any_force) {
		snprintf(f, sizeof(f), "%s.%s", field, fk);
		return err_field(e, 400, f, "'%s': every force is 0, a member that carries "
				 "nothing (give it a real curve, or \"scale\": 0 to switch it off)",
				 f);
	}
	return 0;
}

/* A number field of member o (optional: absent is no error). */
static int put_member(const struct model *m, double *vals, json_t *o, int j,
		      const char *key, const char *suffix, const char *base,
		      struct err *e)
{
	char name[32], f[128];
	json_t *x = json_object_get(o, key);

	if (!x)
		return 0;
	snprintf(name, sizeof(name), "%s_%s", member_ids[j], suffix);
	snprintf(f, sizeof(f), "%s.%s", base, key);
	return put(m, vals, name, x, f, e);
}

/* "name" and "between" are informative, but never wrong: the layout of
 * the model is fixed, and a file that says otherwise is not what runs. */
static int check_informative(json_t *o, int j, const char *base, struct err *e)
{
	json_t *nm = json_object_get(o, "name"), *bt = json_object_get(o, "between");
	const char *a, *b, *wa = member_between[j][0], *wb = member_between[j][1];
	char f[128];

	snprintf(f, sizeof(f), "%s.name", base);
	if (nm && !json_is_string(nm))
		return err_field(e, 400, f, "'%s' must be a string", f);
	if (!bt)
		return 0;
	snprintf(f, sizeof(f), "%s.between", base);
	a = json_string_value(json_array_get(bt, 0));
	b = json_string_value(json_array_get(bt, 1));
	if (!json_is_array(bt) || json_array_size(bt) != 2 || !a || !b ||
	    !((!strcmp(a, wa) && !strcmp(b, wb)) || (!strcmp(a, wb) && !strcmp(b, wa))))
		return err_field(e, 400, f, "'%s' must be [\"%s\", \"%s\"]: the model's "
				 "layout is fixed (%s lies between %s and %s)", f, wa, wb,
				 member_ids[j], wa, wb);
	return 0;
}

static int parse_member(json_t *o, const struct model *m, double *vals, int j,
			const char *base, struct err *e)
{
	/* unloading_slope_N_per_m: the old spelling, still read */
	static const char *const mkeys[] = {"name", "between", "clearance_m",
		"unloading_slope_n_per_m", "unloading_slope_N_per_m", "scale",
		"load_curve", "rearward_curve", NULL};
	const char *sk = json_object_get(o, "unloading_slope_N_per_m") ?
			 "unloading_slope_N_per_m" : "unloading_slope_n_per_m";
	const char *req[] = {"clearance_m", sk, "load_curve"};
	char f[128], name[32];

	if (!o)
		return err_field(e, 400, base, "'%s' is required", base);
	if (only_keys(o, base, mkeys, e) || check_informative(o, j, base, e))
		return -1;
	if (json_object_get(o, "unloading_slope_n_per_m") &&
	    json_object_get(o, "unloading_slope_N_per_m"))
		return err_field(e, 400, base, "'%s': unloading_slope_n_per_m and its old "
				 "spelling unloading_slope_N_per_m both given", base);
	for (int r = 0; r < 3; r++) {
		if (!json_object_get(o, req[r])) {
			snprintf(f, sizeof(f), "%s.%s", base, req[r]);
			return err_field(e, 400, f, "'%s' is required", f);
		}
	}
	if (put_member(m, vals, o, j, "clearance_m", "clearance_m", base, e) ||
	    put_member(m, vals, o, j, sk, "S", base, e) ||
	    put_member(m, vals, o, j, "scale", "scale", base, e))
		return -1;
	snprintf(f, sizeof(f), "%s.load_curve", base);
	if (parse_curve(json_object_get(o, "load_curve"), m, vals, member_ids[j], f, e))
		return -1;
	json_t *rc = json_object_get(o, "rearward_curve");
	snprintf(f, sizeof(f), "%s.rearward_curve", base);
	if (j < 6 && rc)
		return err_field(e, 400, f, "'%s': only the mounts F7 and F8 "
				 "have a rearward curve", f);
	if (j < 6)
		return 0;
	if (!rc)
		return err_field(e, 400, f, "'%s' is required (a mount "
				 "carries load both ways)", f);
	snprintf(name, sizeof(name), "%sr", member_ids[j]);
	return parse_curve(rc, m, vals, name, f, e);
}

static int parse_masses(json_t *ms, const struct model *m, double *vals,
			struct err *e)
{
	static const char *const mass_list[] = {"body", "engine",
		"cross_member", NULL};
	char f[128];

	if (only_keys(ms, "vehicle.masses_kg", mass_list, e))
		return -1;
	for (int i = 0; i < 3; i++) {
		snprintf(f, sizeof(f), "vehicle.masses_kg.%s", mass_keys[i]);
		json_t *x = json_object_get(ms, mass_keys[i]);
		if (!x)
			return err_field(e, 400, f, "'%s' is required", f);
		if (put(m, vals, mass_params[i], x, f, e))
			return -1;
	}
	return 0;
}

int kamal_vehicle_parse(json_t *v, const struct model *m, double *vals,
			struct err *e)
{
	static const char *const top[] = {"masses_kg", "members",
		"dynamic_load_factor_pct_per_kmh", "about", "calibration", NULL};
	static const char *const member_list[] = {"F1", "F2", "F3", "F4", "F5",
		"F6", "F7", "F8", NULL};

	if (!kamal_is_model(m))
		return err_field(e, 400, "vehicle", "'vehicle': model '%s' takes no "
				 "vehicle data", m->id);
	for (int i = 0; i < m->n_params; i++)
		vals[i] = m->params[i].def;
	if (only_keys(v, "vehicle", top, e) ||
	    parse_masses(json_object_get(v, "masses_kg"), m, vals, e))
		return -1;
	json_t *k = json_object_get(v, "dynamic_load_factor_pct_per_kmh");
	if (k && put(m, vals, "dlf_pct_per_kmh", k,
		     "vehicle.dynamic_load_factor_pct_per_kmh", e))
		return -1;
	json_t *mem = json_object_get(v, "members");
	if (only_keys(mem, "vehicle.members", member_list, e))
		return -1;
	for (int j = 0; j < KD_NMEM; j++) {
		char base[64];
		snprintf(base, sizeof(base), "vehicle.members.%s", member_ids[j]);
		if (parse_member(json_object_get(mem, member_ids[j]), m, vals, j, base, e))
			return -1;
	}
	return 0;
}

static double val(const struct model *m, const double *vals, const char *name)
{
	int i = model_param_index(m, name);
	return i >= 0 ? vals[i] : NAN;
}

static json_t *curve_json(const struct model *m, const double *vals,
			  const char *law)
{
	char name[32];
	json_t *d = json_array(), *f = json_array();

	snprintf(name, sizeof(name), "%s_n", law);
	int n = (int)val(m, vals, name);
	for (int i = 1; i <= n && i <= KD_NPT; i++) {
		snprintf(name, sizeof(name), "%s_d%d", law, i);
		json_array_append_new(d, json_real(val(m, vals, name)));
		snprintf(name, sizeof(name), "%s_f%d", law, i);
		json_array_append_new(f, json_real(val(m, vals, name)));
	}
	return json_pack("{s:o, s:o}", "deflection_m", d, "force_n", f);
}

json_t *kamal_vehicle_json(const struct model *m, const double *vals)
{
	json_t *v = json_object(), *ms = json_object(), *mem = json_object();
	char name[32];

	for (int i = 0; i < 3; i++)
		json_object_set_new(ms, mass_keys[i],
				    json_real(val(m, vals, mass_params[i])));
	json_object_set_new(v, "masses_kg", ms);
	json_object_set_new(v, "dynamic_load_factor_pct_per_kmh",
			    json_real(val(m, vals, "dlf_pct_per_kmh")));
	for (int j = 0; j < KD_NMEM; j++) {
		json_t *o = json_object();
		json_object_set_new(o, "name", json_string(member_names[j]));
		json_object_set_new(o, "between", json_pack("[ss]", member_between[j][0],
							  member_between[j][1]));
		snprintf(name, sizeof(name), "%s_clearance_m", member_ids[j]);
		json_object_set_new(o, "clearance_m", json_real(val(m, vals, name)));
		snprintf(name, sizeof(name), "%s_S", member_ids[j]);
		json_object_set_new(o, "unloading_slope_n_per_m",
				    json_real(val(m, vals, name)));
		snprintf(name, sizeof(name), "%s_scale", member_ids[j]);
		json_object_set_new(o, "scale", json_real(val(m, vals, name)));
		json_object_set_new(o, "load_curve", curve_json(m, vals, member_ids[j]));
		if (j >= 6) {
			snprintf(name, sizeof(name), "%sr", member_ids[j]);
			json_object_set_new(o, "rearward_curve", curve_json(m, vals, name));
		}
		json_object_set_new(mem, member_ids[j], o);
	}
	json_object_set_new(v, "members", mem);
	return v;
}

static void vehicle_free(void *p)
{
	free(p);
}

int kamal_vehicle_from_json(json_t *v, struct scenario *sc, struct err *e)
{
	const struct model *m = sc->model;
	double *vals;

	if (!kamal_is_model(m))
		return err_field(e, 400, "vehicle", "'vehicle': model '%s' takes no "
				 "vehicle data", m ? m->id : "?");
	vals = xcalloc((size_t)m->n_params, sizeof(double));
	if (kamal_vehicle_parse(v, m, vals, e)) {
		free(vals);
		return -1;
	}
	/* the curves must also satisfy the model (slopes within S, ...) */
	struct model_inst *mi = xmalloc(sizeof(*mi));
	double y[MODEL_MAX_STATE];
	struct model_mode md;
	model_inst_prepare(mi, m, 0, 0, NULL, NULL, NULL, vals);
	int bad = m->init(mi, y, &md);
	if (bad)
		err_field(e, 400, "vehicle", "'vehicle': %s", mi->why);
	free(mi);
	if (bad) {
		free(vals);
		return -1;
	}
	if (sc->model_data && sc->model_data_free)
		sc->model_data_free(sc->model_data);
	json_decref(sc->model_data_json);
	sc->model_data = vals;
	sc->model_data_free = vehicle_free;
	sc->model_data_json = kamal_vehicle_json(m, vals);
	if (sc->vehicle_mass_kg == model_own_mass(m))
		sc->vehicle_mass_kg = val(m, vals, "m1") + val(m, vals, "m2") +
				      val(m, vals, "m3");
	return 0;
}

json_t *kamal_vehicle_default(void)
{
	json_error_t je;
	return json_loads(kamal_default_json, 0, &je);
}

static json_t *kamal_energy_json(const struct model_inst *mi, const struct trace *tr)
{
	json_t *o = json_object();
	int ne = tr->n_elems;

	for (int k = 0; k < ne; k++) {
		double in = metrics_absorbed_j(tr, k);
		double end = tr->n ? tr->stored[(tr->n - 1) * ne + k] +
				     tr->diss[(tr->n - 1) * ne + k] : 0;
		double out = in - end;
		double pct = tr->ke0 > 0 ? 100 / tr->ke0 : 0;
		json_object_set_new(o, mi->m->elems[k].name,
			json_pack("{s:f, s:f, s:f, s:f}", "absorbed_j", in,
				  "recovered_j", out, "absorbed_pct", in * pct,
				  "recovered_pct", out * pct));
	}
	return o;
}

static void kamal_metrics(const struct sim *r, json_t *mx)
{
	json_object_set_new(mx, "energy_account", kamal_energy_json(&r->mi, &r->tr));
}

const struct model_data_hooks kamal_vehicle_hooks = {
	.format = "kamal_vehicle",
	.field = "vehicle",
	.from_json = kamal_vehicle_from_json,
	.rows = kamal_vehicle_rows,
	.fold = kamal_fold_scales,
	.to_json = kamal_vehicle_json,
	.metrics = kamal_metrics,
};
