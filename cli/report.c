/*
 * This file contains `crashpulse report RESULT [--test TEST [--channel
 * SEL] [--cfc N]]`: the HTML report of a result (api/report.h) on stdout.
 * RESULT is a result JSON file (or - for stdin) as `crashpulse run` or
 * GET /api/v1/simulations/{id} give it.  The page is drawn from the run
 * itself: the result's canonical scenario is run again (the same
 * scenario, the same run), so a result with or without its pulse gives
 * the same page.  With --test the page adds the run's ISO/TS 18571
 * rating against the test (SPEC 13), channels chosen and filtered as
 * `crashpulse correlate TEST RESULT` chooses them (cli/correlate.c).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../api/report.h"
#include "../api/scenario.h"
#include "../signal/select.h"

static const char usage[] = "usage: crashpulse report RESULT [--test TEST [--channel SEL] "
	"[--cfc N]] > report.html  (RESULT: a result JSON file, or - for stdin)\n";

struct report_args {
	const char *result, *test, *sel;
	int cfc;
};

/* 0, or an exit code after saying why. */
static int parse_args(int argc, char **argv, struct report_args *a)
{
	memset(a, 0, sizeof(*a));
	for (int i = 1; i < argc; i++) {
		const char *s = argv[i];
		int opt = !strcmp(s, "--test") || !strcmp(s, "--channel") || !strcmp(s, "--cfc");
		if (opt && i + 1 >= argc) {
			fprintf(stderr, "crashpulse: error: report: missing value for '%s'\n%s", s, usage);
			return EXIT_BAD_INPUT;
		}
		if (!strcmp(s, "--test")) {
			a->test = argv[++i];
		} else if (!strcmp(s, "--channel")) {
			a->sel = argv[++i];
		} else if (!strcmp(s, "--cfc")) {
			if (cli_parse_cfc(argv[++i], &a->cfc))
				return EXIT_BAD_INPUT;
		} else if (!a->result && (s[0] != '-' || !s[1])) {
			a->result = s;
		} else {
			fprintf(stderr, "crashpulse: error: report: unknown option '%s'\n%s", s, usage);
			return EXIT_BAD_INPUT;
		}
	}
	if (!a->result || ((a->sel || a->cfc) && !a->test)) {
		fprintf(stderr, "crashpulse: error: report: %s\n%s", !a->result ? "needs RESULT" :
			"--channel and --cfc choose the test's channel: give --test", usage);
		return EXIT_BAD_INPUT;
	}
	return 0;
}

/* The page of sc's run r, rated against a->test when given.  NULL with
 * e. */
static char *page(const struct report_args *a, const struct scenario *sc, const struct sim *r,
		  size_t *len, struct err *e)
{
	struct sig_test t;
	int signal = 0;
	char *html = NULL;

	if (!a->test)
		return report_page(sc, r, len);
	sig_test_init(&t);
	if ((!a->sel || !select_check(a->sel, "--channel", e)) &&
	    !cli_load_side(a->test, &t, &signal, e)) {
		struct report_rating rt = {.test = a->test, .ref = &t, .ref_signal = signal,
					   .sel = a->sel, .field = "--channel", .cfc = a->cfc};
		html = report_page_rated(sc, r, &rt, len, e);
	}
	sig_test_release(&t);
	return html;
}

/* The result's scenario into sc, run into r.  0, or -1 with e. */
static int run_result(const char *path, struct scenario *sc, struct solver **s,
		      struct sim *r, struct err *e)
{
	json_t *result = cli_read_json(path, e), *scj;
	char id[65];
	int rc = -1;

	if (!result)
		return -1;
	if (!json_is_object(result) || !json_is_object(json_object_get(result, "metrics"))) {
		err_field(e, ERR_BAD_INPUT, "metrics", "'%s' is not a result (no 'metrics' object)",
			  path);
		goto out;
	}
	if (!json_is_object(scj = json_object_get(result, "scenario"))) {
		err_field(e, ERR_BAD_INPUT, "scenario", "the result has no 'scenario' object");
		goto out;
	}
	if (scenario_from_json(scj, NULL, sc, e) < 0)
		goto out;
	if (!(*s = solver_new())) {
		err_set(e, ERR_INTERNAL, "cannot create the solver");
		goto out;
	}
	if (sim_run(sc, *s, r, e) < 0)
		goto out;
	scenario_id(sc, id);
	const char *fid = json_string_value(json_object_get(result, "id"));
	if (fid && strcmp(fid, id))
		fprintf(stderr, "crashpulse: note: '%s' names result %.12s..., its scenario "
			"has the id %.12s... here: the page shows the run made here\n",
			path, fid, id);
	rc = 0;
out:
	json_decref(result);
	return rc;
}

int cmd_report(int argc, char **argv)
{
	struct report_args a;
	struct err e;
	struct scenario sc;
	struct solver *s = NULL;
	struct sim r;
	char *html = NULL;
	size_t len;
	int rc;

	if ((rc = parse_args(argc, argv, &a)))
		return rc;
	err_clear(&e);
	scenario_init(&sc);
	sim_init(&r);
	if (run_result(a.result, &sc, &s, &r, &e) == 0 && (html = page(&a, &sc, &r, &len, &e)))
		fwrite(html, 1, len, stdout);
	rc = !html ? cli_fail(&e) : fflush(stdout) ? EXIT_FAIL : EXIT_OK;
	free(html);
	sim_release(&r);
	solver_free(s);
	scenario_release(&sc);
	return rc;
}
