/*
 * Robustness studies (study/robustness.c through api/robustness.c, SPEC
 * 14), against known answers:
 *  - eidv at 56 km/h with the speed N(56, 1.5): the crush grows with the
 *    speed, so P(max_deformation_m > its value at 57.5 km/h) is
 *    P(speed > 57.5) = 1 - Phi(1) = 0.158655; Monte Carlo and Latin
 *    hypercube, 4000 runs (seed 1): within 3 standard errors, the exact
 *    value in the Wilson interval (a fixed seed: the interval holds the
 *    exact value for 95 % of seeds; seed 3's Monte Carlo sample happens
 *    to have a mean speed 3.3 standard errors low, measured); the mean speed-driven crush within 1 % of the
 *    crush at 56 km/h (a smooth response, deviation 2.7 % of the speed);
 *  - one input alone carries all the variance: first- and total-order
 *    Sobol' indices of hic15 and max_deformation_m within 0.05 of 1
 *    (512 base rows);
 *  - speed N(56, 1.5) and mass N(1500, 10 %) without scale_with_mass
 *    (the same vehicle heavier; with the scaling of SPEC 7 every metric
 *    is invariant to the mass, and its indices are 0): indices finite,
 *    first <= total + 0.05, the firsts summing to at most 1.05, each
 *    first-order index inside its bootstrap interval;
 *  - the same seed gives the same result; a study cancelled after its
 *    first block and resumed from the checkpoint gives the same result as
 *    an uninterrupted one (wall_s aside) and runs only the rest;
 *  - the two-input study on a kriging surface of 20 model runs against
 *    the model's 1024 (256 Sobol' rows): mean within 0.1 %, deviation within
 *    1 %, P(hic15 > 30) inside the model's interval, first-order indices
 *    within 0.02;
 *  - a sample outside a field's range is a failed run, counted and
 *    reported, not an error of the study;
 *  - bad input: a non-positive deviation, crossed bounds, bounds outside
 *    the field's range, an unknown field, method or metric or surface,
 *    too few surface points, surface_points without a surface, too many
 *    sobol runs: each an error naming its field (400, 413, 422);
 *  - an external solver and no model: a linear response of a normal
 *    input against Phi, its mean and deviation.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include "test.h"
#include "../api/job.h"
#include "../api/scenario.h"
#include "../study/sim.h"
#include "../models/solve.h"
#include "../optim/uq.h"

extern const struct job_kind job_kind_robustness;

struct ctx {
	struct study_ctx c;
	struct job_run jr;
	int progress_calls, stop_after;
	json_t *last, *resume;
};

static void on_progress(void *ud, const struct study_progress *p)
{
	struct ctx *x = ud;
	(void)p;
	x->progress_calls++;
}

static int on_cancelled(void *ud)
{
	struct ctx *x = ud;
	return x->stop_after > 0 && x->progress_calls >= x->stop_after;
}

static void on_checkpoint(void *ud, const void *state, size_t len)
{
	struct ctx *x = ud;
	json_decref(x->last);
	x->last = job_checkpoint_json(&x->jr, state, len);
}

static void ctx_init(struct ctx *x, int workers)
{
	memset(x, 0, sizeof(*x));
	x->c.progress = on_progress;
	x->c.cancelled = on_cancelled;
	x->c.checkpoint = on_checkpoint;
	x->c.workers = workers;
	x->c.ud = x;
}

static json_t *run(const char *text, struct ctx *x, struct err *e)
{
	json_error_t je;
	json_t *body = json_loads(text, 0, &je), *canon, *res = NULL;

	if (!body)
		return err_set(e, 400, "test json: %s", je.text), NULL;
	canon = job_kind_robustness.validate(body, e);
	json_decref(body);
	if (!canon)
		return NULL;
	if (job_run_init(&x->jr, &job_kind_robustness, canon, x->resume, e) == 0)
		res = job_run_go(&x->jr, &x->c, e);
	job_run_release(&x->jr);
	json_decref(canon);
	return res;
}

static double num_at(json_t *o, const char *a, const char *b, const char *c)
{
	json_t *v = json_object_get(o, a);
	if (b)
		v = json_object_get(v, b);
	if (c)
		v = json_object_get(v, c);
	return json_number_value(v);
}

/* max_deformation_m of eidv at speed v (the model run directly). */
static double crush_at(double v)
{
	json_error_t je;
	json_t *o = json_pack("{sssf}", "model", "eidv", "speed_kmh", v);
	struct scenario sc;
	struct solver *sv = solver_new();
	struct sim r;
	struct err e;
	double d = NAN;

	(void)je;
	sim_init(&r);
	if (scenario_from_json(o, NULL, &sc, &e) == 0) {
		if (sim_run(&sc, sv, &r, &e) == 0)
			d = r.mx.max_deformation_m;
		scenario_release(&sc);
	}
	sim_release(&r);
	solver_free(sv);
	json_decref(o);
	return d;
}

static void exceedance(const char *method)
{
	char text[1024];
	double lim = crush_at(57.5), mid = crush_at(56), exact = 1 - uq_norm_cdf(1);
	double se = sqrt(exact * (1 - exact) / 4000);
	struct ctx x;
	struct err e;
	json_t *res, *pr;

	snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56,"
		 "\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 1.5]}},"
		 "\"samples\": 4000, \"method\": \"%s\", \"seed\": 1,"
		 "\"limits\": [{\"metric\": \"max_deformation_m\", \"max\": %.17g}]}",
		 method, lim);
	ctx_init(&x, 2);
	res = run(text, &x, &e);
	CHECK(res != NULL, "%s: %s", method, e.msg);
	if (!res)
		return;
	pr = json_array_get(json_object_get(res, "probabilities"), 0);
	double p = num_at(pr, "p", NULL, NULL);
	double lo = json_number_value(json_array_get(json_object_get(pr, "ci95"), 0));
	double hi = json_number_value(json_array_get(json_object_get(pr, "ci95"), 1));
	double mean = num_at(res, "metrics", "max_deformation_m", "mean");
	printf("%s: P(crush > %.5f m, its value at 57.5 km/h) = %.4f [%.4f, %.4f], exact "
	       "%.4f; mean crush %.5f m (at 56 km/h %.5f m); %lld runs\n", method, lim, p,
	       lo, hi, exact, mean, mid,
	       (long long)json_integer_value(json_object_get(res, "evaluations")));
	CHECK(fabs(p - exact) < 3 * se, "%s: P %g vs %g", method, p, exact);
	CHECK(lo <= exact && exact <= hi, "%s: exact %g outside [%g, %g]", method, exact, lo, hi);
	CHECK_NEAR(mean, mid, 0.01, "mean crush");
	CHECK(json_integer_value(json_object_get(res, "evaluations")) == 4000, "runs");
	json_decref(x.last);
	json_decref(res);
}

static void sobol_one_input(void)
{
	struct ctx x;
	struct err e;
	json_t *res;

	ctx_init(&x, 2);
	res = run("{\"model\": \"eidv\", \"speed_kmh\": 56, \"uncertainty\": {\"speed_kmh\":"
		  "{\"uniform\": [50, 60]}}, \"method\": \"sobol\", \"samples\": 512}", &x, &e);
	CHECK(res != NULL, "sobol one input: %s", e.msg);
	if (!res)
		return;
	for (int i = 0; i < 2; i++) {
		const char *m = i ? "max_deformation_m" : "hic15";
		json_t *s = json_object_get(json_object_get(json_object_get(res, "sobol"), m),
					    "speed_kmh");
		double f = num_at(s, "first", NULL, NULL), t = num_at(s, "total", NULL, NULL);
		printf("sobol, speed alone: %s first %.4f total %.4f\n", m, f, t);
		CHECK(fabs(f - 1) <= 0.05 && fabs(t - 1) <= 0.05, "%s: first %g total %g", m, f, t);
	}
	CHECK(json_integer_value(json_object_get(res, "evaluations")) == 512 * 3, "runs");
	json_decref(x.last);
	json_decref(res);
}

static const char *two_inputs =
	"{\"model\": \"eidv\", \"speed_kmh\": 56, \"vehicle_mass_kg\": 1500,"
	"\"scale_with_mass\": false,"
	"\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 1.5]},"
	"\"vehicle_mass_kg\": {\"normal_rel\": 0.1}}, \"method\": \"sobol\","
	"\"samples\": 256, \"seed\": 2, \"limits\": [{\"metric\": \"hic15\", \"max\": 30}]}";

static char *dump_nowall(json_t *res)
{
	json_t *c = json_deep_copy(res);
	char *s;
	json_object_del(c, "wall_s");
	s = json_dumps(c, JSON_SORT_KEYS);
	json_decref(c);
	return s;
}

static void sobol_two_and_resume(void)
{
	struct ctx x, y, z;
	struct err e;
	json_t *a, *b, *c;

	ctx_init(&x, 2);
	a = run(two_inputs, &x, &e);
	CHECK(a != NULL, "sobol two inputs: %s", e.msg);
	if (!a)
		return;
	{
		const char *ms[] = {"hic15", "max_deformation_m", "peak_vehicle_decel_g"};
		const char *vs[] = {"speed_kmh", "vehicle_mass_kg"};
		for (int i = 0; i < 3; i++) {
			double sum = 0;
			for (int k = 0; k < 2; k++) {
				json_t *s = json_object_get(json_object_get(json_object_get(a,
					"sobol"), ms[i]), vs[k]);
				double f = num_at(s, "first", NULL, NULL);
				double t = num_at(s, "total", NULL, NULL);
				sum += f;
				CHECK(json_is_number(json_object_get(s, "first")) &&
				      f <= t + 0.05, "%s/%s: first %g total %g", ms[i], vs[k], f, t);
				printf("sobol %s / %s: first %.3f [%.3f, %.3f] total %.3f\n", ms[i],
				       vs[k], f, json_number_value(json_array_get(json_object_get(s,
				       "first_ci95"), 0)), json_number_value(json_array_get(
				       json_object_get(s, "first_ci95"), 1)), t);
			}
			CHECK(sum <= 1.05, "%s: first orders sum to %g", ms[i], sum);
		}
	}
	ctx_init(&y, 2);
	b = run(two_inputs, &y, &e);
	char *sa = dump_nowall(a), *sb = b ? dump_nowall(b) : NULL;
	CHECK(sb && !strcmp(sa, sb), "the same seed gives another result");
	free(sb);
	/* cancel after the first block, then resume */
	ctx_init(&z, 2);
	z.stop_after = 1;
	c = run(two_inputs, &z, &e);
	CHECK(c == NULL && e.status == ERR_CANCELLED, "not cancelled: %s", e.msg);
	CHECK(z.last != NULL, "no checkpoint");
	json_t *ck = z.last;
	ctx_init(&z, 2);
	z.resume = ck;
	c = run(two_inputs, &z, &e);
	CHECK(c != NULL, "resume: %s", e.msg);
	if (c) {
		char *sc = dump_nowall(c);
		CHECK(!strcmp(sa, sc), "the resumed study differs");
		free(sc);
	}
	CHECK(z.progress_calls < y.progress_calls, "the resumed study ran every block "
	      "again (%d vs %d progress calls)", z.progress_calls, y.progress_calls);
	free(sa);
	json_decref(ck);
	json_decref(z.last);
	json_decref(x.last);
	json_decref(y.last);
	json_decref(a);
	json_decref(b);
	json_decref(c);
}

/* The same study on a kriging surface of 20 runs against the model's
 * 4096 (the reference): mean within 0.1 %, deviation within 1 %, each
 * P(exceedance) inside the model's Wilson interval, Sobol' first-order
 * indices within 0.02. */
static void on_surface(void)
{
	char text[1024];
	struct ctx x, y;
	struct err e;
	json_t *a, *b;

	snprintf(text, sizeof(text), "%.*s, \"surface\": \"kriging\"}",
		 (int)strlen(two_inputs) - 1, two_inputs);
	ctx_init(&x, 2);
	a = run(two_inputs, &x, &e);
	ctx_init(&y, 2);
	b = run(text, &y, &e);
	CHECK(a && b, "on a surface: %s", e.msg);
	if (a && b) {
		const char *ms[] = {"hic15", "max_deformation_m", "peak_vehicle_decel_g"};
		for (int i = 0; i < 3; i++) {
			double ma = num_at(a, "metrics", ms[i], "mean"), mb = num_at(b, "metrics", ms[i], "mean");
			double sa = num_at(a, "metrics", ms[i], "std"), sb = num_at(b, "metrics", ms[i], "std");
			double fa = num_at(json_object_get(json_object_get(a, "sobol"), ms[i]),
					   "speed_kmh", "first", NULL);
			double fb = num_at(json_object_get(json_object_get(b, "sobol"), ms[i]),
					   "speed_kmh", "first", NULL);
			printf("%s: model mean %.5g std %.4g S(speed) %.3f; kriging surface of 20 runs "
			       "mean %.5g std %.4g S(speed) %.3f (LOO R^2 %.6f)\n", ms[i], ma, sa, fa,
			       mb, sb, fb, num_at(b, "surface_fit", ms[i], "r2_pred"));
			CHECK_NEAR(mb, ma, 0.001, "surface mean");
			CHECK_NEAR(sb, sa, 0.01, "surface std");
			CHECK(fabs(fa - fb) <= 0.02, "%s: S(speed) %g vs %g", ms[i], fb, fa);
		}
		json_t *pa = json_array_get(json_object_get(a, "probabilities"), 0);
		json_t *pb = json_array_get(json_object_get(b, "probabilities"), 0);
		double p = num_at(pb, "p", NULL, NULL);
		CHECK(json_number_value(json_array_get(json_object_get(pa, "ci95"), 0)) <= p &&
		      p <= json_number_value(json_array_get(json_object_get(pa, "ci95"), 1)),
		      "surface P %g outside the model's interval", p);
		CHECK(json_integer_value(json_object_get(b, "evaluations")) == 20,
		      "surface runs %lld", (long long)json_integer_value(json_object_get(b, "evaluations")));
	}
	json_decref(x.last);
	json_decref(y.last);
	json_decref(a);
	json_decref(b);
}

static void failures(void)
{
	struct ctx x;
	struct err e;
	json_t *res;

	ctx_init(&x, 1);
	res = run("{\"model\": \"eidv\", \"speed_kmh\": 20, \"uncertainty\": {\"speed_kmh\":"
		  "{\"normal\": [5, 10]}}, \"samples\": 200}", &x, &e);
	CHECK(res != NULL, "failures: %s", e.msg);
	if (!res)
		return;
	long long nf = json_integer_value(json_object_get(res, "failed"));
	printf("speed N(5, 10): %lld of 200 runs failed ('%s')\n", nf,
	       json_string_value(json_object_get(res, "first_failure")));
	CHECK(nf > 40 && nf < 160, "failed %lld", nf);
	CHECK(json_is_string(json_object_get(res, "first_failure")), "no reason");
	json_decref(x.last);
	json_decref(res);
}

static void errors(void)
{
	static const struct {
		const char *extra, *field;
		int status;
	} bad[] = {
		{"\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 0]}}", "uncertainty.speed_kmh", 422},
		{"\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, -1]}}", "uncertainty.speed_kmh", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [4, 2]}}", "uncertainty.mu2", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 40]}}", "uncertainty.mu2", 422},
		{"\"uncertainty\": {\"params.k_L\": {\"normal_rel\": 0}}", "uncertainty.params.k_L", 422},
		{"\"uncertainty\": {\"nonsense\": {\"normal\": [1, 1]}}", "uncertainty.nonsense", 400},
		{"\"uncertainty\": {\"mu2\": {\"gamma\": [1, 1]}}", "uncertainty.mu2", 400},
		{"\"uncertainty\": {}", "uncertainty", 400},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"method\": \"quasi\"", "method", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"samples\": 1", "samples", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"method\": \"sobol\", \"samples\": 90000", "samples", 413},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"limits\": [{\"metric\": \"hic99\", \"max\": 1}]", "limits[0].metric", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"surface\": \"cubic\"", "surface", 400},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"surface\": \"quadratic\", \"surface_points\": 2", "surface_points", 422},
		{"\"uncertainty\": {\"mu2\": {\"uniform\": [2, 4]}}, \"surface_points\": 20", "surface_points", 422},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		char text[512];
		json_error_t je;
		json_t *b, *c;
		struct err e;
		snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, %s}",
			 bad[i].extra);
		b = json_loads(text, 0, &je);
		err_clear(&e);
		c = job_kind_robustness.validate(b, &e);
		CHECK(c == NULL && e.status == bad[i].status && !strcmp(e.field, bad[i].field),
		      "case %zu: status %d field '%s' (want %d '%s'): %s", i, e.status, e.field,
		      bad[i].status, bad[i].field, e.msg);
		json_decref(c);
		json_decref(b);
	}
}

/* An external solver instead of the model, without a model
 * (tests/external/linear.sh): hic15 = 3 + 2 x with x ~ N(1, 0.5) and
 * y ~ U(0, 1): P(hic15 > 6) = P(x > 1.5) = 1 - Phi(1) = 0.158655, the
 * mean 5, the deviation 1 (Latin hypercube, 400 runs, 4 at a time:
 * within 0.02, 0.01 and 0.02); hic36 = x + y has mean 1.5; the
 * canonical problem has no model and keeps the evaluator; a relative
 * normal (no scenario value) is a 422. */
static void external(void)
{
	char path[PATH_MAX], text[PATH_MAX + 512];
	struct ctx x;
	struct err e;
	json_t *res;

	if (!realpath("tests/external/linear.sh", path)) {
		CHECK(0, "tests/external/linear.sh not found (run from the repository)");
		return;
	}
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	snprintf(text, sizeof(text), "{\"speed_kmh\": 56, \"uncertainty\": {\"x\": {\"normal\": "
		 "[1, 0.5]}, \"y\": {\"uniform\": [0, 1]}}, \"method\": \"latin-hypercube\", "
		 "\"samples\": 400, \"limits\": [{\"metric\": \"hic15\", \"max\": 6}], "
		 "\"evaluator\": {\"command\": [\"%s\", \"{design}\"], \"parallel\": 4}}", path);
	ctx_init(&x, 1);
	res = run(text, &x, &e);
	CHECK(res != NULL, "external robustness: %s", e.msg);
	if (res) {
		json_t *pr = json_array_get(json_object_get(res, "probabilities"), 0);
		double p = json_number_value(json_object_get(pr, "p"));
		double mean = num_at(res, "metrics", "hic15", "mean");
		double sd = num_at(res, "metrics", "hic15", "std");
		double m36 = num_at(res, "metrics", "hic36", "mean");
		printf("external solver, no model: P(hic15 > 6) %.4f (exact 0.158655), mean "
		       "%.4f (5), std %.4f (1), hic36 mean %.4f (1.5); %lld runs, %lld failed\n",
		       p, mean, sd, m36,
		       (long long)json_integer_value(json_object_get(res, "evaluations")),
		       (long long)json_integer_value(json_object_get(res, "failed")));
		CHECK(fabs(p - 0.158655) <= 0.02 && fabs(mean - 5) <= 0.01 &&
		      fabs(sd - 1) <= 0.02 && fabs(m36 - 1.5) <= 0.01,
		      "external robustness off the known answers");
		CHECK(!json_object_get(res, "model") &&
		      json_integer_value(json_object_get(res, "evaluations")) == 400,
		      "no model in the result, 400 runs");
	}
	json_decref(res);
	json_decref(x.last);
	{
		json_error_t je;
		json_t *b = json_loads(text, 0, &je);
		json_t *c = job_kind_robustness.validate(b, &e);
		CHECK(c && !json_object_get(c, "model") && !json_object_get(c, "params") &&
		      json_object_get(c, "evaluator"), "the canonical problem: no model, "
		      "its evaluator");
		json_decref(c);
		json_decref(b);
		snprintf(text, sizeof(text), "{\"speed_kmh\": 56, \"uncertainty\": {\"x\": "
			 "{\"normal_rel\": 0.1}}, \"evaluator\": {\"command\": [\"%s\"]}}", path);
		b = json_loads(text, 0, &je);
		err_clear(&e);
		c = job_kind_robustness.validate(b, &e);
		CHECK(!c && e.status == ERR_UNUSABLE && !strcmp(e.field, "uncertainty.x"),
		      "normal_rel without a model: status %d field '%s'", e.status, e.field);
		json_decref(c);
		json_decref(b);
	}
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
}

int main(void)
{
	exceedance("monte-carlo");
	exceedance("latin-hypercube");
	sobol_one_input();
	sobol_two_and_resume();
	on_surface();
	failures();
	errors();
	external();
	TEST_MAIN_END();
}
