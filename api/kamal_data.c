/*
 * This file contains the JSON codec of the kamal vehicle file
 * (kamal_data.h): reading and writing it by walking the vehicle table of
 * models/kamal_vehicle.h (keys, parameter rows, the fixed layout), the
 * scenario hook for a user's vehicle, the embedded default file and the
 * energy account as JSON.  What the fields mean, their units and ranges
 * are the table's and the parameter rows'; nothing here repeats them.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "kamal_data.h"
#include "model_data.h"

/* build/gen/kamal_json.c, generated from models/data/kamal.json */
extern const char kamal_default_json[];

#define KV (&kamal_vehicle_format)

/* The scenario key that carries a vehicle, and the root of its fields. */
static const char vehicle_key[] = "vehicle";

/* Set row i from JSON number v (range-checked by the row). */
static int put(const struct model *m, double *vals, int i, json_t *v,
	       const char *field, struct err *e)
{
	if (i < 0 || i >= m->n_params)
		return err_field(e, ERR_INTERNAL, field, "model '%s' has no row %d",
				 m->id, i);
	if (!json_is_number(v))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a number", field);
	double x = json_number_value(v);
	const struct model_param *p = &m->params[i];
	if (!isfinite(x) || x < p->min || x > p->max)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be in [%g, %g] %s, got %g",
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
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be an object", field);
	json_object_foreach(o, k, v) {
		int ok = 0;
		for (int i = 0; keys[i]; i++)
			ok |= strcmp(keys[i], k) == 0;
		if (!ok)
			return err_field(e, ERR_BAD_INPUT, field, "'%s.%s' is not a field",
					 field, k);
	}
	return 0;
}

/* The spelling of field f that o uses (the current one if neither);
 * -1 with e set when o gives both. */
static int spelling(json_t *o, const struct kamal_field *f, const char *base,
		    const char **key, struct err *e)
{
	*key = f->key;
	if (!f->old_key || !json_object_get(o, f->old_key))
		return 0;
	if (json_object_get(o, f->key))
		return err_field(e, ERR_BAD_INPUT, base, "'%s': %s and its old spelling "
				 "%s both given", base, f->key, f->old_key);
	*key = f->old_key;
	return 0;
}

static int parse_curve(json_t *c, const struct model *m, double *vals,
		       const struct kamal_curve *cv, const char *field, struct err *e)
{
	const struct kamal_field *fd = &KV->curve_deflection, *ff = &KV->curve_force;
	const char *const keys[] = {fd->key, ff->key, ff->old_key, NULL};
	const char *fk;
	char f[160];
	int any_force = 0;

	if (only_keys(c, field, keys, e) || spelling(c, ff, field, &fk, e))
		return -1;
	json_t *d = json_object_get(c, fd->key), *F = json_object_get(c, fk);
	size_t n = json_array_size(d);
	if (!json_is_array(d) || !json_is_array(F) || n < 1 || n > KAMAL_NPT ||
	    json_array_size(F) != n)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' needs arrays %s and %s "
				 "of equal length 1 to %d", field, fd->key, ff->key,
				 KAMAL_NPT);
	vals[cv->row] = (double)n;
	for (int k = 1; k <= KAMAL_NPT; k++)
		vals[cv->row + k] = vals[cv->row + KAMAL_NPT + k] = 0;
	for (size_t i = 0; i < n; i++) {
		int k = (int)i + 1;
		snprintf(f, sizeof(f), "%s.%s[%zu]", field, fd->key, i);
		if (put(m, vals, cv->row + k, json_array_get(d, i), f, e))
			return -1;
		if (i && !(json_number_value(json_array_get(d, i)) >
			   json_number_value(json_array_get(d, i - 1))))
			return err_field(e, ERR_BAD_INPUT, f, "'%s': deflections must increase", f);
		if (!(json_number_value(json_array_get(d, i)) > 0))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be > 0 (the curve "
					 "starts at (0, 0))", f);
		snprintf(f, sizeof(f), "%s.%s[%zu]", field, fk, i);
		if (put(m, vals, cv->row + KAMAL_NPT + k, json_array_get(F, i), f, e))
			return -1;
		if (json_number_value(json_array_get(F, i)) > 0)
			any_force = 1;
	}
	if (!any_force) {
		snprintf(f, sizeof(f), "%s.%s", field, fk);
		return err_field(e, ERR_BAD_INPUT, f, "'%s': every force is 0, a member that "
				 "carries nothing (give it a real curve, or \"%s\": 0 to "
				 "switch it off)", f, KV->member_fields[KV->scale_field].key);
	}
	return 0;
}

/* The name and the layout of a member are informative, but never wrong:
 * the layout of the model is fixed, and a file that says otherwise is
 * not what runs. */
static int check_informative(json_t *o, const struct kamal_member *mb,
			     const char *base, struct err *e)
{
	json_t *nm = json_object_get(o, KV->member_name_key);
	json_t *bt = json_object_get(o, KV->member_between_key);
	const char *a, *b, *wa = mb->between[0], *wb = mb->between[1];
	char f[128];

	snprintf(f, sizeof(f), "%s.%s", base, KV->member_name_key);
	if (nm && !json_is_string(nm))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a string", f);
	if (!bt)
		return 0;
	snprintf(f, sizeof(f), "%s.%s", base, KV->member_between_key);
	a = json_string_value(json_array_get(bt, 0));
	b = json_string_value(json_array_get(bt, 1));
	if (!json_is_array(bt) || json_array_size(bt) != 2 || !a || !b ||
	    !((!strcmp(a, wa) && !strcmp(b, wb)) || (!strcmp(a, wb) && !strcmp(b, wa))))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be [\"%s\", \"%s\"]: the "
				 "model's layout is fixed (%s lies between %s and %s)",
				 f, wa, wb, mb->id, wa, wb);
	return 0;
}

/* The key of a mount's second curve (members without one may not give
 * it). */
static const char *rearward_key(void)
{
	for (int j = 0; j < KAMAL_NMEM; j++)
		if (KV->members[j].rearward.key)
			return KV->members[j].rearward.key;
	return "";
}

/* The members with a rearward curve, "F7 and F8". */
static void mounts(char *s, size_t n)
{
	int c = 0, total = 0;

	for (int j = 0; j < KAMAL_NMEM; j++)
		total += KV->members[j].rearward.key != NULL;
	s[0] = 0;
	for (int j = 0; j < KAMAL_NMEM; j++) {
		if (!KV->members[j].rearward.key)
			continue;
		size_t l = strlen(s);
		snprintf(s + l, n - l, "%s%s", c ? (c + 1 == total ? " and " : ", ") : "",
			 KV->members[j].id);
		c++;
	}
}

/* The member's lateral share (optional, default 1) into *share (NULL:
 * checked, not kept). */
static int parse_lateral(json_t *o, const char *base, double *share, struct err *e)
{
	json_t *x = json_object_get(o, KV->member_lateral_key);
	char f[128];

	if (!x)
		return 0;
	snprintf(f, sizeof(f), "%s.%s", base, KV->member_lateral_key);
	if (!json_is_number(x) || !(json_number_value(x) >= 0) || json_number_value(x) > 1)
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a number in [0, 1] (the "
				 "share of the member's force spread across the front's "
				 "width)", f);
	if (share)
		*share = json_number_value(x) + 0.0;
	return 0;
}

static int parse_member(json_t *o, const struct model *m, double *vals,
			const struct kamal_member *mb, const char *base, double *share,
			struct err *e)
{
	const struct kamal_field *mf = KV->member_fields;
	const char *keys[2 * KAMAL_NMEMBER_FIELDS + 6], *sk[KAMAL_NMEMBER_FIELDS];
	const char *rear = rearward_key();
	char f[128], list[64];
	int nk = 0;

	if (!o)
		return err_field(e, ERR_BAD_INPUT, base, "'%s' is required", base);
	keys[nk++] = KV->member_name_key;
	keys[nk++] = KV->member_between_key;
	keys[nk++] = KV->member_lateral_key;
	for (int i = 0; i < KAMAL_NMEMBER_FIELDS; i++) {
		keys[nk++] = mf[i].key;
		if (mf[i].old_key)
			keys[nk++] = mf[i].old_key;
	}
	keys[nk++] = mb->load.key;
	keys[nk++] = rear;
	keys[nk] = NULL;
	if (only_keys(o, base, keys, e) || check_informative(o, mb, base, e) ||
	    parse_lateral(o, base, share, e))
		return -1;
	for (int i = 0; i < KAMAL_NMEMBER_FIELDS; i++)
		if (spelling(o, &mf[i], base, &sk[i], e))
			return -1;
	for (int i = 0; i <= KAMAL_NMEMBER_FIELDS; i++) {
		const char *k = i < KAMAL_NMEMBER_FIELDS ? sk[i] : mb->load.key;
		if ((i == KAMAL_NMEMBER_FIELDS || mf[i].required) && !json_object_get(o, k)) {
			snprintf(f, sizeof(f), "%s.%s", base, k);
			return err_field(e, ERR_BAD_INPUT, f, "'%s' is required", f);
		}
	}
	for (int i = 0; i < KAMAL_NMEMBER_FIELDS; i++) {
		json_t *x = json_object_get(o, sk[i]);
		snprintf(f, sizeof(f), "%s.%s", base, sk[i]);
		if (x && put(m, vals, mb->row + mf[i].row, x, f, e))
			return -1;
	}
	snprintf(f, sizeof(f), "%s.%s", base, mb->load.key);
	if (parse_curve(json_object_get(o, mb->load.key), m, vals, &mb->load, f, e))
		return -1;
	json_t *rc = json_object_get(o, rear);
	snprintf(f, sizeof(f), "%s.%s", base, rear);
	if (!mb->rearward.key && rc) {
		mounts(list, sizeof(list));
		return err_field(e, ERR_BAD_INPUT, f, "'%s': only the mounts %s have a "
				 "rearward curve", f, list);
	}
	if (!mb->rearward.key)
		return 0;
	if (!rc)
		return err_field(e, ERR_BAD_INPUT, f, "'%s' is required (a mount carries "
				 "load both ways)", f);
	return parse_curve(rc, m, vals, &mb->rearward, f, e);
}

static int parse_masses(json_t *ms, const struct model *m, double *vals,
			struct err *e)
{
	const char *keys[KAMAL_NMASS + 1];
	char base[64], f[128];

	for (int i = 0; i < KAMAL_NMASS; i++)
		keys[i] = KV->masses[i].key;
	keys[KAMAL_NMASS] = NULL;
	snprintf(base, sizeof(base), "%s.%s", vehicle_key, KV->masses_key);
	if (only_keys(ms, base, keys, e))
		return -1;
	for (int i = 0; i < KAMAL_NMASS; i++) {
		snprintf(f, sizeof(f), "%s.%s", base, KV->masses[i].key);
		json_t *x = json_object_get(ms, KV->masses[i].key);
		if (!x)
			return err_field(e, ERR_BAD_INPUT, f, "'%s' is required", f);
		if (put(m, vals, KV->masses[i].row, x, f, e))
			return -1;
	}
	return 0;
}

/* kamal_vehicle_parse, and each member's lateral share into lateral
 * (KAMAL_NMEM, default 1; NULL: checked, not kept). */
static int parse_vehicle(json_t *v, const struct model *m, double *vals,
			 double *lateral, struct err *e)
{
	const char *top[8], *ids[KAMAL_NMEM + 1];
	char f[128];
	int nt = 0;

	if (!kamal_is_vehicle_model(m))
		return err_field(e, ERR_BAD_INPUT, vehicle_key, "'%s': model '%s' takes no "
				 "vehicle data", vehicle_key, m->id);
	top[nt++] = KV->masses_key;
	top[nt++] = KV->members_key;
	top[nt++] = KV->dlf.key;
	for (int i = 0; KV->free_keys[i] && nt < 7; i++)
		top[nt++] = KV->free_keys[i];
	top[nt] = NULL;
	for (int j = 0; j < KAMAL_NMEM; j++)
		ids[j] = KV->members[j].id;
	ids[KAMAL_NMEM] = NULL;
	for (int i = 0; i < m->n_params; i++)
		vals[i] = m->params[i].def;
	if (only_keys(v, vehicle_key, top, e) ||
	    parse_masses(json_object_get(v, KV->masses_key), m, vals, e))
		return -1;
	json_t *k = json_object_get(v, KV->dlf.key);
	snprintf(f, sizeof(f), "%s.%s", vehicle_key, KV->dlf.key);
	if (k && put(m, vals, KV->dlf.row, k, f, e))
		return -1;
	json_t *mem = json_object_get(v, KV->members_key);
	snprintf(f, sizeof(f), "%s.%s", vehicle_key, KV->members_key);
	if (only_keys(mem, f, ids, e))
		return -1;
	for (int j = 0; j < KAMAL_NMEM; j++) {
		char base[64];
		snprintf(base, sizeof(base), "%s.%s.%s", vehicle_key, KV->members_key,
			 KV->members[j].id);
		if (lateral)
			lateral[j] = KAMAL_LATERAL_DEFAULT;
		if (parse_member(json_object_get(mem, KV->members[j].id), m, vals,
				 &KV->members[j], base, lateral ? &lateral[j] : NULL, e))
			return -1;
	}
	return 0;
}

int kamal_vehicle_parse(json_t *v, const struct model *m, double *vals,
			struct err *e)
{
	return parse_vehicle(v, m, vals, NULL, e);
}

static json_t *curve_json(const double *vals, const struct kamal_curve *cv)
{
	json_t *d = json_array(), *f = json_array();
	int n = (int)vals[cv->row];

	for (int k = 1; k <= n && k <= KAMAL_NPT; k++) {
		json_array_append_new(d, json_real(vals[cv->row + k]));
		json_array_append_new(f, json_real(vals[cv->row + KAMAL_NPT + k]));
	}
	return json_pack("{s:o, s:o}", KV->curve_deflection.key, d, KV->curve_force.key, f);
}

json_t *kamal_vehicle_json(const struct model *m, const double *vals)
{
	json_t *v = json_object(), *ms = json_object(), *mem = json_object();

	(void)m;
	for (int i = 0; i < KAMAL_NMASS; i++)
		json_object_set_new(ms, KV->masses[i].key, json_real(vals[KV->masses[i].row]));
	json_object_set_new(v, KV->masses_key, ms);
	json_object_set_new(v, KV->dlf.key, json_real(vals[KV->dlf.row]));
	for (int j = 0; j < KAMAL_NMEM; j++) {
		const struct kamal_member *mb = &KV->members[j];
		json_t *o = json_object();
		json_object_set_new(o, KV->member_name_key, json_string(mb->name));
		json_object_set_new(o, KV->member_between_key,
				    json_pack("[ss]", mb->between[0], mb->between[1]));
		for (int i = 0; i < KAMAL_NMEMBER_FIELDS; i++)
			json_object_set_new(o, KV->member_fields[i].key,
					    json_real(vals[mb->row + KV->member_fields[i].row]));
		json_object_set_new(o, mb->load.key, curve_json(vals, &mb->load));
		if (mb->rearward.key)
			json_object_set_new(o, mb->rearward.key, curve_json(vals, &mb->rearward));
		json_object_set_new(mem, mb->id, o);
	}
	json_object_set_new(v, KV->members_key, mem);
	return v;
}

json_t *kamal_data_json(const struct model *m, const void *data)
{
	const double *vals = data, *lat = vals + m->n_params;
	json_t *v = kamal_vehicle_json(m, vals);
	json_t *mem = json_object_get(v, KV->members_key);

	/* only when not the default, so the ids of the vehicles run before
	 * stay */
	for (int j = 0; j < KAMAL_NMEM; j++)
		if (lat[j] != KAMAL_LATERAL_DEFAULT)
			json_object_set_new(json_object_get(mem, KV->members[j].id),
					    KV->member_lateral_key, json_real(lat[j]));
	return v;
}

int kamal_vehicle_from_json(json_t *v, struct scenario *sc, struct err *e)
{
	const struct model *m = sc->model;
	char why[sizeof(((struct model_inst *)0)->why)];
	double *vals;

	if (!kamal_is_vehicle_model(m))
		return err_field(e, ERR_BAD_INPUT, vehicle_key, "'%s': model '%s' takes no "
				 "vehicle data", vehicle_key, m ? m->id : "?");
	if (m->data_size != sizeof(double) * (size_t)KAMAL_DATA_DOUBLES(m))
		return err_field(e, ERR_INTERNAL, vehicle_key, "model '%s' declares %zu "
				 "bytes of data, not its %d parameter values and %d "
				 "lateral shares", m->id, m->data_size, m->n_params,
				 KAMAL_NMEM);
	vals = xcalloc(1, m->data_size);
	if (parse_vehicle(v, m, vals, kamal_lateral(m, vals), e)) {
		free(vals);
		return -1;
	}
	/* the curves must also satisfy the model (slopes within S, ...) */
	if (kamal_vehicle_check(m, vals, why, sizeof(why))) {
		free(vals);
		return err_field(e, ERR_BAD_INPUT, vehicle_key, "'%s': %s", vehicle_key, why);
	}
	if (sc->model_data && sc->model_data_free)
		sc->model_data_free(sc->model_data);
	json_decref(sc->model_data_json);
	sc->model_data = vals;
	sc->model_data_free = free;
	sc->model_data_json = kamal_data_json(m, vals);
	if (sc->vehicle_mass_kg == model_own_mass(m))
		sc->vehicle_mass_kg = kamal_vehicle_mass(vals);
	return 0;
}

json_t *kamal_vehicle_default(void)
{
	json_error_t je;
	return json_loads(kamal_default_json, 0, &je);
}

static void kamal_metrics(const struct sim *r, json_t *mx)
{
	json_t *o = json_object();
	struct kamal_energy a;

	for (int k = 0; k < r->tr.n_elems; k++) {
		kamal_energy_account(&r->tr, k, &a);
		json_object_set_new(o, r->mi.m->elems[k].name,
			json_pack("{s:f, s:f, s:f, s:f}", "absorbed_j", a.absorbed_j,
				  "recovered_j", a.recovered_j, "absorbed_pct",
				  a.absorbed_pct, "recovered_pct", a.recovered_pct));
	}
	json_object_set_new(mx, "energy_account", o);
}

const struct model_data_hooks kamal_vehicle_hooks = {
	.format = "kamal_vehicle",
	.field = vehicle_key,
	.from_json = kamal_vehicle_from_json,
	.rows = kamal_vehicle_rows,
	.fold = kamal_fold_scales,
	.to_json = kamal_vehicle_json,
	.data_json = kamal_data_json,
	.metrics = kamal_metrics,
};
