/*
 * This file contains `crashpulse report RESULT`: the HTML report of a
 * result (api/report.h) on stdout.  RESULT is a result JSON file (or -
 * for stdin) as `crashpulse run` or GET /api/v1/simulations/{id} give
 * it.  The page is drawn from the run itself: the result's canonical
 * scenario is run again (the same scenario, the same run), so a result
 * with or without its pulse gives the same page.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../api/report.h"
#include "../api/scenario.h"

int cmd_report(int argc, char **argv)
{
	struct err e;
	json_t *result = NULL, *scj;
	struct scenario sc;
	struct solver *s = NULL;
	struct sim r;
	char *html = NULL, id[65];
	size_t len;
	int rc, ok = 0;

	err_clear(&e);
	scenario_init(&sc);
	sim_init(&r);
	if (argc != 2 || (argv[1][0] == '-' && argv[1][1])) {
		fprintf(stderr, "usage: crashpulse report RESULT > report.html  "
			"(RESULT: a result JSON file, or - for stdin)\n");
		return EXIT_BAD_INPUT;
	}
	if (!(result = cli_read_json(argv[1], &e)))
		goto out;
	if (!json_is_object(result) || !json_is_object(json_object_get(result, "metrics"))) {
		err_field(&e, ERR_BAD_INPUT, "metrics", "'%s' is not a result (no 'metrics' object)",
			  argv[1]);
		goto out;
	}
	if (!json_is_object(scj = json_object_get(result, "scenario"))) {
		err_field(&e, ERR_BAD_INPUT, "scenario", "the result has no 'scenario' object");
		goto out;
	}
	if (scenario_from_json(scj, NULL, &sc, &e) < 0)
		goto out;
	if (!(s = solver_new())) {
		err_set(&e, ERR_INTERNAL, "cannot create the solver");
		goto out;
	}
	if (sim_run(&sc, s, &r, &e) < 0)
		goto out;
	scenario_id(&sc, id);
	const char *fid = json_string_value(json_object_get(result, "id"));
	if (fid && strcmp(fid, id))
		fprintf(stderr, "crashpulse: note: '%s' names result %.12s..., its scenario "
			"has the id %.12s... here: the page shows the run made here\n",
			argv[1], fid, id);
	html = report_page(&sc, &r, &len);
	fwrite(html, 1, len, stdout);
	ok = 1;
out:
	rc = !ok ? cli_fail(&e) : fflush(stdout) ? EXIT_FAIL : EXIT_OK;
	free(html);
	sim_release(&r);
	solver_free(s);
	scenario_release(&sc);
	json_decref(result);
	return rc;
}
