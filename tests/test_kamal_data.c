/*
 * The kamal vehicle file and the shipped calibration (models/kamal_vehicle.h
 * the table, api/kamal_data.c its codec, api/calibration.c, models/data/):
 * the table names the parameter rows it says, the embedded default file
 * equals the model's compiled defaults, a vehicle given as data runs
 * exactly as the table does (also scaled), a scenario's vehicle is copied
 * as bytes with the same id, bad vehicles are rejected naming the field.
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

/* The one member table names the rows it claims: member j's fields are
 * the parameters ID_clearance_m, ID_S, ID_scale, its curves' point
 * counts ID_n (and IDr_n for a mount); every kamal model declares its
 * data as n_params doubles and then one lateral share per member. */
static void test_table(void)
{
	static const char *const ids[] = {"kamal", "kamal_iv", "kamal_eidv"};
	static const char *const suffix[KAMAL_NMEMBER_FIELDS] = {"clearance_m", "S", "scale"};
	const struct kamal_vehicle_format *f = &kamal_vehicle_format;

	for (int k = 0; k < 3; k++) {
		const struct model *m = model_find(ids[k]);
		char name[32];
		int ok = 1;
		CHECK(m->data_size == sizeof(double) * (size_t)(m->n_params + KAMAL_NMEM) &&
		      KAMAL_DATA_DOUBLES(m) == m->n_params + KAMAL_NMEM,
		      "%s declares its data as %d + %d doubles (%zu bytes)", ids[k],
		      m->n_params, KAMAL_NMEM, m->data_size);
		CHECK(kamal_vehicle_rows(m) == f->n_rows &&
		      model_param_index(m, "m_o") == f->n_rows,
		      "%s: the vehicle rows end where the occupant's begin", ids[k]);
		for (int i = 0; i < KAMAL_NMASS; i++)
			ok &= !strcmp(m->params[f->masses[i].row].unit, "kg");
		ok &= model_param_index(m, "dlf_pct_per_kmh") == f->dlf.row;
		for (int j = 0; j < KAMAL_NMEM; j++) {
			const struct kamal_member *mb = &f->members[j];
			for (int i = 0; i < KAMAL_NMEMBER_FIELDS; i++) {
				snprintf(name, sizeof(name), "%s_%s", mb->id, suffix[i]);
				ok &= model_param_index(m, name) == mb->row + f->member_fields[i].row;
			}
			snprintf(name, sizeof(name), "%s_n", mb->id);
			ok &= model_param_index(m, name) == mb->load.row;
			snprintf(name, sizeof(name), "%s_f%d", mb->id, KAMAL_NPT);
			ok &= model_param_index(m, name) == mb->load.row + 2 * KAMAL_NPT;
			snprintf(name, sizeof(name), "%sr_n", mb->id);
			ok &= model_param_index(m, name) == (mb->rearward.key ? mb->rearward.row : -1);
		}
		CHECK(ok, "%s: the member table names its parameter rows", ids[k]);
	}
	CHECK(kamal_vehicle_rows(model_find("bl")) == 0 && model_find("bl")->data_size == 0,
	      "a model without a vehicle has no vehicle rows and no data");
}

/* scenario_copy: the vehicle as bytes, its canonical JSON beside it,
 * the same id and the same run. */
static void test_copy(struct solver *s)
{
	struct scenario a, b;
	struct sim ra, rb;
	struct err e;
	json_t *def = kamal_vehicle_default();
	char ia[65], ib[65];

	sim_init(&ra);
	sim_init(&rb);
	scenario_init(&b);
	if (run_scenario("{\"model\": \"kamal_iv\", \"speed_kmh\": 50}", &a, s, &ra) ||
	    kamal_vehicle_from_json(def, &a, &e)) {
		CHECK(0, "a kamal_iv scenario with a vehicle");
		goto out;
	}
	CHECK(scenario_copy(&b, &a, &e) == 0, "scenario_copy: %s", e.msg);
	CHECK(b.model_data && b.model_data != a.model_data &&
	      memcmp(b.model_data, a.model_data, a.model->data_size) == 0,
	      "the vehicle is copied as bytes");
	CHECK(b.model_data_json && b.model_data_json != a.model_data_json &&
	      json_equal(b.model_data_json, a.model_data_json), "its canonical JSON beside it");
	scenario_id(&a, ia);
	scenario_id(&b, ib);
	CHECK(strcmp(ia, ib) == 0, "the copy has the same id");
	CHECK(sim_run(&a, s, &ra, &e) == 0 && sim_run(&b, s, &rb, &e) == 0 &&
	      memcmp(&ra.mx, &rb.mx, sizeof(ra.mx)) == 0, "and runs the same");
out:
	scenario_release(&a);
	scenario_release(&b);
	sim_release(&ra);
	sim_release(&rb);
	json_decref(def);
}

int main(void)
{
	struct solver *s = solver_new();

	test_table();
	test_copy(s);
	test_default_file(s);
	solver_free(s);
	TEST_MAIN_END();
}
