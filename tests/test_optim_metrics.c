/*
 * An optimisation's "metrics" (issue 24): its points report the listed
 * metrics, the objectives and the constraints only, and its runs compute
 * only the metric parts those need -- with the same answer, bit for bit,
 * as the problem without the list (same seed: the objective and the
 * constraint carry the same bits, so the search takes the same path):
 * the same best design and, for every metric it reports, the same value
 * (compared as JSON numbers dumped exactly: no tolerance).
 * No list: every metric (today's points).  400 naming metrics[i] for an
 * unknown name and for a time beside a metric.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "test_optim_job.h"

#define EIDV "{\"model\": \"eidv\", \"speed_kmh\": 50, \"algorithm\": \"ga\", " \
	"\"population\": 12, \"generations\": 4, \"seed\": 7, " \
	"\"objectives\": [\"-addon_energy_ratio\"], " \
	"\"constraints\": [{\"metric\": \"hic15\", \"max\": 350}], " \
	"\"variables\": {\"mu1\": [0.5, 5], \"mu2\": [0.5, 5]}"

static char *dump(json_t *j)
{
	return json_dump_exact(j, JSON_ENCODE_ANY);
}

int main(void)
{
	struct err e;
	json_t *full = solve(EIDV "}", &e);
	CHECK(full != NULL, "without a list: solved (%s)", full ? "" : e.msg);
	json_t *part = solve(EIDV ", \"metrics\": [\"max_deformation_m\", \"olc_g\"]}", &e);
	CHECK(part != NULL, "with a list: solved (%s)", part ? "" : e.msg);
	if (full && part) {
		json_t *bf = json_object_get(full, "best"), *bp = json_object_get(part, "best");
		char *df = dump(json_object_get(bf, "design")), *dp = dump(json_object_get(bp, "design"));
		CHECK(!strcmp(df, dp), "the same best design: %s and %s", df, dp);
		free(df);
		free(dp);
		json_t *mf = json_object_get(bf, "metrics"), *mp = json_object_get(bp, "metrics");
		static const char *const want[] = {"addon_energy_ratio", "hic15",
						   "max_deformation_m", "olc_g"};
		CHECK(json_object_size(mp) == 4, "the listed, objective and constraint "
		      "metrics only: %zu", json_object_size(mp));
		for (int i = 0; i < 4; i++) {
			char *a = dump(json_object_get(mp, want[i]));
			char *b = dump(json_object_get(mf, want[i]));
			CHECK(!strcmp(a, b), "%s: %s with the list, %s without", want[i], a, b);
			free(a);
			free(b);
		}
		CHECK(json_object_size(mf) > 15, "without a list every metric (%zu)",
		      json_object_size(mf));
	}
	json_decref(full);
	json_decref(part);
	check_bad(EIDV ", \"metrics\": [\"olc_g\", \"hic_99\"]}", ERR_BAD_INPUT, "metrics[1]");
	check_bad(EIDV ", \"metrics\": [\"hic15_t1_s\"]}", ERR_BAD_INPUT, "metrics[0]");
	check_bad(EIDV ", \"metrics\": []}", ERR_BAD_INPUT, "metrics");
	TEST_MAIN_END();
}
