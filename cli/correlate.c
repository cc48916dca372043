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
 * The reference channel: --channel SEL, else the test's vehicle channel
 * (select_vehicle), else the only one.  The evaluated channel: the one
 * of the same code, else (a vehicle acceleration or a signal) the
 * evaluated side's vehicle channel, else the only one.  Both are compared in SI over the
 * time they share (time zero: impact), each filtered by --cfc N when
 * given (none by default).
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
#include "../signal/iso18571.h"
#include "../signal/j211.h"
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

static int pick_reference(const struct sig_test *t, const char *sel, struct err *e)
{
	int i;

	if (sel)
		return select_one(t, sel, "--channel", e);
	if (t->n_ch == 1)
		return 0;
	if ((i = select_vehicle(t)) >= 0)
		return i;
	return err_set(e, ERR_BAD_INPUT, "the reference has %d channels and no vehicle "
		       "acceleration: give --channel", t->n_ch);
}

static int is_vehicle_accel(const char *code)
{
	static const char *const loc[] = {"VEHC", "SEAT", "SILL", "BPIL", "TUNL", "FLOR", NULL};
	for (int k = 0; loc[k]; k++)
		if (!strncmp(code + 2, loc[k], 4) && !strncmp(code + 12, "AC", 2) && code[14] == 'X')
			return 1;
	return 0;
}

static int pick_evaluated(const struct sig_test *t, const struct sig_channel *ref,
			  const char *sel, struct err *e)
{
	int i;

	if (sel)
		return select_one(t, sel, "--channel", e);
	if (t->n_ch == 1)
		return 0;
	for (i = 0; i < t->n_ch; i++)
		if (!strcmp(t->ch[i].code, ref->code))
			return i;
	if ((is_vehicle_accel(ref->code) || !strcmp(ref->code, CSVTEST_SIGNAL_CODE)) &&
	    (i = select_vehicle(t)) >= 0)
		return i;
	return err_set(e, ERR_BAD_INPUT, "the evaluated side has no channel %s (and %d others)",
		       ref->code, t->n_ch);
}

/* The channel's values in SI, filtered by cfc (0: none), malloc'd. */
static double *prepared(const struct sig_channel *c, int cfc, struct err *e)
{
	double *y = xmalloc(sizeof(double) * (size_t)c->n);

	memcpy(y, c->values, sizeof(double) * (size_t)c->n);
	if (cfc && j211_filter(cfc, c->dt_s, y, c->n, y, e)) {
		free(y);
		return NULL;
	}
	return y;
}

/* A signal without its unit is in the other side's unit; then both must
 * be the same quantity.  0, or -1 with e. */
static int same_unit(struct sig_channel *c[2], const int signal[2], struct err *e)
{
	for (int k = 0; k < 2; k++)
		if (signal[k] && !c[k]->raw_unit[0]) {
			const struct sig_channel *o = c[1 - k];
			for (int i = 0; i < c[k]->n; i++)
				c[k]->values[i] *= o->scale;
			snprintf(c[k]->unit, sizeof(c[k]->unit), "%s", o->unit);
		}
	if (strcmp(c[0]->unit, c[1]->unit))
		return err_set(e, ERR_BAD_INPUT, "%s is in '%s', %s in '%s': not the same quantity",
			       c[0]->code, c[0]->raw_unit, c[1]->code, c[1]->raw_unit);
	return 0;
}

/* The two channels filtered and put on the common grid, and rated. */
static int rate_channels(const struct sig_channel *const c[2], int cfc, struct cli_rating *out,
			 struct err *e)
{
	double *y[2] = {NULL, NULL};
	int rc = -1;

	for (int k = 0; k < 2; k++)
		if (!(y[k] = prepared(c[k], cfc, e)))
			goto out;
	struct iso18571_signal s0 = {y[0], c[0]->n, c[0]->t0_s, c[0]->dt_s};
	struct iso18571_signal s1 = {y[1], c[1]->n, c[1]->t0_s, c[1]->dt_s};
	if (!(out->grid = iso18571_common(&s0, &s1, &out->t0_s, &out->n, e)))
		goto out;
	rc = iso18571_rate_grid(out->grid, out->grid + out->n, out->n, &out->r, e);
	out->r.shift_s *= ISO18571_DT_S;
out:
	free(y[0]);
	free(y[1]);
	return rc;
}

int cli_rate_sides(struct sig_test *t, const int signal[2], const char *sel, int cfc,
		   struct cli_rating *out, struct err *e)
{
	int idx[2];

	memset(out, 0, sizeof(*out));
	if ((idx[0] = pick_reference(&t[0], signal[0] ? NULL : sel, e)) < 0 ||
	    (idx[1] = pick_evaluated(&t[1], &t[0].ch[idx[0]],
				      signal[0] && !signal[1] ? sel : NULL, e)) < 0)
		return -1;
	struct sig_channel *c[2] = {&t[0].ch[idx[0]], &t[1].ch[idx[1]]};
	if (same_unit(c, signal, e))
		return -1;
	snprintf(out->ref_code, sizeof out->ref_code, "%s", c[0]->code);
	snprintf(out->eval_code, sizeof out->eval_code, "%s", c[1]->code);
	snprintf(out->unit, sizeof out->unit, "%s", c[0]->unit);
	if (rate_channels((const struct sig_channel *const *)c, cfc, out, e)) {
		free(out->grid);
		out->grid = NULL;
		return -1;
	}
	return 0;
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
	struct cli_rating cr = {0};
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
