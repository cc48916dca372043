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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../api/report.h"
#include "../api/scenario.h"
#include "../api/test_json.h"
#include "../signal/select.h"
#include "../signal/units.h"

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

/* The run's rating against test a->test: the evaluated side is the run
 * sc, r made here, as a result.  0, or -1 with e. */
static int rate_run(const struct report_args *a, const struct scenario *sc, const struct sim *r,
		    struct cli_rating *cr, struct err *e)
{
	struct sig_test t[2];
	int signal[2] = {0, 0}, rc = -1;
	struct scenario s = *sc;
	json_t *doc;

	sig_test_init(&t[0]);
	sig_test_init(&t[1]);
	s.pulse = 1;   /* the result with its pulse: no second run */
	doc = result_encode(&s, r);
	if ((a->sel && select_check(a->sel, "--channel", e)) ||
	    cli_load_side(a->test, &t[0], &signal[0], e) || cli_result_side(doc, &t[1], e))
		goto out;
	rc = cli_rate_sides(t, signal, a->sel, a->cfc, cr, e);
out:
	json_decref(doc);
	sig_test_release(&t[0]);
	sig_test_release(&t[1]);
	return rc;
}

/* How the rating's signals are drawn: an acceleration in g, and a
 * reference whose largest excursion is negative (a vehicle's X
 * acceleration) with its sign reversed, as a deceleration. */
static void plot_units(const struct cli_rating *cr, struct report_correlation *c,
		       char *ylabel, size_t size)
{
	int g = !strcmp(cr->unit, "m/s^2");
	double cmax = 0, peak = 0;

	for (int i = 0; i < cr->n; i++)
		if (fabs(cr->grid[i]) > cmax)
			cmax = fabs(cr->grid[i]), peak = cr->grid[i];
	c->to_plot = (peak < 0 ? -1 : 1) / (g ? UNITS_G : 1);
	if (g)
		snprintf(ylabel, size, "%s (g)", peak < 0 ? "deceleration" : "acceleration");
	else
		snprintf(ylabel, size, "%s", cr->unit);
	c->ylabel = ylabel;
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
	struct cli_rating cr = {0};
	char *html = NULL, ylabel[64];
	size_t len;
	int rc, ok = 0;

	if ((rc = parse_args(argc, argv, &a)))
		return rc;
	err_clear(&e);
	scenario_init(&sc);
	sim_init(&r);
	if (run_result(a.result, &sc, &s, &r, &e) || (a.test && rate_run(&a, &sc, &r, &cr, &e)))
		goto out;
	struct report_correlation corr = {
		.test = a.test, .ref_channel = cr.ref_code, .eval_channel = cr.eval_code,
		.cfc = a.cfc, .corridor = cr.r.corridor, .phase = cr.r.phase,
		.magnitude = cr.r.magnitude, .slope = cr.r.slope, .overall = cr.r.overall,
		.shift_s = cr.r.shift_s, .grade = cr.r.grade, .t0_s = cr.t0_s,
		.dt_s = ISO18571_DT_S, .n = cr.n, .ref = cr.grid,
		.eval = cr.grid ? cr.grid + cr.n : NULL};
	if (a.test)
		plot_units(&cr, &corr, ylabel, sizeof ylabel);
	html = report_page_corr(&sc, &r, a.test ? &corr : NULL, &len);
	fwrite(html, 1, len, stdout);
	ok = 1;
out:
	rc = !ok ? cli_fail(&e) : fflush(stdout) ? EXIT_FAIL : EXIT_OK;
	free(html);
	free(cr.grid);
	sim_release(&r);
	solver_free(s);
	scenario_release(&sc);
	return rc;
}
