/*
 * The calibration and sensitivity job kinds (api/calibration.c,
 * api/sensitivity.c): a known answer recovered from a scalar target and
 * from a target pulse, every residual reported, validation errors naming
 * the field, cancellation; the sensitivity steps, its 0 % row equal to a
 * plain run, the CSV table and the plot data.
 */
#include <string.h>
#include "test.h"
#include "../api/scenario.h"
#include "../api/calibration.h"

static int cancel_now(void *ud)
{
	(void)ud;
	return 1;
}

static json_t *run_kind(const char *kind, const char *text, struct err *e,
			int cancel)
{
	const struct job_kind *k = job_kind_find(kind);
	json_t *body = json_loads(text, 0, NULL), *canon, *res = NULL;
	struct study_ctx ctx = {.cancelled = cancel ? cancel_now : NULL, .workers = 1};
	struct job_run jr;

	CHECK(k != NULL, "job kind '%s' registered", kind);
	CHECK(body != NULL, "test problem parses: %s", text);
	if (!k || !body) {
		json_decref(body);
		return NULL;
	}
	memset(e, 0, sizeof(*e));
	canon = k->validate(body, e);
	json_decref(body);
	if (!canon)
		return NULL;
	CHECK(k->cost(canon) > 0, "%s: cost is positive", kind);
	if (job_run_init(&jr, k, canon, NULL, e) == 0)
		res = job_run_go(&jr, &ctx, e);
	job_run_release(&jr);
	json_decref(canon);
	return res;
}

/* bl at 56 km/h with k_L = 150 kN/m: its deformation and pulse. */
static void reference(double *def, char **csv)
{
	struct scenario sc;
	struct sim r;
	struct err e;
	struct solver *s = solver_new();
	json_t *j = json_loads("{\"model\": \"bl\", \"speed_kmh\": 56, "
			       "\"params\": {\"k_L\": 150000}}", 0, NULL);

	sim_init(&r);
	scenario_from_json(j, NULL, &sc, &e);
	CHECK(sim_run(&sc, s, &r, &e) == 0, "reference run: %s", e.msg);
	*def = r.mx.max_deformation_m;
	size_t cap = 64 * (size_t)r.tr.n + 32, len = 0;
	*csv = xmalloc(cap);
	len += (size_t)snprintf(*csv + len, cap - len, "t_s,decel_g\n");
	for (int i = 0; i < r.tr.n && r.tr.t[i] <= 0.1; i += 10)
		len += (size_t)snprintf(*csv + len, cap - len, "%.6f,%.9g\n", r.tr.t[i],
					-r.tr.a[i * r.tr.n_masses] / G_ACCEL);
	sim_release(&r);
	scenario_release(&sc);
	solver_free(s);
	json_decref(j);
}

static void test_known_answer(void)
{
	double def;
	char *csv, text[4096];
	struct err e;

	reference(&def, &csv);
	/* a scalar target */
	snprintf(text, sizeof(text),
		 "{\"model\": \"bl\", \"speed_kmh\": 56, "
		 "\"variables\": {\"k_L\": {\"min\": 50000, \"max\": 300000, \"start\": 100000}}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"max_deformation_m\", "
		 "\"value\": %.17g, \"tolerance\": 0.001}, "
		 "{\"quantity\": \"peak_force_N.structure\", \"value\": 1, \"weight\": 0}]}], "
		 "\"max_evaluations\": 400, \"xtol_rel\": 1e-10}", def);
	json_t *r = run_kind("calibration", text, &e, 0);
	CHECK(r != NULL, "calibration runs: %s", e.msg);
	if (r) {
		double k = json_number_value(json_object_get(json_object_get(r, "variables"), "k_L"));
		CHECK_NEAR(k, 150000, 2e-3, "k_L recovered from the deformation");
		json_t *rows = json_object_get(json_array_get(json_object_get(r, "cases"), 0),
					       "residuals");
		CHECK(json_array_size(rows) == 2, "every target reported (%zu)",
		      json_array_size(rows));
		CHECK(json_is_true(json_object_get(json_array_get(rows, 0), "within")),
		      "fitted target within its tolerance");
		CHECK(json_number_value(json_object_get(r, "objective")) <
		      json_number_value(json_object_get(r, "objective_start")),
		      "objective decreased");
		CHECK(json_object_get(r, "vehicle") == NULL, "no vehicle file for bl");
		json_decref(r);
	}

	/* a target pulse given as CSV */
	json_t *body = json_pack("{s:s, s:i, s:{s:[f,f]}, s:[{s:[{s:s, s:s}]}], s:i}",
				 "model", "bl", "speed_kmh", 56, "variables", "k_L",
				 60000.0, 250000.0, "cases", "targets", "quantity", "pulse",
				 "csv", csv, "max_evaluations", 300);
	char *bt = json_dumps(body, 0);
	r = run_kind("calibration", bt, &e, 0);
	CHECK(r != NULL, "pulse calibration runs: %s", e.msg);
	if (r) {
		double k = json_number_value(json_object_get(json_object_get(r, "variables"), "k_L"));
		CHECK_NEAR(k, 150000, 5e-3, "k_L recovered from the pulse");
		json_decref(r);
	}
	free(bt);
	json_decref(body);
	free(csv);

	/* the kamal models give back their fitted vehicle */
	r = run_kind("calibration", "{\"model\": \"kamal\", \"speed_kmh\": 35, "
		     "\"variables\": {\"F2_scale\": [0.8, 1.2]}, \"cases\": [{\"targets\": "
		     "[{\"quantity\": \"max_deformation_m\", \"value\": 0.36}]}], "
		     "\"max_evaluations\": 30}", &e, 0);
	CHECK(r != NULL, "kamal calibration runs: %s", e.msg);
	if (r) {
		json_t *v = json_object_get(r, "vehicle");
		double sc = json_number_value(json_object_get(json_object_get(
			json_object_get(v, "members"), "F2"), "scale"));
		CHECK(json_is_object(v) && sc == 1, "fitted vehicle with the scale "
		      "folded into the curve (scale %g)", sc);
		json_decref(r);
	}
}

static void test_errors(void)
{
	/* 400: the problem cannot be read as what it names; 422: a well-formed
	 * problem's own settings cannot be used (an unknown quantity, variable
	 * or algorithm: docs/architecture.md's rule, as in optimisations) */
	static const struct { const char *text, *field; int status; } bad[] = {
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [1e4, 2e5]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"nonsense\", \"value\": 1}]}]}",
		 "cases[0].targets[0].quantity", 422},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_X\": [1, 2]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"hic15\", \"value\": 1}]}]}",
		 "variables.k_X", 422},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [-5, 2e5]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"hic15\", \"value\": 1}]}]}",
		 "variables.k_L", 400},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [1e4, 2e5]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"hic15\"}]}]}",
		 "cases[0].targets[0].value", 400},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [1e4, 2e5]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"pulse\", \"csv\": \"t_s,decel_g\\nx\"}]}]}",
		 "cases[0].targets[0].csv", 400},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [1e4, 2e5]}, "
		 "\"cases\": []}", "cases", 400},
		{"{\"model\": \"bl\", \"speed_kmh\": 56, \"variables\": {\"k_L\": [1e4, 2e5]}, "
		 "\"cases\": [{\"targets\": [{\"quantity\": \"hic15\", \"value\": 1}]}], "
		 "\"algorithm\": \"magic\"}", "algorithm", 422},
	};
	const struct job_kind *k = job_kind_find("calibration");
	for (size_t i = 0; k && i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct err e;
		json_t *b = json_loads(bad[i].text, 0, NULL);
		memset(&e, 0, sizeof(e));
		json_t *c = k->validate(b, &e);
		CHECK(c == NULL && e.status == bad[i].status && strcmp(e.field, bad[i].field) == 0,
		      "bad problem %zu rejected with %d naming '%s' (got %d '%s': %s)", i,
		      bad[i].status, bad[i].field, e.status, e.field, e.msg);
		json_decref(c);
		json_decref(b);
	}
	struct err e;
	json_t *r = run_kind("calibration", "{\"model\": \"bl\", \"speed_kmh\": 56, "
			     "\"variables\": {\"k_L\": [1e4, 2e5]}, \"cases\": [{\"targets\": "
			     "[{\"quantity\": \"hic15\", \"value\": 100}]}]}", &e, 1);
	CHECK(r == NULL && e.status == 499, "a cancelled calibration stops (%d)", e.status);
	json_decref(r);
}

static void test_sensitivity(void)
{
	struct err e;
	json_t *r = run_kind("sensitivity", "{\"model\": \"kamal_iv\", \"speed_kmh\": 56, "
			     "\"vehicle_mass_kg\": 1500}", &e, 0);

	CHECK(r != NULL, "sensitivity runs: %s", e.msg);
	if (!r)
		return;
	json_t *rows = json_object_get(r, "rows");
	CHECK(json_array_size(rows) == 14, "7 steps x 2 factors (%zu rows)",
	      json_array_size(rows));
	json_t *pf = json_object_get(json_object_get(json_object_get(r, "plot"), "56"), "mu1");
	json_t *steps = json_object_get(pf, "step_pct"), *def = json_object_get(pf, "max_deformation_m");
	CHECK(json_array_size(steps) == 7 && json_array_size(def) == 7, "plot data per step");
	CHECK(json_number_value(json_array_get(steps, 0)) == -15 &&
	      json_number_value(json_array_get(steps, 6)) == 15, "steps -15 .. +15 %%");
	CHECK(json_number_value(json_array_get(def, 0)) > json_number_value(json_array_get(def, 6)),
	      "more integrated damping, less crush");
	double base = json_number_value(json_object_get(json_object_get(json_object_get(r, "base"),
					 "56"), "max_deformation_m"));
	CHECK(json_number_value(json_array_get(def, 3)) == base, "the 0 %% step is the design");
	const char *csv = json_string_value(json_object_get(r, "table_csv"));
	int lines = 0;
	for (const char *c = csv; c && *c; c++)
		lines += *c == '\n';
	CHECK(lines == 15, "CSV: header + 14 rows (%d lines)", lines);
	CHECK(csv && strncmp(csv, "speed_kmh,factor,step_pct,value,", 32) == 0, "CSV header");
	json_decref(r);

	json_t *b = json_loads("{\"model\": \"kamal\", \"speed_kmh\": 56}", 0, NULL);
	memset(&e, 0, sizeof(e));
	json_t *c = job_kind_find("sensitivity")->validate(b, &e);
	CHECK(c == NULL && strcmp(e.field, "factors") == 0,
	      "a model without design factors needs 'factors'");
	json_decref(b);
	json_decref(c);
}

int main(void)
{
	test_known_answer();
	test_errors();
	test_sensitivity();
	TEST_MAIN_END();
}
