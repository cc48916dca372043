/*
 * This file contains `crashpulse correlate REFERENCE EVALUATED [--channel
 * SEL] [--cfc N]` (SPEC 13): one channel of EVALUATED rated against one
 * channel of REFERENCE by ISO/TS 18571 (signal/iso18571.h).
 *
 * Each side is a test (ISO-MME folder, .mme, a CSV test), a simulation
 * result (.json: `crashpulse run` output, its pulse run first when it
 * has none; api/test_json.h names its channels), or a two-column CSV
 * time_s,value (one signal; its values in the unit its header gives as
 * value[unit], else in the reference channel's unit).
 * The channels are chosen, filtered (--cfc N, none by default) and put
 * on one grid as signal/rate.h says (the reference channel: --channel
 * SEL, else the test's vehicle channel, else the only one).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "cli.h"
#include "../api/scenario.h"
#include "../api/test_json.h"
#include "../signal/csvtest.h"
#include "../signal/j211.h"
#include "../signal/rate.h"
#include "../signal/select.h"

static const char usage[] =
	"correlate REFERENCE EVALUATED [--channel SEL] [--cfc N] [--pretty]";

static int ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), m = strlen(suffix);
	return n >= m && !strcasecmp(s + n - m, suffix);
}

/* The result with its pulse: doc itself, or a run of its scenario. */
static json_t *with_pulse(json_t *doc, struct err *e)
{
	json_t *s = json_is_object(json_object_get(doc, "scenario")) ?
		    json_object_get(doc, "scenario") : doc;
	struct scenario sc;
	struct solver *sv;
	struct sim r;
	json_t *res = NULL;

	if (json_is_object(json_object_get(doc, "pulse")))
		return json_incref(doc);
	if (scenario_from_json(s, NULL, &sc, e))
		return NULL;
	sc.pulse = 1;
	sv = solver_new();
	sim_init(&r);
	if (sim_run(&sc, sv, &r, e) == 0)
		res = result_encode(&sc, &r);
	sim_release(&r);
	solver_free(sv);
	scenario_release(&sc);
	return res;
}

int cli_result_side(json_t *doc, struct sig_test *t, struct err *e)
{
	json_t *res = with_pulse(doc, e);
	int rc = res ? test_from_result(res, t, e) : -1;

	json_decref(res);
	return rc;
}

int cli_load_side(const char *path, struct sig_test *t, int *signal, struct err *e)
{
	*signal = 0;
	if (ends_with(path, ".json")) {
		json_t *doc = cli_read_json(path, e);
		int rc = doc ? cli_result_side(doc, t, e) : -1;
		json_decref(doc);
		return rc;
	}
	if (ends_with(path, ".csv")) {
		size_t len;
		char *buf = cli_read_input(path, &len, e);
		struct err e2;
		int rc;
		if (!buf)
			return -1;
		/* a test's CSV names its columns by code; a signal has two */
		rc = csvtest_parse(buf, len, path, t, &e2);
		if (rc) {
			rc = csvtest_parse_signal(buf, len, path, t, e);
			*signal = !rc;
			if (rc && strstr(e->msg, "a signal has two columns"))
				*e = e2;  /* not a signal: the test's own error */
		}
		free(buf);
		return rc;
	}
	return sig_test_open(path, t, e);
}

int cli_rate_sides(struct sig_test *t, const int signal[2], const char *sel, int cfc,
		   struct sig_rating *out, struct err *e)
{
	return sig_rate_tests(t, signal, sel, "--channel", cfc, out, e);
}

int cli_parse_cfc(const char *arg, int *cfc)
{
	char *end;
	double v = strtod(arg, &end);

	if (!*arg || *end || v != floor(v) || !(v >= 0 && v <= 1e6) || !j211_valid_cfc((int)v)) {
		fprintf(stderr, "crashpulse: error: unknown CFC '%s': '--cfc' must be 60, 180, 600 or 1000\n",
			arg);
		return -1;
	}
	*cfc = (int)v;
	return 0;
}

struct corr_args {
	const char *paths[2], *sel;
	int cfc, pretty;
};

/* The command line into a; 0, or an exit code after saying why. */
static int parse_args(int argc, char **argv, struct corr_args *a)
{
	int np = 0;

	memset(a, 0, sizeof(*a));
	for (int i = 1; i < argc; i++) {
		const char *s = argv[i];
		if ((!strcmp(s, "--channel") || !strcmp(s, "--cfc")) && i + 1 >= argc) {
			fprintf(stderr, "crashpulse: error: correlate: missing value for '%s'\nusage: crashpulse %s\n",
				s, usage);
			return EXIT_BAD_INPUT;
		}
		if (!strcmp(s, "--channel")) {
			a->sel = argv[++i];
		} else if (!strcmp(s, "--cfc")) {
			if (cli_parse_cfc(argv[++i], &a->cfc))
				return EXIT_BAD_INPUT;
		} else if (!strcmp(s, "--pretty")) {
			a->pretty = 1;
		} else if (np < 2 && s[0] != '-') {
			a->paths[np++] = s;
		} else {
			fprintf(stderr, "crashpulse: error: correlate: unknown option '%s'\nusage: crashpulse %s\n",
				s, usage);
			return EXIT_BAD_INPUT;
		}
	}
	if (np != 2) {
		fprintf(stderr, "crashpulse: error: correlate: needs REFERENCE and EVALUATED\nusage: crashpulse %s\n",
			usage);
		return EXIT_BAD_INPUT;
	}
	return 0;
}

int cmd_correlate(int argc, char **argv)
{
	struct corr_args a;
	struct sig_test t[2];
	struct sig_rating cr = {0};
	struct err e;
	int signal[2] = {0, 0}, rc;

	if ((rc = parse_args(argc, argv, &a)))
		return rc;
	err_clear(&e);
	sig_test_init(&t[0]);
	sig_test_init(&t[1]);
	if ((a.sel && select_check(a.sel, "--channel", &e)) ||
	    cli_load_side(a.paths[0], &t[0], &signal[0], &e) ||
	    cli_load_side(a.paths[1], &t[1], &signal[1], &e) ||
	    cli_rate_sides(t, signal, a.sel, a.cfc, &cr, &e)) {
		rc = cli_fail(&e);
	} else {
		const struct iso18571 *r = &cr.r;
		json_t *o = json_pack("{s:f, s:f, s:f, s:f, s:f, s:s, s:s, s:s, s:f, s:i}",
				      "corridor", r->corridor, "phase", r->phase, "magnitude",
				      r->magnitude, "slope", r->slope, "overall", r->overall,
				      "grade", r->grade, "reference_channel", cr.ref_code,
				      "evaluated_channel", cr.eval_code, "phase_shift_s", r->shift_s,
				      "samples", r->n);
		cli_print_json(o, a.pretty);
		json_decref(o);
		rc = EXIT_OK;
	}
	free(cr.grid);
	sig_test_release(&t[0]);
	sig_test_release(&t[1]);
	if (fflush(stdout) != 0 && rc == EXIT_OK)
		rc = EXIT_FAIL;
	return rc;
}
