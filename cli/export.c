/*
 * This file contains `crashpulse export RESULT --FORMAT FILE`: a
 * simulation's add-on design written for another tool, one format per
 * row of export_formats[].  RESULT is a `crashpulse run` result (its
 * "scenario" member is used) or a scenario; "-" reads stdin.
 *   --lsdyna FILE   the add-on absorbers as LS-DYNA keyword cards
 *                   (study/lsdyna.h), scaled to the vehicle's mass
 *   --isomme DIR    the run's pulse as an ISO-MME test folder (vehicle and
 *                   occupant channels, api/test_json.h), which
 *                   `crashpulse analyze` and other ISO-MME tools read; a
 *                   result without its pulse, or a scenario, is run first
 */
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "../common/file.h"
#include "../api/scenario.h"
#include "../api/test_json.h"
#include "../signal/isomme.h"
#include "../study/lsdyna.h"

static int export_lsdyna(json_t *doc, const struct scenario *sc, const char *path,
			 struct err *e)
{
	struct strbuf sb = STRBUF_INIT;
	const char *why = "";
	FILE *f;
	int rc = -1;

	(void)doc;
	if (lsdyna_write(sc, &sb, e))
		goto out;
	f = strcmp(path, "-") ? file_create_regular(path, &why) : stdout;
	if (!f) {
		err_set(e, ERR_BAD_INPUT, "cannot write '%s': %s", path, why);
		goto out;
	}
	if (fwrite(sb.buf, 1, sb.len, f) != sb.len ||
	    (f == stdout ? fflush(f) : fclose(f)) != 0) {
		err_set(e, ERR_INTERNAL, "cannot write '%s'", path);
		goto out;
	}
	rc = 0;
out:
	strbuf_release(&sb);
	return rc;
}

/* The result with its pulse: doc itself, or a run of sc (new reference). */
static json_t *with_pulse(json_t *doc, const struct scenario *sc, struct err *e)
{
	struct scenario run = *sc;
	struct solver *s;
	struct sim r;
	json_t *res = NULL;

	if (json_is_object(json_object_get(doc, "pulse")))
		return json_incref(doc);
	run.pulse = 1;
	s = solver_new();
	sim_init(&r);
	if (sim_run(&run, s, &r, e) == 0)
		res = result_encode(&run, &r);
	sim_release(&r);
	solver_free(s);
	return res;
}

static int export_isomme(json_t *doc, const struct scenario *sc, const char *dir,
			 struct err *e)
{
	struct sig_test t;
	json_t *res = with_pulse(doc, sc, e);
	int rc = -1;

	sig_test_init(&t);
	if (res && res != doc) {
		/* run again for its pulse: the test still names the result given
		 * (its id; a scenario's: the id its run has without the pulse) */
		char id[65];
		json_t *given = json_object_get(doc, "id");
		scenario_id(sc, id);
		json_object_set_new(res, "id", json_is_string(given) ? json_copy(given) : json_string(id));
	}
	if (res && test_from_result(res, &t, e) == 0)
		rc = isomme_write(dir, &t, e);
	sig_test_release(&t);
	json_decref(res);
	return rc;
}

static const struct export_format {
	const char *flag;
	int (*write)(json_t *doc, const struct scenario *sc, const char *path,
		     struct err *e);
} export_formats[] = {
	{"--lsdyna", export_lsdyna},
	{"--isomme", export_isomme},
};

static int usage(void)
{
	fprintf(stderr, "usage: crashpulse export RESULT (--lsdyna FILE | --isomme DIR)  "
		"(RESULT: a run result or a scenario; - for stdin)\n");
	return EXIT_BAD_INPUT;
}

int cmd_export(int argc, char **argv)
{
	const struct export_format *fmt = NULL;
	const char *in = NULL, *out = NULL;
	struct scenario sc;
	struct err e;
	json_t *doc, *s;
	int rc;

	for (int i = 1; i < argc; i++) {
		const struct export_format *hit = NULL;
		for (size_t k = 0; k < sizeof(export_formats) / sizeof(export_formats[0]); k++)
			if (!strcmp(argv[i], export_formats[k].flag))
				hit = &export_formats[k];
		if (hit && i + 1 < argc && !fmt) {
			fmt = hit;
			out = argv[++i];
		} else if (!hit && !in && (argv[i][0] != '-' || !strcmp(argv[i], "-"))) {
			in = argv[i];
		} else {
			return usage();
		}
	}
	if (!in || !fmt)
		return usage();
	err_clear(&e);
	if (!(doc = cli_read_json(in, &e)))
		return cli_fail(&e);
	s = json_is_object(json_object_get(doc, "scenario")) ?
	    json_object_get(doc, "scenario") : doc;
	if (scenario_from_json(s, NULL, &sc, &e)) {
		json_decref(doc);
		return cli_fail(&e);
	}
	rc = fmt->write(doc, &sc, out, &e) ? cli_fail(&e) : EXIT_OK;
	scenario_release(&sc);
	json_decref(doc);
	return rc;
}
