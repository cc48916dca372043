/*
 * This file contains the JSON of a measured test's analysis (SPEC 9): its
 * header, its channels, and the vehicle and head figures, shared by
 * `crashpulse analyze` and GET /api/v1/tests/{id}; and a simulated result
 * (its JSON pulse) as a test.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "test_json.h"
#include "../signal/figures.h"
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

static int vehicle_json(const struct test_analyze_opts *o, const struct sig_test *t, json_t **out,
			struct err *e)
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
	*out = json_pack("{s:s, s:f, s:f, s:f, s:f, s:f, s:f}", "channel", t->ch[i].code,
			 "speed_kmh", v0, "peak_decel_g", f.peak_decel_g,
			 "delta_v_kmh", f.delta_v_kmh, "rebound_velocity_kmh",
			 f.rebound_velocity_kmh, "dynamic_crush_m", f.dynamic_crush_m,
			 "time_of_dynamic_crush_s", f.time_of_dynamic_crush_s);
	return 0;
}

static int head_json(const struct test_analyze_opts *o, const struct sig_test *t, json_t **out,
		     struct err *e)
{
	struct figures_head f;
	const struct sig_channel *ch[3];
	int idx[3], rc = select_head(t, o->head, idx, e);

	*out = json_null();
	if (rc)
		return rc < 0 ? -1 : 0;
	for (int k = 0; k < 3; k++)
		ch[k] = &t->ch[idx[k]];
	if (figures_head(ch, &f, e))
		return -1;
	json_decref(*out);
	*out = json_pack("{s:[s,s,s], s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f}", "channels",
			 ch[0]->code, ch[1]->code, ch[2]->code, "hic15", f.hic15.value,
			 "hic15_t1_s", f.hic15.t1_s, "hic15_t2_s", f.hic15.t2_s, "hic36",
			 f.hic36.value, "hic36_t1_s", f.hic36.t1_s, "hic36_t2_s", f.hic36.t2_s,
			 "peak_resultant_g", f.peak_resultant_g, "ais3_risk", f.ais3_risk);
	return 0;
}

json_t *test_analyze_json(const struct sig_test *t, const struct test_analyze_opts *o,
			  struct err *e)
{
	json_t *veh = NULL, *head = NULL, *out = NULL;

	if (vehicle_json(o, t, &veh, e) == 0 && head_json(o, t, &head, e) == 0)
		out = json_pack("{s:o, s:o, s:O, s:O}", "test", test_header_json(&t->hdr),
				"channels", test_channels_json(t), "vehicle", veh, "head", head);
	json_decref(veh);
	json_decref(head);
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

static int export_channel(struct sig_test *t, json_t *pulse, const struct model *m,
			  int k, double dt, struct err *e)
{
	char column[96];
	int mass = export_channels[k].mass;
	/* decelerations are named for the role (api/result.c), the rest for
	 * the mass */
	snprintf(column, sizeof column, "%s_%s", !strcmp(export_channels[k].quantity, "decel_g") ?
		 (mass ? "occupant" : "vehicle") : m->mass_names[mass], export_channels[k].quantity);
	json_t *col = json_object_get(pulse, column);
	size_t n = json_array_size(col);
	struct sig_channel *c;

	if (!json_is_array(col) || n < 2)
		return err_set(e, ERR_BAD_INPUT, "the result's pulse has no '%s' column",
			       column);
	c = sig_test_add(t);
	snprintf(c->code, sizeof c->code, "%s", export_channels[k].code);
	free(c->name);
	c->name = xstrdup(export_channels[k].name);
	sig_channel_set_unit(c, export_channels[k].unit, strlen(export_channels[k].unit));
	c->dt_s = dt;
	c->t0_s = 0;
	c->n = (int)n;
	c->values = xmalloc(sizeof(double) * n);
	for (size_t i = 0; i < n; i++)   /* SI values; the unit's scale is 1 */
		c->values[i] = export_channels[k].factor * json_number_value(json_array_get(col, i));
	return 0;
}

int test_from_result(json_t *result, struct sig_test *t, struct err *e)
{
	json_t *sc = json_object_get(result, "scenario"), *pulse = json_object_get(result, "pulse");
	json_t *ts = json_object_get(pulse, "t_s");
	const struct model *m = model_find(json_string_value(json_object_get(sc, "model")) ?
					   json_string_value(json_object_get(sc, "model")) : "");
	char v[64], name[200];

	if (!json_is_object(sc) || !json_is_array(ts) || json_array_size(ts) < 2)
		return err_set(e, ERR_BAD_INPUT, "the result has no pulse: run the scenario "
			       "with \"pulse\": true");
	if (!m)
		return err_set(e, ERR_BAD_INPUT, "the result names no known model");
	double dt = json_number_value(json_array_get(ts, 1)) - json_number_value(json_array_get(ts, 0));
	snprintf(name, sizeof name, "crashpulse %s %s", json_string_value(json_object_get(sc, "model")),
		 json_string_value(json_object_get(result, "id")));
	t->name = xstrdup(name);
	sig_header_add(&t->hdr, "Data format edition number", "1.6", 3);
	sig_header_add(&t->hdr, "Name of the test", name, strlen(name));
	snprintf(v, sizeof v, "%.17g", json_number_value(json_object_get(sc, "speed_kmh")));
	sig_header_add(&t->hdr, "Impact velocity", v, strlen(v));
	snprintf(v, sizeof v, "%.17g", json_number_value(json_object_get(sc, "vehicle_mass_kg")));
	sig_header_add(&t->hdr, "Test object mass", v, strlen(v));
	sig_header_add(&t->hdr, "Comments", "simulated by crashpulse (SPEC 9 export)", 39);
	for (size_t k = 0; k < sizeof export_channels / sizeof export_channels[0]; k++)
		if (export_channel(t, pulse, m, (int)k, dt, e)) {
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
