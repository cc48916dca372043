/*
 * Fuzz target for everything that parses user input: the bounded JSON
 * parser, scenario validation, sweep specs and the job kinds' validate
 * (optimisation, calibration, sensitivity problems).  Built two ways:
 *   make fuzz   clang -fsanitize=fuzzer,address: LLVMFuzzerTestOneInput
 *   make test   tests/run_fuzz.sh links it with tests/fuzz/driver.c, which
 *               replays the corpus and a bounded number of mutations.
 * A valid input may run a (short) simulation; the contract checked is: no
 * crash, no leak, and a rejected input always carries a message.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "../../api/scenario.h"
#include "../../api/sweep.h"
#include "../../api/job.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct err e;
	struct scenario sc;
	json_t *j;

	err_clear(&e);
	j = json_parse_bounded((const char *)data, size, JSON_MAX_DEPTH, &e);
	if (!j) {
		if (!e.msg[0])
			abort();
		return 0;
	}
	err_clear(&e);
	if (scenario_from_json(j, NULL, &sc, &e) == 0) {
		char id[65];
		json_t *c = scenario_canonical(&sc);
		char *text = json_dump_exact(c, 0);
		scenario_id(&sc, id);
		/* the canonical form must parse back to the same id */
		struct scenario sc2;
		struct err e2;
		json_t *j2 = json_loads(text, 0, NULL);
		char id2[65] = "";
		if (!j2 || scenario_from_json(j2, NULL, &sc2, &e2))
			abort();
		scenario_id(&sc2, id2);
		if (strcmp(id, id2))
			abort();
		scenario_release(&sc2);
		json_decref(j2);
		free(text);
		json_decref(c);
		scenario_release(&sc);
	} else if (!e.msg[0]) {
		abort();
	} else {
		scenario_release(&sc);
	}
	struct sweep sw;
	err_clear(&e);
	if (sweep_from_json(j, 1000, &sw, &e) != 0 && !e.msg[0])
		abort();
	sweep_release(&sw);
	for (int k = 0; job_kinds[k]; k++) {
		err_clear(&e);
		json_t *c = job_kinds[k]->validate(j, &e);
		if (!c && !e.msg[0])
			abort();
		json_decref(c);
	}
	json_decref(j);
	return 0;
}
