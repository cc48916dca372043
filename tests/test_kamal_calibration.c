/*
 * The shipped kamal calibration: the default curves reproduce every
 * published response they were fitted to within the tolerance stated
 * next to it in models/data/kamal_calibration.json (the committed
 * calibration problem; run from the repository root, as tests/run.sh
 * does).
 */
#include <string.h>
#include "test.h"
#include "test_sim.h"
#include "../api/scenario.h"
#include "../api/calibration.h"


/* The shipped curves against every target with a tolerance in the
 * committed calibration problem (the tolerance is written there, next to
 * the published value). */
static void test_calibration(struct solver *s)
{
	json_error_t je;
	json_t *p = json_load_file("models/data/kamal_calibration.json", 0, &je);
	int checked = 0;

	CHECK(p != NULL, "models/data/kamal_calibration.json loads (run from the "
	      "repository root): %s", p ? "" : je.text);
	if (!p)
		return;
	json_t *cases = json_object_get(p, "cases");
	for (size_t c = 0; c < json_array_size(cases); c++) {
		json_t *co = json_array_get(cases, c);
		double v = json_number_value(json_object_get(co, "speed_kmh"));
		struct scenario sc;
		struct sim r;
		char text[96];
		sim_init(&r);
		snprintf(text, sizeof(text), "{\"model\": \"kamal\", \"speed_kmh\": %g}", v);
		if (run_scenario(text, &sc, s, &r) == 0) {
			json_t *tg = json_object_get(co, "targets");
			for (size_t k = 0; k < json_array_size(tg); k++) {
				json_t *t = json_array_get(tg, k);
				const char *q = json_string_value(json_object_get(t, "quantity"));
				json_t *tol = json_object_get(t, "tolerance");
				double want = json_number_value(json_object_get(t, "value"));
				json_t *js = json_object_get(t, "scale");
				double scale = js ? json_number_value(js) : want != 0 ? fabs(want) : 1;
				double got;
				if (!tol || !q)
					continue;
				CHECK(calib_quantity(&r, q, &got) == 0, "quantity %s", q);
				double dev = fabs(got - want) / scale;
				printf("kamal %2.0f km/h %-28s published %10.5g  model %10.5g  "
				       "off %+10.4g  tolerance +-%.4g\n", v, q, want, got,
				       got - want, json_number_value(tol) * scale);
				CHECK(dev <= json_number_value(tol), "kamal %g km/h %s: model %g, "
				      "published %g, off %.3g of scale %g (tolerance %g)", v, q,
				      got, want, dev, scale, json_number_value(tol));
				checked++;
			}
		}
		scenario_release(&sc);
		sim_release(&r);
	}
	CHECK(checked >= 20, "calibration targets checked (%d)", checked);
	json_decref(p);
}

int main(void)
{
	struct solver *s = solver_new();

	test_calibration(s);
	solver_free(s);
	TEST_MAIN_END();
}
