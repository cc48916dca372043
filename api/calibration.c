/*
 * This file contains the JSON side of the calibration job (calibration.h):
 * the problem parsed and validated into a struct cal_problem
 * (study/calibrate.h), its canonical form and cost, and the result
 * encoded.  The fit itself is study/calibrate.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "calibration.h"
#include "model_data.h"
#include "../study/calibrate.h"
#include "../common/csv.h"
#include "../signal/figures.h"
#include "../signal/j211.h"
#include "../signal/select.h"
#include "../study/testref.h"

static const char *const extra_keys[] = {
	"variables", "cases", "algorithm", "max_evaluations", "xtol_rel",
	"restarts", "polish_evaluations", "require_valid", "note", "objective", NULL};

static int find_name(const char *const *names, int n, const char *s)
{
	for (int i = 0; i < n; i++)
		if (names[i] && strcmp(names[i], s) == 0)
			return i;
	return -1;
}

/* ---- the problem ---- */

static void problem_release(struct cal_problem *p)
{
	cal_problem_release(p);
	scenario_release(&p->base);
}

static int get_num(json_t *o, const char *key, double def, double lo, double hi,
		   const char *field, double *out, struct err *e)
{
	json_t *v = json_object_get(o, key);
	if (!v) {
		*out = def;
		return 0;
	}
	if (!json_is_number(v) || !isfinite(json_number_value(v)))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a number", field);
	*out = json_number_value(v);
	if (*out < lo || *out > hi)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be in [%g, %g], got %g",
				 field, lo, hi, *out);
	return 0;
}

/* "t_s,decel_g" rows (a header line is skipped). */
static int parse_pulse_csv(const char *csv, struct cal_target *t,
			   const char *field, struct err *e)
{
	int cap = 256, n = 0;
	const char *p = csv;

	t->pulse_t = xmalloc(sizeof(double) * (size_t)cap);
	t->pulse_g = xmalloc(sizeof(double) * (size_t)cap);
	while (*p) {
		const char *eol = strchr(p, '\n');
		size_t len = eol ? (size_t)(eol - p) : strlen(p);
		char line[128];
		if (len >= sizeof(line))
			return err_field(e, ERR_BAD_INPUT, field, "'%s': line %d too long", field, n + 1);
		memcpy(line, p, len);
		line[len] = 0;
		p += len + (eol ? 1 : 0);
		double a, b;
		char tail;
		if (sscanf(line, " %lf , %lf %c", &a, &b, &tail) == 2) {
			if (!isfinite(a) || !isfinite(b) || (n && a <= t->pulse_t[n - 1]))
				return err_field(e, ERR_BAD_INPUT, field, "'%s': row %d: times must "
						 "increase, values finite", field, n + 1);
			if (n == CAL_MAX_PULSE_ROWS)
				return err_field(e, ERR_BAD_INPUT, field, "'%s': at most %d rows",
						 field, CAL_MAX_PULSE_ROWS);
			if (n == cap) {
				cap *= 2;
				t->pulse_t = xrealloc(t->pulse_t, sizeof(double) * (size_t)cap);
				t->pulse_g = xrealloc(t->pulse_g, sizeof(double) * (size_t)cap);
			}
			t->pulse_t[n] = a;
			t->pulse_g[n] = b;
			n++;
		} else if (n > 0 || strspn(line, " \t\r") != len) {
			if (n > 0 && strspn(line, " \t\r") == len)
				continue;
			if (n > 0 || strchr(line, ',') == NULL)
				return err_field(e, ERR_BAD_INPUT, field, "'%s': cannot read row "
						 "'%.40s' (t_s,decel_g)", field, line);
		}
	}
	if (n < 2)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' needs at least 2 rows t_s,decel_g",
				 field);
	t->pulse_n = n;
	return 0;
}

/* A target's "test" reference refused by the installed test source
 * (scenario_set_test_source), with the field named: the daemon takes a
 * stored test's id only.  Does no I/O.  0, or -1 with e. */
static int test_ref_check(const char *ref, const char *f, int need_source, struct err *e)
{
	const struct test_source *src = scenario_test_source();
	char msg[sizeof e->msg];

	if (!need_source && (!src || !src->check))
		return 0;           /* measured already: nothing will be read */
	if (testref_check(src, ref, e) == 0)
		return 0;
	snprintf(msg, sizeof msg, "%s", e->msg);
	return err_field(e, ERR_BAD_INPUT, f, "'%s': %s", f, msg);
}

/* The test a target names ("test": a reference the test source resolves)
 * and its vehicle channel ("channel", else found as analyze finds it);
 * the index, or -1 with e set. */
static int target_test(json_t *o, const char *field, struct sig_test *t, struct err *e)
{
	const char *ref = json_string_value(json_object_get(o, "test"));
	json_t *ch = json_object_get(o, "channel");
	char f[256];

	snprintf(f, sizeof f, "%s.test", field);
	if (!ref)
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a path or a stored test's id", f);
	if (test_ref_check(ref, f, 1, e))
		return -1;
	if (scenario_test_source()->load(scenario_test_source()->ud, ref, t, e)) {
		snprintf(e->field, sizeof e->field, "%.95s", f);
		return -1;
	}
	snprintf(f, sizeof f, "%s.channel", field);
	if (ch && !json_is_string(ch))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a channel selector", f);
	return testref_vehicle_channel(t, json_string_value(ch), f, e);
}

/* The CFC of a target from a test ("cfc", default 60) into t->cfc. */
static int target_cfc(json_t *o, const char *field, int def, struct cal_target *t,
		      struct err *e)
{
	double cfc = def;
	char f[256];

	snprintf(f, sizeof f, "%s.cfc", field);
	if (get_num(o, "cfc", def, 0, 1000, f, &cfc, e))
		return -1;
	if (cfc != 0 && !j211_valid_cfc((int)cfc))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be 60, 180, 600 or 1000 (0: none), "
				 "got %g", f, cfc);
	t->cfc = (int)cfc;
	return 0;
}

/* A test's vehicle pulse as the target's "csv" (t_s,decel_g from time
 * zero, filtered with its class, study/testref.h): written into o, so the
 * canonical problem holds the pulse itself and a job never re-reads the
 * test. */
static int test_pulse_csv(json_t *o, const char *field, int cfc, struct err *e)
{
	struct sig_test t;
	struct strbuf sb = STRBUF_INIT;
	struct csv w;
	double *ts = xmalloc(sizeof(double) * CAL_MAX_PULSE_ROWS);
	double *g = xmalloc(sizeof(double) * CAL_MAX_PULSE_ROWS);
	int i, n, rc = -1;

	sig_test_init(&t);
	if ((i = target_test(o, field, &t, e)) < 0 ||
	    testref_pulse_rows(&t.ch[i], cfc, CAL_MAX_PULSE_ROWS, ts, g, &n, e))
		goto out;
	csv_init(&w, &sb);
	csv_str(&w, "t_s");
	csv_str(&w, "decel_g");
	csv_end_row(&w);
	for (int k = 0; k < n; k++) {
		csv_num(&w, ts[k]);
		csv_num(&w, g[k]);
		csv_end_row(&w);
	}
	json_object_set_new(o, "csv", json_string(sb.buf));
	rc = 0;
out:
	free(ts);
	free(g);
	strbuf_release(&sb);
	sig_test_release(&t);
	return rc;
}

/* A scalar target read off a test: "quantity" names a figure of the
 * test (SPEC 9), its value is measured there (at the case's speed as v0),
 * and the model's counterpart is fitted to it. */
static int test_figure_target(json_t *o, struct cal_target *t, double speed_kmh,
			      const char *field, struct err *e)
{
	static const char *const figure[][2] = {
		{"peak_decel_g", "peak_vehicle_decel_g"},
		/* a test's crush is the whole travel of the vehicle into the
		 * barrier: the bumper's stroke included (SPEC 13) */
		{"dynamic_crush_m", "max_vehicle_travel_m"},
		{"time_of_dynamic_crush_s", "max_vehicle_travel_t_s"},
		{"rebound_velocity_kmh", "rebound_velocity_kmh"},
	};
	struct figures_vehicle fv;
	struct sig_test st;
	char f[256];
	int k = 0, i;

	while (k < 4 && strcmp(figure[k][0], t->quantity))
		k++;
	snprintf(f, sizeof f, "%s.quantity", field);
	if (k == 4)
		return err_field(e, ERR_BAD_INPUT, f, "'%s': '%s' is not a test figure calibration "
				 "reads (peak_decel_g, dynamic_crush_m, time_of_dynamic_crush_s, "
				 "rebound_velocity_kmh, or pulse)", f, t->quantity);
	snprintf(t->quantity, sizeof t->quantity, "%s", figure[k][1]);
	if (json_object_get(o, "value"))
		return 0;               /* measured already (a canonical problem) */
	sig_test_init(&st);
	if ((i = target_test(o, field, &st, e)) >= 0 &&
	    figures_vehicle(&st.ch[i], speed_kmh, &fv, e) == 0) {
		double v[4] = {fv.peak_decel_g, fv.dynamic_crush_m,
			       fv.time_of_dynamic_crush_s, fv.rebound_velocity_kmh};
		json_object_set_new(o, "value", json_real(v[k]));
	}
	sig_test_release(&st);
	return json_object_get(o, "value") ? 0 : -1;
}

/* A target pulse: "csv" (t_s,decel_g rows) -- or "test" (then "channel",
 * "cfc") made into one -- and "scale" (g, default 1). */
static int parse_pulse_target(json_t *o, struct cal_target *t, const char *field,
			      struct err *e)
{
	int from_test = json_object_get(o, "test") != NULL;
	char f[256];

	if (target_cfc(o, field, from_test ? 60 : 0, t, e))
		return -1;
	if (from_test && !json_object_get(o, "csv") && test_pulse_csv(o, field, t->cfc, e))
		return -1;
	json_t *csv = json_object_get(o, "csv");

	snprintf(f, sizeof(f), "%s.csv", field);
	if (!json_is_string(csv))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be the pulse as CSV text "
				 "(t_s,decel_g rows)", f);
	if (parse_pulse_csv(json_string_value(csv), t, f, e))
		return -1;
	snprintf(f, sizeof(f), "%s.scale", field);
	return get_num(o, "scale", 1, 1e-12, 1e12, f, &t->scale, e);
}

/* A quantity's published "value" (required) and "scale" (|value|, or 1
 * for a zero value, by default). */
static int parse_value_target(json_t *o, struct cal_target *t, const char *field,
			      struct err *e)
{
	char f[256];

	snprintf(f, sizeof(f), "%s.value", field);
	if (!json_object_get(o, "value"))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' is required", f);
	if (get_num(o, "value", 0, -1e12, 1e12, f, &t->value, e))
		return -1;
	snprintf(f, sizeof(f), "%s.scale", field);
	return get_num(o, "scale", t->value != 0 ? fabs(t->value) : 1, 1e-12,
		       1e12, f, &t->scale, e);
}

static int parse_target(json_t *o, const struct model *m, struct cal_target *t,
			double speed_kmh, int def_iso, const char *field, struct err *e)
{
	static const char *const keys[] = {"quantity", "value", "weight", "scale",
		"tolerance", "csv", "note", "test", "channel", "cfc", "objective", NULL};
	const char *k;
	json_t *v;
	char f[256];

	memset(t, 0, sizeof(*t));
	if (!json_is_object(o))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be an object", field);
	json_object_foreach(o, k, v) {
		if (find_name(keys, 11, k) < 0)
			return err_field(e, ERR_BAD_INPUT, field, "'%s.%s' is not a field (quantity, "
					 "value, weight, scale, tolerance, csv, note, test, "
					 "channel, cfc, objective)", field, k);
	}
	json_t *q = json_object_get(o, "quantity");
	snprintf(f, sizeof(f), "%s.quantity", field);
	if (!json_is_string(q))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a string", f);
	snprintf(t->quantity, sizeof(t->quantity), "%s", json_string_value(q));
	int is_pulse = strcmp(t->quantity, "pulse") == 0;
	json_t *ref = json_object_get(o, "test");
	snprintf(f, sizeof(f), "%s.test", field);
	/* a canonical problem holds its "csv" or "value" and reads nothing,
	 * but the daemon takes no path even so */
	if (json_is_string(ref) && test_ref_check(json_string_value(ref), f, 0, e))
		return -1;
	snprintf(f, sizeof(f), "%s.quantity", field);
	if (!is_pulse && json_object_get(o, "test") &&
	    test_figure_target(o, t, speed_kmh, field, e))
		return -1;
	if (!is_pulse && !quantity_known(m, t->quantity))
		return err_field(e, ERR_UNUSABLE, f, "'%s': unknown quantity '%s' for model '%s' "
				 "(a metric, a *_t_s time, peak_decel_g.MASS, "
				 "peak_force_n.ELEM, energy_absorbed_pct.ELEM, slack_t_s, "
				 "slack_relv_kmh, or pulse)", f, t->quantity, m->id);
	snprintf(f, sizeof(f), "%s.weight", field);
	if (get_num(o, "weight", 1, 0, 1e6, f, &t->weight, e))
		return -1;
	json_t *obj = json_object_get(o, "objective");
	snprintf(f, sizeof(f), "%s.objective", field);
	if (obj && (!json_is_string(obj) || (strcmp(json_string_value(obj), "rms") &&
					     strcmp(json_string_value(obj), "iso18571"))))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be \"rms\" (the default) or \"iso18571\"", f);
	/* the problem's "objective" is every pulse target's default */
	t->iso18571 = obj ? !strcmp(json_string_value(obj), "iso18571") : def_iso && is_pulse;
	if (t->iso18571 && !is_pulse)
		return err_field(e, ERR_UNUSABLE, f, "'%s': \"iso18571\" rates a pulse: the target's "
				 "quantity must be \"pulse\", not '%s'", f, t->quantity);
	if (is_pulse ? parse_pulse_target(o, t, field, e)
		     : parse_value_target(o, t, field, e))
		return -1;
	if (json_object_get(o, "tolerance")) {
		snprintf(f, sizeof(f), "%s.tolerance", field);
		if (get_num(o, "tolerance", 0, 0, 1e6, f, &t->tol, e))
			return -1;
		t->has_tol = 1;
	}
	return 0;
}

/* Variable i named k: [min, max] (start: the base's value) or {min,
 * max, start}; the bounds must be values the field takes. */
static int parse_variable(struct cal_problem *p, int i, const char *k, json_t *v,
			  struct err *e)
{
	char f[160];
	struct scenario t = p->base;
	double cur = 0;

	snprintf(f, sizeof(f), "variables.%s", k);
	if (strlen(k) >= sizeof(p->var[i]))
		return err_field(e, ERR_BAD_INPUT, f, "'%s': name too long", f);
	snprintf(p->var[i], sizeof(p->var[i]), "%s", k);
	if (scenario_get(&p->base, k, &cur))
		return err_field(e, ERR_UNUSABLE, f, "'%s' is not a field of model '%s'",
				 f, p->base.model->id);
	if (json_is_array(v) && json_array_size(v) == 2 &&
	    json_is_number(json_array_get(v, 0)) &&
	    json_is_number(json_array_get(v, 1))) {
		p->lo[i] = json_number_value(json_array_get(v, 0));
		p->hi[i] = json_number_value(json_array_get(v, 1));
		p->x0[i] = cur;
	} else if (json_is_object(v)) {
		if (get_num(v, "min", NAN, -1e300, 1e300, f, &p->lo[i], e) ||
		    get_num(v, "max", NAN, -1e300, 1e300, f, &p->hi[i], e) ||
		    get_num(v, "start", cur, -1e300, 1e300, f, &p->x0[i], e))
			return -1;
	} else {
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be [min, max] or "
				 "{\"min\", \"max\", \"start\"}", f);
	}
	/* a bound missing is a field wrong on its own; two bounds that do not
	 * make a box do not work together (common/err.h) */
	if (!(p->lo[i] < p->hi[i]))
		return err_field(e, isnan(p->lo[i]) || isnan(p->hi[i]) ? ERR_BAD_INPUT
				 : ERR_UNUSABLE, f, "'%s': min must be below max", f);
	if (p->x0[i] < p->lo[i])
		p->x0[i] = p->lo[i];
	if (p->x0[i] > p->hi[i])
		p->x0[i] = p->hi[i];
	struct err e2;
	if (scenario_set(&t, k, p->lo[i], &e2) || scenario_set(&t, k, p->hi[i], &e2))
		return err_field(e, ERR_BAD_INPUT, f, "'%s': %s", f, e2.msg);
	return 0;
}

static int parse_variables(json_t *body, struct cal_problem *p, struct err *e)
{
	json_t *vars = json_object_get(body, "variables"), *v;
	const char *k;

	if (!json_is_object(vars) || json_object_size(vars) < 1 ||
	    json_object_size(vars) > CAL_MAX_VARS)
		return err_field(e, ERR_BAD_INPUT, "variables", "'variables' must map 1 to %d "
				 "field names to [min, max] or {min, max, start}",
				 CAL_MAX_VARS);
	json_object_foreach(vars, k, v) {
		if (parse_variable(p, p->n_vars++, k, v, e))
			return -1;
	}
	return 0;
}

/* The fields a case fixes: "set": {NAME: value}, each a value it takes. */
static int parse_set(json_t *set, const char *f, const struct scenario *base,
		     struct cal_case *cs, struct err *e)
{
	const char *k;
	json_t *v;
	char f2[192];

	if (!json_is_object(set) || json_object_size(set) > CAL_MAX_SETS)
		return err_field(e, ERR_BAD_INPUT, f, "'%s.set' must map at most %d "
				 "field names to numbers", f, CAL_MAX_SETS);
	json_object_foreach(set, k, v) {
		struct scenario t = *base;
		struct err e2;
		snprintf(f2, sizeof(f2), "%s.set.%s", f, k);
		if (!json_is_number(v) ||
		    scenario_set(&t, k, json_number_value(v), &e2))
			return err_field(e, ERR_BAD_INPUT, f2, "'%s': must be a number "
					 "a field takes", f2);
		snprintf(cs->set_name[cs->n_set], 64, "%s", k);
		cs->set_value[cs->n_set++] = json_number_value(v);
	}
	return 0;
}

static int parse_case(json_t *co, const char *f, struct cal_problem *p, int def_iso,
		      struct cal_case *cs, struct err *e)
{
	static const char *const ckeys[] = {"speed_kmh", "set", "targets",
		"note", NULL};
	const char *k;
	json_t *v;
	char f2[192];

	if (!json_is_object(co))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be an object", f);
	json_object_foreach(co, k, v) {
		if (find_name(ckeys, 4, k) < 0)
			return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' is not a field "
					 "(speed_kmh, set, targets, note)", f, k);
	}
	snprintf(f2, sizeof(f2), "%s.speed_kmh", f);
	if (get_num(co, "speed_kmh", p->base.speed_kmh, 0,
		    SCENARIO_MAX_SPEED_KMH, f2, &cs->speed_kmh, e))
		return -1;
	json_t *set = json_object_get(co, "set");
	if (set && parse_set(set, f, &p->base, cs, e))
		return -1;
	json_t *tg = json_object_get(co, "targets");
	if (!json_is_array(tg) || json_array_size(tg) < 1 ||
	    json_array_size(tg) > CAL_MAX_TARGETS)
		return err_field(e, ERR_BAD_INPUT, f, "'%s.targets' must be an array of 1 "
				 "to %d targets", f, CAL_MAX_TARGETS);
	for (size_t t = 0; t < json_array_size(tg); t++) {
		snprintf(f2, sizeof(f2), "%s.targets[%zu]", f, t);
		if (parse_target(json_array_get(tg, t), p->base.model,
				 &cs->tg[cs->n_targets++], cs->speed_kmh, def_iso, f2, e))
			return -1;
	}
	return 0;
}

/* The problem's "objective": "rms" (the default) or "iso18571", every
 * pulse target's unless it names its own; *iso 1 for iso18571. */
static int parse_objective(json_t *body, int *iso, struct err *e)
{
	json_t *o = json_object_get(body, "objective");

	*iso = 0;
	if (!o)
		return 0;
	if (!json_is_string(o))
		return err_field(e, ERR_BAD_INPUT, "objective", "'objective' must be a string: "
				 "\"rms\" (the default) or \"iso18571\"");
	if (strcmp(json_string_value(o), "rms") && strcmp(json_string_value(o), "iso18571"))
		return err_field(e, ERR_UNUSABLE, "objective", "'objective' must be \"rms\" (the "
				 "default) or \"iso18571\" (the ISO/TS 18571 rating of every pulse "
				 "target), got '%.40s'", json_string_value(o));
	*iso = !strcmp(json_string_value(o), "iso18571");
	return 0;
}

/* An iso18571 problem rates pulses: one target at least must be one. */
static int check_objective(const struct cal_problem *p, struct err *e)
{
	for (int c = 0; c < p->n_cases; c++)
		for (int k = 0; k < p->cs[c].n_targets; k++)
			if (p->cs[c].tg[k].iso18571)
				return 0;
	return err_field(e, ERR_UNUSABLE, "objective", "'objective': \"iso18571\" rates a pulse, "
			 "and no target is one (\"quantity\": \"pulse\" with its \"test\" or \"csv\")");
}

static int parse_cases(json_t *body, struct cal_problem *p, struct err *e)
{
	int iso;
	json_t *cases = json_object_get(body, "cases");
	char f[160];

	if (!json_is_array(cases) || json_array_size(cases) < 1 ||
	    json_array_size(cases) > CAL_MAX_CASES)
		return err_field(e, ERR_BAD_INPUT, "cases", "'cases' must be an array of 1 to %d "
				 "{speed_kmh, set, targets}", CAL_MAX_CASES);
	if (parse_objective(body, &iso, e))
		return -1;
	for (size_t c = 0; c < json_array_size(cases); c++) {
		snprintf(f, sizeof(f), "cases[%zu]", c);
		if (parse_case(json_array_get(cases, c), f, p, iso, &p->cs[p->n_cases++], e))
			return -1;
	}
	return iso ? check_objective(p, e) : 0;
}

static int parse_options(json_t *body, struct lsq_options *o, struct err *e)
{
	json_t *alg = json_object_get(body, "algorithm");
	const char *an = alg ? json_string_value(alg) : "bobyqa";
	double me, rs, pe;

	if (!an)
		return err_field(e, ERR_BAD_INPUT, "algorithm", "'algorithm' must be a string");
	if ((o->algorithm = lsq_algorithm_find(an)) < 0)
		return err_field(e, ERR_UNUSABLE, "algorithm", "'algorithm' must be bobyqa, "
				 "neldermead, sbplx or crs2, got '%.20s'", an);
	if (get_num(body, "max_evaluations", 2000, 1, 200000, "max_evaluations", &me, e) ||
	    get_num(body, "xtol_rel", 1e-6, 0, 1, "xtol_rel", &o->xtol_rel, e))
		return -1;
	o->max_evals = (long)me;
	if (get_num(body, "restarts", 0, 0, 100, "restarts", &rs, e) ||
	    get_num(body, "polish_evaluations", 0, 0, 200000, "polish_evaluations",
		    &pe, e))
		return -1;
	o->restarts = (int)rs;
	o->polish_evals = (long)pe;
	return 0;
}

/* Parse a body (or a canonical problem) into p; release p either way. */
static int parse_problem(json_t *body, struct cal_problem *p, struct err *e)
{
	memset(p, 0, sizeof(*p));
	if (scenario_from_json(body, extra_keys, &p->base, e))
		return -1;
	if (parse_variables(body, p, e) || parse_cases(body, p, e) ||
	    parse_options(body, &p->opt, e))
		return -1;
	json_t *rv = json_object_get(body, "require_valid");
	if (rv && !json_is_boolean(rv))
		return err_field(e, ERR_BAD_INPUT, "require_valid", "'require_valid' must be "
				 "true or false");
	p->require_valid = !rv || json_is_true(rv);
	const struct model_data_hooks *h = model_data_hooks(p->base.model);
	p->has_data = h != NULL;
	p->data_rows = h ? h->rows(p->base.model) : 0;
	return 0;
}

static json_t *target_json(const struct cal_target *t)
{
	json_t *o = json_object();
	json_object_set_new(o, "quantity", json_string(t->quantity));
	json_object_set_new(o, "weight", json_real(t->weight));
	json_object_set_new(o, "scale", json_real(t->scale));
	if (t->pulse_n) {
		json_object_set_new(o, "rows", json_integer(t->pulse_n));
	} else {
		json_object_set_new(o, "value", json_real(t->value));
	}
	if (t->has_tol)
		json_object_set_new(o, "tolerance", json_real(t->tol));
	if (t->iso18571)
		json_object_set_new(o, "objective", json_string("iso18571"));
	return o;
}

/* The cases as given (a pulse's CSV text is part of the problem) with
 * the speed and every target's weight and scale filled. */
static json_t *canonical_cases(json_t *body, const struct cal_problem *p)
{
	json_t *cases = json_deep_copy(json_object_get(body, "cases"));

	for (int c = 0; c < p->n_cases; c++) {
		json_t *co = json_array_get(cases, (size_t)c);
		json_object_set_new(co, "speed_kmh", json_real(p->cs[c].speed_kmh));
		json_t *tg = json_object_get(co, "targets");
		for (int k = 0; k < p->cs[c].n_targets; k++) {
			const struct cal_target *t = &p->cs[c].tg[k];
			json_t *to = json_array_get(tg, (size_t)k);
			json_object_set_new(to, "weight", json_real(t->weight));
			json_object_set_new(to, "scale", json_real(t->scale));
		}
	}
	return cases;
}

json_t *calibration_validate(json_t *body, struct err *e)
{
	struct cal_problem *p = xmalloc(sizeof(*p));
	json_t *out = NULL;

	if (parse_problem(body, p, e))
		goto out;
	out = scenario_canonical(&p->base);
	json_t *vars = json_object();
	for (int i = 0; i < p->n_vars; i++)
		json_object_set_new(vars, p->var[i], json_pack("{s:f, s:f, s:f}",
			"min", p->lo[i], "max", p->hi[i], "start", p->x0[i]));
	json_object_set_new(out, "variables", vars);
	json_object_set_new(out, "cases", canonical_cases(body, p));
	json_object_set_new(out, "algorithm",
			    json_string(lsq_algorithm_name(p->opt.algorithm)));
	json_object_set_new(out, "max_evaluations", json_integer(p->opt.max_evals));
	json_object_set_new(out, "xtol_rel", json_real(p->opt.xtol_rel));
	json_object_set_new(out, "restarts", json_integer(p->opt.restarts));
	json_object_set_new(out, "polish_evaluations",
			    json_integer(p->opt.polish_evals));
	/* only when off, so the ids of the problems solved before stay */
	if (!p->require_valid)
		json_object_set_new(out, "require_valid", json_false());
	if (json_is_string(json_object_get(body, "objective")) &&
	    !strcmp(json_string_value(json_object_get(body, "objective")), "iso18571"))
		json_object_set_new(out, "objective", json_string("iso18571"));
out:
	problem_release(p);
	free(p);
	return out;
}

long calibration_cost(json_t *canonical)
{
	json_t *me = json_object_get(canonical, "max_evaluations");
	json_t *rs = json_object_get(canonical, "restarts");
	json_t *pe = json_object_get(canonical, "polish_evaluations");
	long n = json_is_integer(me) ? (long)json_integer_value(me) : 2000;
	n *= 1 + (json_is_integer(rs) ? (long)json_integer_value(rs) : 0);
	n += json_is_integer(pe) ? (long)json_integer_value(pe) : 0;
	return n * (long)json_array_size(json_object_get(canonical, "cases"));
}

/* ---- the result ---- */

static json_t *snapshot_json(const void *problem, const void *snapshot)
{
	const struct cal_snapshot *s = snapshot;

	(void)problem;
	return json_pack("{s:f, s:I}", "objective", s->objective,
			 "evaluations", (json_int_t)s->evaluations);
}

/* The canonical scenario case c ran at the fitted x (what `crashpulse
 * run` takes to run it again), with the model's data as that run had it
 * (a kamal vehicle with its fitted rows, scale factors as they are);
 * NULL if the model rejects it. */
static json_t *fitted_scenario_json(const struct cal_problem *p, int c, const double *x)
{
	const struct model *m = p->base.model;
	const struct model_data_hooks *h = model_data_hooks(m);
	int own = p->has_data && p->base.model_data && h && h->data_json;
	double *data = own ? xmalloc(m->data_size) : NULL;
	struct scenario sc;
	json_t *o = NULL;

	if (cal_case_scenario(p, c, x, &sc, data) == 0) {
		if (own)
			sc.model_data_json = h->data_json(m, data);
		o = scenario_canonical(&sc);
		if (own)
			json_decref(sc.model_data_json);
	}
	free(data);
	return o;
}

/* Every residual of case c: the target, what the model gives, the
 * residual, and when known the relative error and the tolerance check;
 * the case's fitted run (its scenario, metrics, validity). */
static json_t *case_json(const struct cal_problem *p, int c, const double *x,
			 const struct cal_case_result *cr)
{
	const struct cal_case *cs = &p->cs[c];
	json_t *rows = json_array();

	for (int k = 0; k < cs->n_targets; k++) {
		const struct cal_target *t = &cs->tg[k];
		const struct cal_residual *r = &cr->res[k];
		json_t *o = target_json(t);
		json_object_set_new(o, t->iso18571 ? "iso18571_overall" :
				    t->pulse_n ? "rms_error_g" : "model", json_real(r->model));
		if (r->has_rating) {
			const struct iso18571 *q = &r->rating;
			json_object_set_new(o, "iso18571", json_pack("{s:f, s:f, s:f, s:f, s:f, s:s}",
				"corridor", q->corridor, "phase", q->phase, "magnitude",
				q->magnitude, "slope", q->slope, "overall", q->overall,
				"grade", q->grade));
		}
		json_object_set_new(o, "residual", json_real(r->residual));
		if (r->has_relative)
			json_object_set_new(o, "relative_error",
					    json_real(r->relative_error));
		if (r->within >= 0)
			json_object_set_new(o, "within", json_boolean(r->within));
		json_array_append_new(rows, o);
	}
	json_t *o = json_pack("{s:f, s:o, s:o, s:b}", "speed_kmh", cs->speed_kmh,
			      "residuals", rows, "metrics", metrics_encode(&cr->mi, &cr->mx),
			      "valid", cr->valid);
	json_t *sc = fitted_scenario_json(p, c, x);
	if (sc)
		json_object_set_new(o, "scenario", sc);
	return o;
}

/* The fitted data document (e.g. the kamal vehicle: scales folded into
 * the curves), or NULL when the model has none. */
static json_t *fitted_data_json(const struct cal_problem *p, double *data)
{
	const struct model *m = p->base.model;
	const struct model_data_hooks *h = model_data_hooks(m);

	if (!data || !h || !h->to_json)
		return NULL;
	h->fold(m, data);
	return h->to_json(m, data);
}

static json_t *result_json(const struct cal_problem *p, struct cal_result *r)
{
	json_t *out = json_object(), *vars = json_object(), *x0 = json_object();
	json_t *cases = json_array();

	for (int i = 0; i < p->n_vars; i++) {
		json_object_set_new(vars, p->var[i], json_real(r->x[i]));
		json_object_set_new(x0, p->var[i], json_real(p->x0[i]));
	}
	for (int c = 0; c < p->n_cases; c++)
		json_array_append_new(cases, case_json(p, c, r->x, &r->cases[c]));
	json_object_set_new(out, "model", json_string(p->base.model->id));
	json_object_set_new(out, "variables", vars);
	json_object_set_new(out, "start", x0);
	json_object_set_new(out, "objective", json_real(r->objective));
	json_object_set_new(out, "objective_start", json_real(r->objective_start));
	json_object_set_new(out, "evaluations", json_integer(r->evaluations));
	/* a fit through invalid runs is no fit: say so (require_valid keeps
	 * them out of the search; without it they only count) */
	json_object_set_new(out, "valid", json_boolean(r->valid));
	json_object_set_new(out, "invalid_runs", json_integer(r->invalid_runs));
	json_object_set_new(out, "require_valid", json_boolean(p->require_valid));
	json_object_set_new(out, "nlopt_status", json_integer(r->status));
	json_object_set_new(out, "algorithm",
			    json_string(lsq_algorithm_name(p->opt.algorithm)));
	json_object_set_new(out, "cases", cases);
	json_t *veh = fitted_data_json(p, r->data);
	if (veh)
		json_object_set_new(out, "vehicle", veh);
	json_object_set_new(out, "wall_s", json_real(r->wall_s));
	return out;
}

static void *calibration_decode(json_t *canonical, struct err *e)
{
	struct cal_problem *p = xmalloc(sizeof(*p));

	if (parse_problem(canonical, p, e) == 0)
		return p;
	problem_release(p);
	free(p);
	return NULL;
}

static json_t *calibration_encode(const void *problem, void *result, struct err *e)
{
	(void)e;
	return result_json(problem, result);
}

static void calibration_free(void *problem, void *result)
{
	cal_result_free(result);
	if (problem) {
		problem_release(problem);
		free(problem);
	}
}

const struct job_kind job_kind_calibration = {
	.kind = "calibration",
	.validate = calibration_validate,
	.cost = calibration_cost,
	.decode = calibration_decode,
	.run = cal_study_run,
	.encode = calibration_encode,
	.snapshot = snapshot_json,
	.free = calibration_free,
};
