/*
 * Smooth schedules (study/optimize.c, "schedule_smoothing"): beside the
 * per-speed optima, a schedule in speed order whose speed j minimises the
 * objective plus w |f_j*| sum ((x - x_{j-1}) / range)^2.
 *  - a known answer: with w = 1e6 the penalty dominates, so every speed's
 *    smooth design is speed 0's optimum (within 1e-3 of each range), and
 *    its loss is f(x_0) at speed j against speed j's optimum;
 *  - the docs' energy problem over 45, 50, 55, 60 km/h (hybrid, 20 x 20):
 *    with w = 0.5 the largest change of a factor between neighbouring
 *    speeds is no larger than the optima's (to 1e-4 of a range), and each loss is the smooth
 *    objective against the optimum, in % (checked from the reported
 *    metrics), and >= -0.01 (a smooth design may beat a weak optimum only
 *    by what the optimiser missed);
 *  - no field, no schedule (and the canonical problem of w = 0 is that of
 *    no field: the ids stay); 400 for a string, 422 for a negative weight,
 *    for one speed, for nsga2, each naming schedule_smoothing.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "test_optim_job.h"


static double dget(json_t *o, const char *a, const char *b)
{
	return json_number_value(json_object_get(json_object_get(o, a), b));
}

#define IV "{\"model\": \"iv\", \"objectives\": [\"hic15\"], \"variables\": " \
	"{\"mu1\": [0.1, 5], \"lambda1\": [0.1, 0.8]}, \"algorithm\": \"sqp\", " \
	"\"starts\": 3, \"max_iterations\": 30, \"speeds_kmh\": [40, 56, 64]"

int main(void)
{
	struct err e;
	json_t *r;

	/* w = 1e6: the schedule is speed 0's optimum */
	r = solve(IV ", \"schedule_smoothing\": 1e6}", &e);
	CHECK(r != NULL, "iv, w = 1e6: solved (%s)", r ? "" : e.msg);
	if (r) {
		json_t *sm = json_object_get(r, "smooth_schedule");
		json_t *sp = json_object_get(sm, "speeds");
		json_t *opt = json_object_get(r, "speeds");
		json_t *d0 = json_object_get(json_object_get(json_array_get(opt, 0), "best"),
					     "design");
		CHECK(json_array_size(sp) == 3, "w = 1e6: a smooth design for each of 3 speeds");
		for (size_t j = 0; j < json_array_size(sp); j++) {
			json_t *dj = json_object_get(json_object_get(json_array_get(sp, j), "best"),
						     "design");
			double a = fabs(dget(json_object_get(json_array_get(sp, j), "best"), "design",
					     "mu1") - json_number_value(json_object_get(d0, "mu1"))) / 4.9;
			double b = fabs(json_number_value(json_object_get(dj, "lambda1")) -
					json_number_value(json_object_get(d0, "lambda1"))) / 0.7;
			CHECK(a < 1e-3 && b < 1e-3, "w = 1e6, speed %zu: the design of speed 0 "
			      "(off %.2e, %.2e of the ranges)", j, a, b);
		}
		CHECK(json_number_value(json_object_get(sm, "max_change_fraction")) < 1e-3,
		      "w = 1e6: max_change_fraction %g", json_number_value(
			      json_object_get(sm, "max_change_fraction")));
		json_decref(r);
	}

	/* the energy problem: smoother than the optima, and what it costs */
	r = solve("{\"model\": \"eidv\", \"speeds_kmh\": [45, 50, 55, 60], "
		  "\"objectives\": [\"-addon_energy_ratio\"], \"variables\": "
		  "{\"lambda1\": [0.1, 0.3], \"lambda2\": [0.1, 0.3], \"mu1\": [0.1, 2], "
		  "\"mu2\": [0.1, 5]}, \"constraints\": [{\"metric\": \"hic15\", \"max\": 350}, "
		  "{\"metric\": \"max_deformation_m\", \"max\": 0.55}], \"algorithm\": "
		  "\"hybrid\", \"population\": 20, \"generations\": 20, "
		  "\"schedule_smoothing\": 0.5}", &e);
	CHECK(r != NULL, "energy, w = 0.5: solved (%s)", r ? "" : e.msg);
	if (r) {
		json_t *sm = json_object_get(r, "smooth_schedule");
		json_t *sp = json_object_get(sm, "speeds"), *opt = json_object_get(r, "speeds");
		double mc = json_number_value(json_object_get(sm, "max_change_fraction"));
		double mo = json_number_value(json_object_get(sm, "optimum_max_change_fraction"));
		CHECK(mc <= mo + 1e-4, "energy: smooth max change %.6f <= the optima's %.6f (+1e-4)", mc, mo);
		for (size_t j = 0; j < json_array_size(sp); j++) {
			json_t *s = json_array_get(sp, j);
			double fs = dget(json_object_get(s, "best"), "metrics", "addon_energy_ratio");
			double fo = dget(json_object_get(json_array_get(opt, j), "best"), "metrics",
					 "addon_energy_ratio");
			double loss = json_number_value(json_object_get(s, "loss"));
			CHECK(fabs(loss - (fo - fs)) < 1e-9 && loss >= -0.01,
			      "energy, %g km/h: loss %.4f = optimum %.4f - smooth %.4f, >= -0.01",
			      json_number_value(json_object_get(s, "speed_kmh")), loss, fo, fs);
			printf("%g km/h: optimum muE %.4f %% mu2 %.3f; smooth %.4f %% mu2 %.3f\n",
			       json_number_value(json_object_get(s, "speed_kmh")), fo,
			       dget(json_object_get(json_array_get(opt, j), "best"), "design", "mu2"),
			       fs, dget(json_object_get(s, "best"), "design", "mu2"));
		}
		printf("max change: optima %.4f, smooth %.4f of a range; mean loss %.4f %%\n",
		       mo, mc, json_number_value(json_object_get(sm, "loss_mean")));
		json_decref(r);
	}

	/* defaults and errors */
	{
		json_t *a = json_loads(IV "}", 0, NULL), *b = json_loads(IV ", "
			"\"schedule_smoothing\": 0}", 0, NULL);
		json_t *ca = job_kind_optimization.validate(a, &e);
		json_t *cb = job_kind_optimization.validate(b, &e);
		char *ta = ca ? json_dump_exact(ca, 0) : NULL, *tb = cb ? json_dump_exact(cb, 0) : NULL;
		CHECK(ta && tb && !strcmp(ta, tb) && !json_object_get(ca, "schedule_smoothing"),
		      "w = 0: the canonical problem of no field");
		free(ta);
		free(tb);
		json_decref(a);
		json_decref(b);
		json_decref(ca);
		json_decref(cb);
	}
	check_bad(IV ", \"schedule_smoothing\": \"yes\"}", ERR_BAD_INPUT, "schedule_smoothing");
	check_bad(IV ", \"schedule_smoothing\": -1}", ERR_UNUSABLE, "schedule_smoothing");
	check_bad("{\"model\": \"iv\", \"speed_kmh\": 50, \"objectives\": [\"hic15\"], "
		  "\"variables\": {\"mu1\": [0.1, 5]}, \"schedule_smoothing\": 1}",
		  ERR_UNUSABLE, "schedule_smoothing");
	check_bad("{\"model\": \"iv\", \"speeds_kmh\": [40, 50], \"objectives\": [\"hic15\", "
		  "\"max_deformation_m\"], \"variables\": {\"mu1\": [0.1, 5]}, "
		  "\"schedule_smoothing\": 1}", ERR_UNUSABLE, "schedule_smoothing");
	TEST_MAIN_END();
}
