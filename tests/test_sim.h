/*
 * test_sim.h - run a scenario given as JSON text, for the test programs
 * (include after test.h).  Records a failed CHECK when it does not parse
 * or run; 0 ok, -1 failure.
 */
#ifndef CRASHPULSE_TEST_SIM_H
#define CRASHPULSE_TEST_SIM_H

#include "../api/scenario.h"

static int run_scenario(const char *text, struct scenario *sc, struct solver *s,
			struct sim *r)
{
	struct err e;
	json_t *j = json_loads(text, 0, NULL);

	if (!j || scenario_from_json(j, NULL, sc, &e)) {
		CHECK(0, "scenario parses: %s", text);
		json_decref(j);
		return -1;
	}
	json_decref(j);
	if (sim_run(sc, s, r, &e)) {
		CHECK(0, "runs: %s", e.msg);
		return -1;
	}
	return 0;
}

#endif
