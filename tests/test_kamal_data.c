/*
 * The kamal vehicle file and the shipped calibration (api/kamal_data.c,
 * api/calibration.c, models/data/): the embedded default file equals the
 * model's compiled defaults, a vehicle given as data runs exactly as the
 * table does (also scaled), bad vehicles are rejected naming the field.
 */
#include <string.h>
#include "test.h"
#include "test_sim.h"
#include "../api/scenario.h"
#include "../api/kamal_data.h"


static void test_default_file(struct solver *s)
{
	static const char *const ids[] = {"kamal", "kamal_iv", "kamal_eidv"};
	json_t *def = kamal_vehicle_default();
	struct err e;

	CHECK(def != NULL, "the embedded kamal.json parses");
	if (!def)
		return;
	CHECK(json_is_string(json_object_get(def, "about")),
	      "kamal.json documents what it is ('about')");
	for (int k = 0; k < 3; k++) {
		const struct model *m = model_find(ids[k]);
		double vals[MODEL_MAX_PARAMS];
		int nv = kamal_vehicle_rows(m), same = 1;
		CHECK(nv > 100, "%s has vehicle rows (%d)", ids[k], nv);
		if (kamal_vehicle_parse(def, m, vals, &e)) {
			CHECK(0, "%s: kamal.json parses: %s", ids[k], e.msg);
			continue;
		}
		for (int i = 0; i < m->n_params; i++) {
			if (vals[i] != m->params[i].def) {
				same = 0;
				fprintf(stderr, "%s: kamal.json %s = %.17g, table %.17g\n",
					ids[k], m->params[i].name, vals[i], m->params[i].def);
			}
		}
		CHECK(same, "%s: kamal.json equals the compiled defaults", ids[k]);
	}

	/* the same vehicle as data runs exactly as the table, also scaled */
	for (int scaled = 0; scaled <= 1; scaled++) {
		struct scenario a, b;
		struct sim ra, rb;
		char text[128];
		sim_init(&ra);
		sim_init(&rb);
		snprintf(text, sizeof(text), "{\"model\": \"kamal_eidv\", \"speed_kmh\": 56%s}",
			 scaled ? ", \"vehicle_mass_kg\": 1500" : "");
		if (run_scenario(text, &a, s, &ra) == 0) {
			b = a;
			b.model_data = NULL;
			b.model_data_json = NULL;
			if (kamal_vehicle_from_json(def, &b, &e) == 0) {
				CHECK(b.vehicle_mass_kg == a.vehicle_mass_kg,
				      "vehicle mass kept (%g)", b.vehicle_mass_kg);
				if (sim_run(&b, s, &rb, &e) == 0) {
					CHECK(memcmp(&ra.mx, &rb.mx, sizeof(ra.mx)) == 0,
					      "vehicle as data = table (scaled %d)", scaled);
				} else {
					CHECK(0, "vehicle run: %s", e.msg);
				}
				scenario_release(&b);
			} else {
				CHECK(0, "hook takes the default file: %s", e.msg);
			}
		}
		scenario_release(&a);
		sim_release(&ra);
		sim_release(&rb);
	}

	/* a lighter vehicle runs at its own mass unless a mass is asked for */
	{
		struct scenario a;
		struct sim r;
		json_t *v = json_deep_copy(def);
		json_t *ms = json_object_get(v, "masses_kg");
		json_object_set_new(ms, "body", json_real(1200));
		sim_init(&r);
		if (run_scenario("{\"model\": \"kamal\", \"speed_kmh\": 56}", &a, s, &r) == 0) {
			double crush0 = r.mx.max_deformation_m;
			CHECK(kamal_vehicle_from_json(v, &a, &e) == 0, "lighter vehicle: %s", e.msg);
			CHECK_NEAR(a.vehicle_mass_kg, 1200 + 340 + 154, 1e-12,
				   "a user's vehicle runs at its own mass");
			CHECK(sim_run(&a, s, &r, &e) == 0, "lighter vehicle runs");
			CHECK(r.mx.max_deformation_m < crush0, "a lighter body crushes "
			      "less (%g < %g)", r.mx.max_deformation_m, crush0);
			CHECK(json_is_object(a.model_data_json), "canonical vehicle kept");
		}
		scenario_release(&a);
		sim_release(&r);
		json_decref(v);
	}

	/* bad vehicles name the field */
	{
		static const struct { const char *path, *key, *bad, *field; } cases[] = {
			{"members.F2", "clearance_m", "\"x\"", "vehicle.members.F2.clearance_m"},
			{"members.F4", "surprise", "1", "vehicle.members.F4"},
			{"masses_kg", "body", "-5", "vehicle.masses_kg.body"},
			{"members.F2.load_curve", "force_N", "[1e5, 2e5]", "vehicle.members.F2.load_curve"},
			{"members.F1", "rearward_curve", "{\"deflection_m\": [0.1], \"force_N\": [1]}",
			 "vehicle.members.F1.rearward_curve"},
			{"members.F2", "unloading_slope_N_per_m", "1e4", "vehicle"},
		};
		for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); c++) {
			json_t *v = json_deep_copy(def), *o = v;
			char path[64], *tok, *save;
			struct scenario a;
			snprintf(path, sizeof(path), "%s", cases[c].path);
			for (tok = strtok_r(path, ".", &save); tok; tok = strtok_r(NULL, ".", &save))
				o = json_object_get(o, tok);
			json_object_set_new(o, cases[c].key, json_loads(cases[c].bad,
						JSON_DECODE_ANY, NULL));
			scenario_init(&a);
			a.model = model_find("kamal");
			a.vehicle_mass_kg = model_own_mass(a.model);
			memset(&e, 0, sizeof(e));
			int rc = kamal_vehicle_from_json(v, &a, &e);
			CHECK(rc == -1 && e.status == 400 && strcmp(e.field, cases[c].field) == 0,
			      "bad vehicle %zu rejected naming '%s' (got '%s': %s)", c,
			      cases[c].field, e.field, e.msg);
			scenario_release(&a);
			json_decref(v);
		}
		struct scenario a;
		scenario_init(&a);
		a.model = model_find("bl");
		CHECK(kamal_vehicle_from_json(def, &a, &e) == -1 && e.status == 400,
		      "a vehicle on a model that takes none is an error");
	}
	json_decref(def);
}

int main(void)
{
	struct solver *s = solver_new();

	test_default_file(s);
	solver_free(s);
	TEST_MAIN_END();
}
