/*
 * This file contains the JSON half of the simulation pool
 * (simpool_codec.h): a run encoded as the store keeps it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "simpool_codec.h"
#include "scenario.h"
#include "report.h"
#include "../study/testref.h"

/* A member of the result dumped as the whole is (json_dump_exact,
 * compact), "null" when absent. */
static char *member_text(json_t *res, const char *key)
{
	json_t *v = json_object_get(res, key);
	return v ? json_dump_exact(v, JSON_COMPACT | JSON_ENCODE_ANY) : xstrdup("null");
}

static int encode(const struct scenario *sc, const struct sim *r,
		  struct simpool_encoded *out, struct err *e)
{
	json_t *res = result_encode(sc, r);

	if (!res)
		return err_set(e, ERR_INTERNAL, "encoding the result failed");
	scenario_id(sc, out->id);
	out->text = json_dump_exact(res, JSON_COMPACT);
	out->len = strlen(out->text);
	out->scenario = member_text(res, "scenario");
	out->metrics = member_text(res, "metrics");
	json_decref(res);
	return 0;
}

/* The report rated against a stored test, read through the installed
 * test source (stored ids: the daemon reads no file a request names);
 * errors name "test", or "channel" when no channel could be chosen. */
static char *report_rated(const struct scenario *sc, const struct sim *r,
			  const struct simpool_rating *rt, size_t *len, struct err *e)
{
	struct sig_test t;
	char name[80], *html = NULL;

	sig_test_init(&t);
	snprintf(name, sizeof name, "test %s", rt->test);
	if (testref_load(scenario_test_source(), rt->test, &t, e) == 0) {
		struct report_rating in = {.test = name, .ref = &t, .sel = rt->channel,
					   .field = "channel", .cfc = rt->cfc};
		html = report_page_rated(sc, r, &in, len, e);
	}
	if (!html && !e->field[0])
		snprintf(e->field, sizeof e->field, "test");
	sig_test_release(&t);
	return html;
}

const struct simpool_codec api_simpool_codec = {
	.encode = encode,
	.pulse = pulse_csv,
	.report = report_page,
	.report_rated = report_rated,
	.copy = scenario_copy,
	.release = scenario_release,
};
