/*
 * This file contains the JSON of a measured test's analysis (SPEC 9): its
 * header, its channels, and the vehicle and head figures, shared by
 * `crashpulse analyze` and GET /api/v1/tests/{id}; and a simulated result
 * (its JSON pulse) as a test.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <ctype.h>
#include <string.h>
#include <strings.h>
#include "test_json.h"
#include "../signal/figures.h"
#include "../signal/occupant.h"
#include "../signal/select.h"
#include "../models/model.h"

#define G_ACCEL_EXPORT G_ACCEL

json_t *test_header_json(const struct sig_header *h)
{
	json_t *o = json_object();

	/* repeated keys (e.g. "Comments") are joined with newlines */
	for (int i = 0; i < h->n; i++) {
		const char *k = h->kv[i].key, *v = h->kv[i].value;
		json_t *old = json_object_get(o, k);
		if (old && json_is_string(old) && v) {
			char *j = xmalloc(strlen(json_string_value(old)) + strlen(v) + 2);
			sprintf(j, "%s\n%s", json_string_value(old), v);
			json_object_set_new(o, k, json_string(j));
			free(j);
		} else if (!old || json_is_null(old)) {
			json_object_set_new(o, k, v ? json_string(v) : json_null());
		}
	}
	return o;
}

json_t *test_channels_json(const struct sig_test *t)
{
	json_t *a = json_array();

	for (int i = 0; i < t->n_ch; i++) {
		const struct sig_channel *c = &t->ch[i];
		json_array_append_new(a, json_pack("{s:s, s:s, s:s, s:f, s:f, s:i}", "code", c->code,
						   "name", c->name, "unit", c->raw_unit, "dt_s", c->dt_s,
						   "t0_s", c->t0_s, "samples", c->n));
	}
	return a;
}

/* v0 from --speed-kmh, else from the test header (sig_impact_speed). */
static int impact_speed(const struct test_analyze_opts *o, const struct sig_test *t, char object,
			double *v0, struct err *e)
{
	int rc;

	if (!isnan(o->speed_kmh)) {
		*v0 = o->speed_kmh;
		return 0;
	}
	rc = sig_impact_speed(t, object, v0, e);
	if (rc > 0)
		return err_set(e, ERR_BAD_INPUT, "no impact speed: the test has no 'Impact velocity' nor 'Velocity test object %c'; give %s",
			       object, o->speed_what ? o->speed_what : "--speed-kmh");
	return rc;
}

/* The velocity from time zero in km/h, every millisecond (every sample
 * when they are further apart). */
static json_t *velocity_json(const struct sig_channel *a, double v0, int rev)
{
	double *v = xmalloc(sizeof(double) * (size_t)a->n);
	int step = (int)floor(1e-3 / a->dt_s + 0.5), i0;
	json_t *arr = json_array(), *out;
	struct err e;

	if (step < 1)
		step = 1;
	i0 = a->t0_s >= 0 ? 0 : (int)ceil(-a->t0_s / a->dt_s - 1e-9);
	if (figures_velocity(a, v0, rev, v, &e) == 0)
		for (int i = i0; i < a->n; i += step)
			json_array_append_new(arr, json_real(v[i] * 3.6));
	free(v);
	out = json_pack("{s:f, s:f, s:o}", "t0_s", sig_time(a, i0 < a->n ? i0 : a->n - 1),
			"dt_s", step * a->dt_s, "v_kmh", arr);
	return out;
}

/* The Y acceleration beside the vehicle's X channel x: the same code
 * with direction Y (or NHTSA's 2), the same filter class first; -1. */
static int lateral_channel(const struct sig_test *t, const char *x)
{
	int any = -1;

	for (int i = 0; i < t->n_ch; i++) {
		const char *c = t->ch[i].code;
		if (strlen(c) != 16 || strncasecmp(c, x, 14) || !strchr("Yy2", c[14]) || !c[14])
			continue;
		if (toupper((unsigned char)c[15]) == toupper((unsigned char)x[15]))
			return i;
		if (any < 0)
			any = i;
	}
	return any;
}

/* SPEC 13: the lateral delta-v from the Y acceleration beside vehicle
 * channel x (figures_lateral), or null and the reason in "missing". */
static void lateral_json(const struct sig_test *t, const char *x, json_t *veh)
{
	int j = strlen(x) == 16 ? lateral_channel(t, x) : -1;
	double dv = 0, ts = 0;
	struct err e;
	char why[sizeof e.msg + 64];

	err_clear(&e);
	if (j >= 0 && figures_lateral(&t->ch[j], &dv, &ts, &e) == 0) {
		json_object_set_new(veh, "lateral_channel", json_string(t->ch[j].code));
		json_object_set_new(veh, "lateral_delta_v_kmh", json_real(dv));
		json_object_set_new(veh, "lateral_delta_v_t_s", json_real(ts));
		return;
	}
	if (j < 0)
		snprintf(why, sizeof why, "no channel %.14sY? beside %s", x, x);
	else
		snprintf(why, sizeof why, "%s", e.msg);
	json_object_set_new(veh, "lateral_delta_v_kmh", json_null());
	json_object_set_new(veh, "lateral_delta_v_t_s", json_null());
	json_object_set_new(veh, "missing", json_pack("{s:s}", "lateral_delta_v_kmh", why));
}

static int vehicle_json(const struct test_analyze_opts *o, const struct sig_test *t, json_t **out,
			json_t *warnings, struct err *e)
{
	struct figures_vehicle f;
	int i = o->vehicle ? select_one(t, o->vehicle, o->vehicle_what ? o->vehicle_what : "--vehicle", e) : select_vehicle(t);
	double v0 = 0;

	*out = json_null();
	if (i < 0)
		return o->vehicle ? -1 : 0;
	if (impact_speed(o, t, t->ch[i].code[0], &v0, e) || figures_vehicle(&t->ch[i], v0, &f, e))
		return -1;
	json_decref(*out);
	*out = json_pack("{s:s, s:f, s:f, s:f, s:f, s:f, s:f, s:f}", "channel", t->ch[i].code,
			 "speed_kmh", v0, "peak_decel_g", f.peak_decel_g,
			 "delta_v_kmh", f.delta_v_kmh, "rebound_velocity_kmh",
			 f.rebound_velocity_kmh, "dynamic_crush_m", f.dynamic_crush_m,
			 "time_of_dynamic_crush_s", f.time_of_dynamic_crush_s,
			 "peak_decel_t_s", f.peak_decel_t_s);
	/* SPEC 13 */
	json_object_set_new(*out, "olc_g", json_real(f.olc_g));
	json_object_set_new(*out, "olc_t1_s", json_real(f.olc_t1_s));
	json_object_set_new(*out, "olc_t2_s", json_real(f.olc_t2_s));
	json_object_set_new(*out, "a3ms_g", json_real(f.a3ms_g));
	json_object_set_new(*out, "a3ms_t_s", json_real(f.a3ms_t_s));
	json_object_set_new(*out, "velocity", velocity_json(&t->ch[i], v0, f.sign_reversed));
	lateral_json(t, t->ch[i].code, *out);
	if (f.warning[0])
		json_array_append_new(warnings, json_string(f.warning));
	return 0;
}

static json_t *head_figures_json(const struct sig_channel *const ch[3],
				 const struct figures_head *f)
{
	json_t *o = json_pack("{s:[s,s,s], s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f}", "channels",
			      ch[0]->code, ch[1]->code, ch[2]->code, "hic15", f->hic15.value,
			      "hic15_t1_s", f->hic15.t1_s, "hic15_t2_s", f->hic15.t2_s, "hic36",
			      f->hic36.value, "hic36_t1_s", f->hic36.t1_s, "hic36_t2_s",
			      f->hic36.t2_s, "peak_resultant_g", f->peak_resultant_g, "ais3_risk",
			      f->ais3_risk);
	json_object_set_new(o, "peak_resultant_t_s", json_real(f->peak_resultant_t_s));
	json_object_set_new(o, "a3ms_g", json_real(f->a3ms_g));
	json_object_set_new(o, "a3ms_t_s", json_real(f->a3ms_t_s));
	return o;
}

/* The head of --head SEL (as SPEC 9 always had it), else the first
 * occupant's head: null when that occupant has none (never another
 * occupant's), an error when its channels are there but unusable. */
static int head_json(const struct test_analyze_opts *o, const struct sig_test *t,
		     const struct occupant *occ, int n_occ, json_t **out, json_t *warnings,
		     struct err *e)
{
	struct figures_head f;
	const struct sig_channel *ch[3];
	int idx[3], rc;

	*out = json_null();
	if (!o->head) {
		if (!n_occ || !occ[0].head_st.ok)
			return n_occ && occ[0].head_st.error ?
			       err_set(e, ERR_BAD_INPUT, "%s", occ[0].head_st.reason) : 0;
		for (int k = 0; k < 3; k++)
			ch[k] = &t->ch[occ[0].head_idx[k]];
		json_decref(*out);
		*out = head_figures_json(ch, &occ[0].head);
		return 0;
	}
	rc = select_head(t, o->head, idx, e);
	if (rc)
		return rc < 0 ? -1 : 0;
	for (int k = 0; k < 3; k++)
		ch[k] = &t->ch[idx[k]];
	if (figures_head(ch, &f, e))
		return -1;
	if (f.warning[0])
		json_array_append_new(warnings, json_string(f.warning));
	json_decref(*out);
	*out = head_figures_json(ch, &f);
	return 0;
}

static json_t *num_or_null(int ok, double v)
{
	return ok ? json_real(v) : json_null();
}

static void note_missing(json_t *missing, const char *what, const struct occ_status *st)
{
	if (!st->ok)
		json_object_set_new(missing, what, json_string(st->reason));
}

static json_t *occupant_json(const struct sig_test *t, const struct occupant *o)
{
	json_t *j = json_pack("{s:s, s:s#}", "position", o->position, "dummy", o->dummy, 2);
	json_t *missing = json_object(), *x;
	char pos[2] = {o->seat, 0};

	json_object_set_new(j, "seat", json_string(pos));
	if (o->head_st.ok) {
		const struct sig_channel *ch[3] = {&t->ch[o->head_idx[0]], &t->ch[o->head_idx[1]],
						   &t->ch[o->head_idx[2]]};
		json_object_set_new(j, "head", head_figures_json(ch, &o->head));
	} else {
		json_object_set_new(j, "head", json_null());
	}
	note_missing(missing, "head", &o->head_st);

	if (o->chest_st.ok || o->deflection_st.ok) {
		x = json_object();
		json_object_set_new(x, "a3ms_g", num_or_null(o->chest_st.ok, o->chest.a3ms_g));
		json_object_set_new(x, "a3ms_t_s", num_or_null(o->chest_st.ok, o->chest.a3ms_t_s));
		json_object_set_new(x, "peak_resultant_g", num_or_null(o->chest_st.ok, o->chest.peak_g));
		json_object_set_new(x, "deflection_mm", num_or_null(o->deflection_st.ok, o->deflection_mm));
		json_object_set_new(x, "deflection_t_s", num_or_null(o->deflection_st.ok, o->deflection_t_s));
		json_object_set_new(j, "chest", x);
	} else {
		json_object_set_new(j, "chest", json_null());
	}
	note_missing(missing, "chest.a3ms_g", &o->chest_st);
	note_missing(missing, "chest.deflection_mm", &o->deflection_st);

	if (o->neck_st.ok) {
		const struct nij *n = &o->neck;
		x = json_pack("{s:f, s:f, s:f, s:f, s:f, s:f, s:s, s:f, s:f, s:f, s:f, s:s}",
			      "tension_kn", n->tension_n / 1e3, "tension_t_s", n->tension_t_s,
			      "compression_kn", n->compression_n / 1e3, "compression_t_s",
			      n->compression_t_s, "nij", n->value, "nij_t_s", n->t_s, "nij_mode",
			      n->mode, "nte", n->nte, "ntf", n->ntf, "nce", n->nce, "ncf", n->ncf,
			      "intercepts", o->intercepts->title);
		json_object_set_new(j, "neck", x);
	} else {
		json_object_set_new(j, "neck", json_null());
	}
	note_missing(missing, "neck", &o->neck_st);

	if (o->femur_st[0].ok || o->femur_st[1].ok) {
		x = json_object();
		json_object_set_new(x, "left_kn", num_or_null(o->femur_st[0].ok, o->femur_kn[0]));
		json_object_set_new(x, "left_t_s", num_or_null(o->femur_st[0].ok, o->femur_t_s[0]));
		json_object_set_new(x, "right_kn", num_or_null(o->femur_st[1].ok, o->femur_kn[1]));
		json_object_set_new(x, "right_t_s", num_or_null(o->femur_st[1].ok, o->femur_t_s[1]));
		json_object_set_new(j, "femur", x);
	} else {
		json_object_set_new(j, "femur", json_null());
	}
	note_missing(missing, "femur.left_kn", &o->femur_st[0]);
	note_missing(missing, "femur.right_kn", &o->femur_st[1]);

	if (o->ncap_st.ok) {
		const struct ncap *c = &o->ncap;
		x = json_pack("{s:f, s:f, s:f, s:f, s:f, s:f, s:i, s:s}", "p_head", c->p_head,
			      "p_neck", c->p_neck, "p_chest", c->p_chest, "p_femur", c->p_femur,
			      "p_joint", c->p_joint, "relative_risk", c->relative_risk, "stars",
			      c->stars, "source",
			      "NHTSA NCAP frontal risk curves, 73 FR 40016 (2008)");
		json_object_set_new(j, "ncap", x);
	} else {
		json_object_set_new(j, "ncap", json_null());
	}
	note_missing(missing, "ncap", &o->ncap_st);
	json_object_set_new(j, "missing", missing);
	return j;
}

/* A channel whose samples end before the rest (a transducer that
 * stopped; "the rest": the end most channels share): its figures use its
 * own span, which the engineer is told. */
static void span_warnings(const struct sig_test *t, json_t *warnings)
{
	double end = 0;
	int best = 0;
	char w[256];

	for (int i = 0; i < t->n_ch; i++) {
		double ei = sig_time(&t->ch[i], t->ch[i].n - 1);
		int same = 0;
		for (int j = 0; j < t->n_ch; j++)
			same += fabs(sig_time(&t->ch[j], t->ch[j].n - 1) - ei) <= 0.5 * t->ch[i].dt_s;
		if (same > best) {
			best = same;
			end = ei;
		}
	}
	for (int i = 0; i < t->n_ch; i++) {
		const struct sig_channel *c = &t->ch[i];
		if (sig_time(c, c->n - 1) < end - 1.5 * c->dt_s) {
			snprintf(w, sizeof(w), "%s ends at %g s, the others at %g s: its figures use its own span",
				 c->code, sig_time(c, c->n - 1), end);
			json_array_append_new(warnings, json_string(w));
		}
	}
}

json_t *test_analyze_json(const struct sig_test *t, const struct test_analyze_opts *o,
			  struct err *e)
{
	json_t *veh = NULL, *head = NULL, *out = NULL, *warnings = json_array(), *occ_json;
	struct occupant *occ = xcalloc(OCC_MAX, sizeof(*occ));
	int n_occ = occupants_find(t, occ, OCC_MAX);

	for (int i = 0; i < t->n_warnings; i++)
		json_array_append_new(warnings, json_string(t->warnings[i]));
	span_warnings(t, warnings);
	for (int k = 0; k < n_occ; k++)
		occupant_figures(t, &occ[k]);
	if (vehicle_json(o, t, &veh, warnings, e) == 0 &&
	    head_json(o, t, occ, n_occ, &head, warnings, e) == 0) {
		occ_json = json_array();
		for (int k = 0; k < n_occ; k++) {
			json_array_append_new(occ_json, occupant_json(t, &occ[k]));
			for (int w = 0; w < occ[k].n_warnings; w++)
				json_array_append_new(warnings, json_string(occ[k].warnings[w]));
		}
		out = json_pack("{s:o, s:o, s:O, s:O, s:o, s:O}", "test", test_header_json(&t->hdr),
				"channels", test_channels_json(t), "vehicle", veh, "head", head,
				"occupants", occ_json, "warnings", warnings);
	}
	json_decref(veh);
	json_decref(head);
	json_decref(warnings);
	free(occ);
	return out;
}

/* The channels a simulated result is exported with: code, name, the
 * mass (0 the vehicle body, 1 the occupant) and quantity of the pulse
 * column, unit, factor from the column to the unit. */
static const struct {
	const char *code, *name;
	int mass;
	const char *quantity, *unit;
	double factor;
} export_channels[] = {
	{"10VEHC000000ACXP", "vehicle acceleration X", 0, "decel_g", "m/s**2", -G_ACCEL_EXPORT},
	{"10VEHC000000VEXP", "vehicle velocity X", 0, "v_ms", "m/s", 1},
	{"10VEHC000000DSXP", "vehicle displacement X", 0, "x_m", "m", 1},
	{"11CHST0000H3ACXP", "occupant acceleration X", 1, "decel_g", "m/s**2", -G_ACCEL_EXPORT},
	{"11CHST0000H3DSXP", "occupant displacement X", 1, "x_m", "m", 1},
};

/* The pulse column of quantity q ("decel_g", "v_ms", "x_m") of mass. */
static json_t *pulse_column(json_t *pulse, const struct model *m, int mass, const char *q,
			    char *name, size_t nsz)
{
	/* decelerations are named for the role (api/result.c), the rest for
	 * the mass */
	snprintf(name, nsz, "%s_%s", !strcmp(q, "decel_g") ? (mass ? "occupant" : "vehicle") :
		 m->mass_names[mass], q);
	return json_object_get(pulse, name);
}

static int export_channel(struct sig_test *t, json_t *pulse, const struct model *m,
			  int k, double dt, int pre, struct err *e)
{
	char column[96], vname[96];
	int mass = export_channels[k].mass;
	json_t *col = pulse_column(pulse, m, mass, export_channels[k].quantity, column,
				   sizeof column);
	json_t *vcol = pulse_column(pulse, m, mass, "v_ms", vname, sizeof vname);
	size_t n = json_array_size(col);
	struct sig_channel *c;
	double f = export_channels[k].factor, first, v0;

	if (!json_is_array(col) || n < 2)
		return err_set(e, ERR_BAD_INPUT, "the result's pulse has no '%s' column",
			       column);
	c = sig_test_add(t);
	snprintf(c->code, sizeof c->code, "%s", export_channels[k].code);
	free(c->name);
	c->name = xstrdup(export_channels[k].name);
	sig_channel_set_unit(c, export_channels[k].unit, strlen(export_channels[k].unit));
	c->dt_s = dt;
	c->t0_s = -pre * dt;
	c->t0_given = 1;
	c->n = (int)n + pre;
	c->values = xmalloc(sizeof(double) * (n + (size_t)pre));
	/* before impact every mass moves on at its first speed: no
	 * acceleration, a constant velocity, a displacement v0 t (t < 0) */
	first = json_number_value(json_array_get(col, 0));
	v0 = json_number_value(json_array_get(vcol, 0));
	for (int i = 0; i < pre; i++) {
		double ti = (i - pre) * dt;
		const char *q = export_channels[k].quantity;
		c->values[i] = !strcmp(q, "decel_g") ? 0 : !strcmp(q, "v_ms") ? f * first
			       : f * (first + v0 * ti);
	}
	for (size_t i = 0; i < n; i++)   /* SI values; the unit's scale is 1 */
		c->values[pre + i] = f * json_number_value(json_array_get(col, i));
	return 0;
}

int test_from_result(json_t *result, struct sig_test *t, struct err *e)
{
	json_t *sc = json_object_get(result, "scenario"), *pulse = json_object_get(result, "pulse");
	json_t *ts = json_object_get(pulse, "t_s");
	const char *model = json_string_value(json_object_get(sc, "model"));
	const char *id = json_string_value(json_object_get(result, "id"));
	const struct model *m = model_find(model ? model : "");
	char v[64], name[200];
	int pre;

	if (!json_is_object(sc) || !json_is_array(ts) || json_array_size(ts) < 2)
		return err_set(e, ERR_BAD_INPUT, "the result has no pulse: run the scenario "
			       "with \"pulse\": true");
	if (!m)
		return err_set(e, ERR_BAD_INPUT, "the result names no known model");
	double dt = json_number_value(json_array_get(ts, 1)) - json_number_value(json_array_get(ts, 0));
	if (!(dt > 0))
		return err_set(e, ERR_BAD_INPUT, "the result's pulse has no sampling interval");
	pre = (int)lround(TEST_EXPORT_PRE_S / dt);
	snprintf(name, sizeof name, "crashpulse %s %s", model, id ? id : "");
	/* the folder's files are named after the result (its id) */
	t->name = xstrdup(id ? id : model);
	sig_header_add(&t->hdr, "Data format edition number", "1.6", 3);
	sig_header_add(&t->hdr, "Name of the test", name, strlen(name));
	snprintf(v, sizeof v, "%.17g", json_number_value(json_object_get(sc, "speed_kmh")));
	sig_header_add(&t->hdr, "Impact velocity", v, strlen(v));
	snprintf(v, sizeof v, "%.17g", json_number_value(json_object_get(sc, "vehicle_mass_kg")));
	sig_header_add(&t->hdr, "Test object mass", v, strlen(v));
	sig_header_add(&t->hdr, "Comments", "simulated by crashpulse (SPEC 9 export)", 39);
	for (size_t k = 0; k < sizeof export_channels / sizeof export_channels[0]; k++)
		if (export_channel(t, pulse, m, (int)k, dt, pre, e)) {
			sig_test_release(t);
			sig_test_init(t);
			return -1;
		}
	/* a collision's partner (SPEC 12) as test object 2, along its own
	 * direction of travel: a partner vehicle's body or the trolley (the
	 * fixed wall behind a face has none) */
	json_t *lc = json_object_get(sc, "load_case");
	const char *lt = json_string_value(json_object_get(lc, "type"));
	if (lt && strcmp(lt, "deformable_barrier") &&
	    json_is_array(json_object_get(pulse, "partner_decel_g"))) {
		static const struct {
			const char *code, *name, *column, *unit;
			double factor;
		} pc[] = {
			{"20VEHC000000ACXP", "partner acceleration X", "partner_decel_g",
			 "m/s**2", -G_ACCEL_EXPORT},
			{"20VEHC000000VEXP", "partner velocity X", "partner_velocity_kmh",
			 "m/s", -1 / 3.6},
		};
		for (size_t k = 0; k < sizeof pc / sizeof pc[0]; k++) {
			json_t *col = json_object_get(pulse, pc[k].column);
			size_t n = json_array_size(col);
			struct sig_channel *c = sig_test_add(t);
			snprintf(c->code, sizeof c->code, "%s", pc[k].code);
			free(c->name);
			c->name = xstrdup(pc[k].name);
			sig_channel_set_unit(c, pc[k].unit, strlen(pc[k].unit));
			c->dt_s = dt;
			c->t0_s = 0;
			c->n = (int)n;
			c->values = xmalloc(sizeof(double) * (n ? n : 1));
			for (size_t i = 0; i < n; i++)
				c->values[i] = pc[k].factor * json_number_value(json_array_get(col, i));
		}
	}
	return 0;
}
