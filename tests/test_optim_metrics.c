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
 * The search computes only what its objectives and constraints need and
 * the reported points are run again in full: every metric of every front
 * point of a default NSGA-II problem is what a fresh full run of the
 * point's own scenario gives (its canonical "scenario"), bit for bit.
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

/* Each metric of point pt against a full run of its "scenario". */
static int point_is_full_run(json_t *pt)
{
	struct scenario sc;
	struct solver *sv = solver_new();
	struct sim r;
	struct err e;
	int bad = 0;

	err_clear(&e);
	sim_init(&r);
	if (scenario_from_json(json_object_get(pt, "scenario"), NULL, &sc, &e) ||
	    sim_run(&sc, sv, &r, &e)) {
		CHECK(0, "the point's scenario runs: %s", e.msg);
		solver_free(sv);
		return 0;
	}
	json_t *m = json_object_get(pt, "metrics");
	for (int k = 0; metric_names[k]; k++) {
		double v;
		metric_get(&r.mx, metric_names[k], &v);
		json_t *want = json_real(v);
		char *a = dump(json_object_get(m, metric_names[k])), *b = dump(want);
		if (!a || strcmp(a, b)) {
			CHECK(0, "%s: the point reports %s, a full run gives %s", metric_names[k],
			      a ? a : "nothing", b);
			bad = 1;
		}
		free(a);
		free(b);
		json_decref(want);
	}
	sim_release(&r);
	scenario_release(&sc);
	solver_free(sv);
	return !bad;
}

static void front_is_full(void)
{
	struct err e;
	json_t *r = solve("{\"model\": \"eidv\", \"speed_kmh\": 50, \"algorithm\": "
			  "\"nsga2\", \"population\": 12, \"generations\": 3, \"objectives\": "
			  "[\"hic15\", \"max_deformation_m\"], \"variables\": {\"mu1\": [0.5, 5], "
			  "\"mu2\": [0.5, 5]}}", &e);
	json_t *front = json_object_get(r, "front");
	size_t i, good = 0;
	json_t *pt;

	CHECK(json_array_size(front) > 1, "nsga2: a front (%s)", r ? "" : e.msg);
	json_array_foreach(front, i, pt)
		good += point_is_full_run(pt);
	CHECK(good == json_array_size(front) && good > 0, "every front point's metrics are a "
	      "full run's (%zu of %zu)", good, json_array_size(front));
	json_decref(r);
}

int main(void)
{
	front_is_full();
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
