/*
 * fuzz_jobkind.h - the body of the job-kind fuzz targets (optimisation,
 * sweep, calibration): validate the document; a valid one's canonical
 * form must validate again to the same canonical text (the job id is a
 * hash of it), have a cost and decode into the study's problem (what a
 * host hands the runner, api/job.h).  Include after defining FUZZ_KIND, and
 * FUZZ_CANONICAL_IS_INPUT 0 for a kind whose canonical form is read back
 * by its run, not by validate (the sweep's "grid_order").
 */
#include "fuzz_json.h"
#include "../../api/job.h"

#ifndef FUZZ_CANONICAL_IS_INPUT
#define FUZZ_CANONICAL_IS_INPUT 1
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const struct job_kind *k = job_kind_find(FUZZ_KIND);
	json_t *j = fuzz_parse(data, size), *c, *c2;
	struct err e;
	char *t, *t2;

	FUZZ_REQUIRE(k);
	if (!j)
		return 0;
	err_clear(&e);
	if (!(c = k->validate(j, &e))) {
		fuzz_rejected(&e);
		json_decref(j);
		return 0;
	}
	FUZZ_REQUIRE(!k->cost || k->cost(c) >= 0);
	void *p = k->decode(c, &e);
	FUZZ_REQUIRE(p);
	k->free(p, NULL);
	if (!FUZZ_CANONICAL_IS_INPUT) {
		json_decref(c);
		json_decref(j);
		return 0;
	}
	err_clear(&e);
	c2 = k->validate(c, &e);
	FUZZ_REQUIRE(c2);
	t = json_dump_exact(c, JSON_COMPACT);
	t2 = json_dump_exact(c2, JSON_COMPACT);
	FUZZ_REQUIRE(strcmp(t, t2) == 0);
	free(t);
	free(t2);
	json_decref(c2);
	json_decref(c);
	json_decref(j);
	return 0;
}
