/*
 * This file contains `crashpulse analyze` and `crashpulse filter`: a
 * measured test (ISO-MME folder, .mme file, CSV file or - for CSV on
 * stdin) read by signal/, its figures or one filtered channel printed as
 * JSON (or CSV).  SPEC 9 fixes the fields.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../common/csv.h"
#include "../signal/sig.h"
#include "../signal/csvtest.h"
#include "../signal/figures.h"
#include "../signal/j211.h"
#include "../signal/select.h"
#include "../signal/units.h"
#include "../api/test_json.h"

struct sig_opts {
	const char *test, *vehicle, *head, *channel, *unit;
	double speed_kmh;  /* NAN: from the test header */
	int cfc, csv, pretty;
};

static int bad_usage(const char *cmd, const char *msg, const char *arg, const char *usage)
{
	fprintf(stderr, "crashpulse: error: %s: %s '%s'\nusage: crashpulse %s\n", cmd, msg, arg,
		usage);
	return -1;
}

static int parse_number(const char *opt, const char *arg, double lo, double hi, double *out)
{
	char *end;
	double v = strtod(arg, &end);

	if (!*arg || *end || !(v >= lo && v <= hi)) {
		fprintf(stderr, "crashpulse: error: '%s' must be a number in [%g, %g], got '%s'\n",
			opt, lo, hi, arg);
		return -1;
	}
	*out = v;
	return 0;
}

/* The value options both commands take; the rest are flags. */
static int parse_opts(const char *cmd, const char *usage, int argc, char **argv,
		      struct sig_opts *o)
{
	double cfc;

	memset(o, 0, sizeof(*o));
	o->speed_kmh = NAN;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int takes = !strcmp(a, "--vehicle") || !strcmp(a, "--head") ||
			    !strcmp(a, "--speed-kmh") || !strcmp(a, "--channel") ||
			    !strcmp(a, "--cfc") || !strcmp(a, "--unit");
		if (takes && !v)
			return bad_usage(cmd, "missing value for", a, usage);
		if (!strcmp(a, "--vehicle"))
			o->vehicle = v;
		else if (!strcmp(a, "--head"))
			o->head = v;
		else if (!strcmp(a, "--channel"))
			o->channel = v;
		else if (!strcmp(a, "--unit"))
			o->unit = v;
		else if (!strcmp(a, "--speed-kmh")) {
			if (parse_number(a, v, 0, 300, &o->speed_kmh))
				return -1;
		} else if (!strcmp(a, "--cfc")) {
			char *end;
			cfc = strtod(v, &end);
			if (!*v || *end || !(cfc >= 0 && cfc <= 1e6) || cfc != floor(cfc) ||
			    !j211_valid_cfc((int)cfc)) {
				fprintf(stderr, "crashpulse: error: unknown CFC '%s': '--cfc' must be 60, 180, 600 or 1000\n", v);
				return -1;
			}
			o->cfc = (int)cfc;
		} else if (!strcmp(a, "--csv"))
			o->csv = 1;
		else if (!strcmp(a, "--pretty"))
			o->pretty = 1;
		else if (!o->test && (a[0] != '-' || !strcmp(a, "-")))
			o->test = a;
		else
			return bad_usage(cmd, "unknown option", a, usage);
		i += takes;
	}
	if (!o->test)
		return bad_usage(cmd, "missing", "TEST", usage);
	return 0;
}

/* The test of path, "-" meaning CSV on stdin. */
static int load_test(const char *path, struct sig_test *t, struct err *e)
{
	size_t len;
	char *buf;
	int rc;

	if (strcmp(path, "-"))
		return sig_test_open(path, t, e);
	if (!(buf = cli_read_input("-", &len, e)))
		return -1;
	rc = csvtest_parse(buf, len, "stdin", t, e);
	free(buf);
	return rc;
}

static const char analyze_usage[] =
	"analyze TEST [--vehicle SEL] [--head SEL] [--speed-kmh V] [--pretty]";

int cmd_analyze(int argc, char **argv)
{
	struct sig_opts o;
	struct sig_test t;
	struct err e;
	int rc = EXIT_OK;

	err_clear(&e);
	sig_test_init(&t);
	if (parse_opts("analyze", analyze_usage, argc, argv, &o))
		return EXIT_BAD_INPUT;
	if (o.channel || o.cfc || o.unit || o.csv) {
		fprintf(stderr, "crashpulse: error: analyze: --channel, --cfc, --unit and --csv belong to 'filter'\n");
		return EXIT_BAD_INPUT;
	}
	struct test_analyze_opts ao = { o.vehicle, o.head, o.speed_kmh, NULL, NULL };
	json_t *out = NULL;
	if ((o.vehicle && select_check(o.vehicle, "--vehicle", &e)) ||
	    (o.head && select_check(o.head, "--head", &e)) || load_test(o.test, &t, &e) ||
	    !(out = test_analyze_json(&t, &ao, &e))) {
		rc = cli_fail(&e);
	} else {
		cli_print_json(out, o.pretty);
		json_decref(out);
	}
	sig_test_release(&t);
	if (fflush(stdout) != 0 && rc == EXIT_OK)
		rc = EXIT_FAIL;
	return rc;
}

/* The factor from the channel's SI values to the unit printed: its raw
 * unit, or --unit when given (which must measure the same quantity). */
static int output_unit(const struct sig_opts *o, const struct sig_channel *c,
		       const char **name, double *per_si, struct err *e)
{
	const struct unit *u;

	*name = c->raw_unit;
	*per_si = 1 / c->scale;
	if (!o->unit)
		return 0;
	u = units_lookup(o->unit);
	if (!u)
		return err_set(e, ERR_BAD_INPUT, "'--unit' '%s' is not a known unit", o->unit);
	if (!c->unit_known || strcmp(u->si, c->unit))
		return err_set(e, ERR_BAD_INPUT, "'--unit' %s cannot express %s, which is in '%s'",
			       o->unit, c->code, c->raw_unit);
	*name = u->name;
	*per_si = 1 / u->factor;
	return 0;
}

static void print_filtered(const struct sig_opts *o, const struct sig_channel *c,
			   const char *unit, const double *y)
{
	if (o->csv) {
		struct strbuf sb = STRBUF_INIT;
		struct csv w;
		csv_init(&w, &sb);
		csv_str(&w, "time_s");
		csv_str(&w, "value");
		csv_end_row(&w);
		for (int i = 0; i < c->n; i++) {
			csv_num(&w, sig_time(c, i));
			csv_num(&w, y[i]);
			csv_end_row(&w);
		}
		fwrite(sb.buf, 1, sb.len, stdout);
		strbuf_release(&sb);
		return;
	}
	json_t *v = json_array();
	for (int i = 0; i < c->n; i++)
		json_array_append_new(v, json_real(y[i]));
	json_t *out = json_pack("{s:s, s:s, s:i, s:f, s:f, s:o}", "code", c->code, "unit", unit,
				"cfc", o->cfc, "dt_s", c->dt_s, "t0_s", c->t0_s, "values", v);
	cli_print_json(out, o->pretty);
	json_decref(out);
}

static const char filter_usage[] =
	"filter TEST --channel SEL --cfc N [--csv] [--unit U] [--pretty]";

int cmd_filter(int argc, char **argv)
{
	struct sig_opts o;
	struct sig_test t;
	struct err e;
	const char *unit;
	double per_si, *y = NULL;
	int i = -1, rc = EXIT_OK;

	err_clear(&e);
	sig_test_init(&t);
	if (parse_opts("filter", filter_usage, argc, argv, &o))
		return EXIT_BAD_INPUT;
	if (!o.channel || !o.cfc || o.vehicle || o.head || !isnan(o.speed_kmh)) {
		fprintf(stderr, "crashpulse: error: filter: needs --channel and --cfc (only)\nusage: crashpulse %s\n",
			filter_usage);
		return EXIT_BAD_INPUT;
	}
	if (select_check(o.channel, "--channel", &e) || load_test(o.test, &t, &e) ||
	    (i = select_one(&t, o.channel, "--channel", &e)) < 0 ||
	    output_unit(&o, &t.ch[i], &unit, &per_si, &e)) {
		rc = cli_fail(&e);
	} else {
		y = xmalloc(sizeof(double) * (size_t)t.ch[i].n);
		if (j211_filter(o.cfc, t.ch[i].dt_s, t.ch[i].values, t.ch[i].n, y, &e)) {
			rc = cli_fail(&e);
		} else {
			for (int k = 0; k < t.ch[i].n; k++)
				y[k] *= per_si;
			print_filtered(&o, &t.ch[i], unit, y);
		}
	}
	free(y);
	sig_test_release(&t);
	if (fflush(stdout) != 0 && rc == EXIT_OK)
		rc = EXIT_FAIL;
	return rc;
}
