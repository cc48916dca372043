/*
 * This file contains `crashpulse run` and `crashpulse models`.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../api/scenario.h"

int cmd_run(int argc, char **argv)
{
	const char *path = NULL;
	int csv = 0, pretty = 0, rc = EXIT_FAIL;
	struct err e;
	struct scenario sc;
	struct sim r;
	struct solver *s = NULL;
	json_t *j = NULL;

	err_clear(&e);
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--csv"))
			csv = 1;
		else if (!strcmp(argv[i], "--pretty"))
			pretty = 1;
		else if (!path && (argv[i][0] != '-' || !strcmp(argv[i], "-")))
			path = argv[i];
		else {
			fprintf(stderr, "crashpulse: error: run: unknown option '%s'\n"
				"usage: crashpulse run SCENARIO [--csv] [--pretty]\n", argv[i]);
			return EXIT_BAD_INPUT;
		}
	}
	if (!path) {
		fprintf(stderr, "usage: crashpulse run SCENARIO [--csv] [--pretty]  "
			"(SCENARIO: a file, or - for stdin)\n");
		return EXIT_BAD_INPUT;
	}
	j = cli_read_json(path, &e);
	if (!j)
		return cli_fail(&e);
	/* a result, or a best / front point of an optimisation, carries its
	 * canonical scenario: run that */
	json_t *inner = json_object_get(j, "scenario");
	if (json_is_object(inner)) {
		json_incref(inner);
		json_decref(j);
		j = inner;
	}
	if (scenario_from_json(j, NULL, &sc, &e)) {
		json_decref(j);
		scenario_release(&sc);
		return cli_fail(&e);
	}
	json_decref(j);
	if (csv)
		sc.pulse = 1;
	s = solver_new();
	sim_init(&r);
	if (!s) {
		err_set(&e, ERR_INTERNAL, "cannot create the solver");
		rc = cli_fail(&e);
	} else if (sim_run(&sc, s, &r, &e)) {
		rc = cli_fail(&e);
	} else {
		cli_warn_validity(&r.val);
		if (csv) {
			char *t = pulse_csv(&r);
			fputs(t, stdout);
			free(t);
		} else {
			json_t *res = result_encode(&sc, &r);
			cli_print_json(res, pretty);
			json_decref(res);
		}
		rc = EXIT_OK;
	}
	sim_release(&r);
	solver_free(s);
	scenario_release(&sc);
	if (fflush(stdout) != 0 && rc == EXIT_OK)
		rc = EXIT_FAIL;
	return rc;
}

int cmd_models(int argc, char **argv)
{
	int pretty = argc > 1 && !strcmp(argv[1], "--pretty");
	json_t *m = models_encode();
	cli_print_json(m, pretty);
	json_decref(m);
	return EXIT_OK;
}
