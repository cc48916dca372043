/*
 * This file contains the JSON half of the simulation pool
 * (simpool_codec.h): a run encoded as the store keeps it.
 */
#include <stdlib.h>
#include <string.h>
#include "simpool_codec.h"
#include "scenario.h"
#include "report.h"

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

const struct simpool_codec api_simpool_codec = {
	.encode = encode,
	.pulse = pulse_csv,
	.report = report_page,
	.copy = scenario_copy,
	.release = scenario_release,
};
