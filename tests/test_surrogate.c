/*
 * Surrogate studies (study/surrogate.c through api/surrogate.c, SPEC 10):
 *  - kamal_eidv scaled to 1500 kg at 56 km/h over the source's box
 *    (lambda2 0.09-0.11, mu2 2.75-4.12, lambda1 0.27-0.33, mu1 1.8-2.2),
 *    30-point D-optimal design, quadratic surfaces, SQP on the surfaces,
 *    verified: the verified optimum is feasible and no worse than the best
 *    design point (HIC15 within 1e-9 relative: the optimum may be that
 *    very corner, met to SQP's accuracy); the D-efficiency beats LS-OPT's
 *    0.351 (source Table 5.6); each surface has R^2 and predicted R^2
 *    above 0.99 (measured 0.9998 / 0.9994 for hic15 and 0.9989 / 0.9959
 *    for max_deformation_m; a smooth response over a narrow box);
 *  - the same with NSGA-II: every front point carries design, predicted
 *    and verified metrics;
 *  - cancel after 7 design points with checkpoints, then resume: the same
 *    result as an uninterrupted run (wall_s aside), and the resumed run
 *    simulates only the points still missing;
 *  - the doe kind prints exactly {design, responses, d_efficiency, fit};
 *  - latin-hypercube and full-factorial designs; the fields' errors.
 */
#include <string.h>
#include "test.h"
#include "../api/optimization.h"
#include "../api/scenario.h"
#include "../api/surrogate.h"
#include "../common/clock.h"

static const char *box =
	"\"model\": \"kamal_eidv\", \"vehicle_mass_kg\": 1500, \"speed_kmh\": 56,"
	"\"variables\": {\"lambda2\": [0.09, 0.11], \"mu2\": [2.75, 4.12],"
	"\"lambda1\": [0.27, 0.33], \"mu1\": [1.8, 2.2]}, \"strategy\": \"surrogate\"";

static json_t *problem(const char *extra)
{
	char text[2048];
	json_error_t je;

	snprintf(text, sizeof(text), "{%s, %s}", box, extra);
	return json_loads(text, 0, &je);
}

struct ctx {
	struct study_ctx c;
	struct job_run jr;
	int progress_calls;
	int stop_after;           /* cancel once this many progress calls */
	json_t *last;             /* last checkpoint */
	json_t *resume;           /* the checkpoint to resume from (borrowed) */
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

/* kept as the daemon keeps it (api/job.h) */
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

static json_t *run_kind(const struct job_kind *k, json_t *body, struct ctx *x,
			struct err *e)
{
	json_t *canon = k->validate(body, e), *res = NULL;

	if (!canon)
		return NULL;
	if (job_run_init(&x->jr, k, canon, x->resume, e) == 0)
		res = job_run_go(&x->jr, &x->c, e);
	job_run_release(&x->jr);
	json_decref(canon);
	return res;
}

static double metric(json_t *pt, const char *m)
{
	return json_number_value(json_object_get(json_object_get(pt, "metrics"), m));
}

static void print_fit(json_t *res)
{
	const char *m;
	json_t *f;

	json_object_foreach(json_object_get(res, "fit"), m, f)
		printf("  %s: r2 %.4f r2_adj %.4f r2_pred %.4f rmse %.4g\n", m,
		       json_number_value(json_object_get(f, "r2")),
		       json_number_value(json_object_get(f, "r2_adj")),
		       json_number_value(json_object_get(f, "r2_pred")),
		       json_number_value(json_object_get(f, "rmse")));
}

static void test_kamal_eidv(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		"\"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.25}],"
		"\"surrogate\": {\"design\": {\"type\": \"d-optimal\", \"points\": 30,"
		"\"seed\": 1}, \"surface\": \"quadratic\", \"verify\": true}");
	struct ctx x;
	struct err e;
	double t0 = clock_mono_s(), wall;
	json_t *res, *best, *doe, *f;
	const char *m;

	ctx_init(&x, 2);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	wall = clock_mono_s() - t0;
	CHECK(res != NULL, "kamal_eidv surrogate runs: %s", e.msg);
	if (!res)
		goto out;
	best = json_object_get(res, "best");
	doe = json_object_get(res, "best_design_point");
	CHECK(json_is_true(json_object_get(best, "feasible")), "verified feasible");
	CHECK(metric(best, "hic15") <= metric(doe, "hic15") * (1 + 1e-9),
	      "verified optimum %.6g no worse than the best design point %.6g",
	      metric(best, "hic15"), metric(doe, "hic15"));
	CHECK(json_number_value(json_object_get(res, "d_efficiency")) > 0.351,
	      "D-efficiency beats LS-OPT's 0.351");
	CHECK(json_array_size(json_object_get(res, "design")) == 30 &&
	      json_integer_value(json_object_get(res, "evaluations")) == 31,
	      "30 design points and one verification");
	CHECK(x.progress_calls >= 15, "progress per design point batch (%d)",
	      x.progress_calls);
	json_object_foreach(json_object_get(res, "fit"), m, f) {
		CHECK(json_number_value(json_object_get(f, "r2")) > 0.99, "%s r2", m);
		CHECK(json_number_value(json_object_get(f, "r2_pred")) > 0.99,
		      "%s r2_pred", m);
		CHECK(json_object_size(json_object_get(f, "coefficients")) == 15,
		      "%s: 15 coefficients", m);
	}
	printf("kamal_eidv 1500 kg 56 km/h, 30-point D-optimal, quadratic: "
	       "D-efficiency %.4f, wall %.2f s (2 workers)\n",
	       json_number_value(json_object_get(res, "d_efficiency")), wall);
	print_fit(res);
	printf("  optimum hic15 predicted %.4f verified %.4f (best design point "
	       "%.4f); deformation predicted %.4f verified %.4f m\n",
	       json_number_value(json_object_get(json_object_get(best, "predicted"),
						 "hic15")),
	       metric(best, "hic15"), metric(doe, "hic15"),
	       json_number_value(json_object_get(json_object_get(best, "predicted"),
						 "max_deformation_m")),
	       metric(best, "max_deformation_m"));
out:
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

static void test_front(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\", \"max_deformation_m\"],"
		"\"algorithm\": \"nsga2\", \"population\": 20, \"generations\": 20,"
		"\"surrogate\": {\"design\": {\"points\": 30}}");
	struct ctx x;
	struct err e;
	json_t *res, *front;
	int ok = 1;

	ctx_init(&x, 2);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	CHECK(res != NULL, "nsga2 surrogate runs: %s", e.msg);
	front = json_object_get(res, "front");
	CHECK(json_array_size(front) > 1, "a front");
	for (size_t i = 0; i < json_array_size(front); i++) {
		json_t *p = json_array_get(front, i);
		ok &= json_is_object(json_object_get(p, "design")) &&
		      json_is_object(json_object_get(p, "predicted")) &&
		      json_is_object(json_object_get(p, "metrics"));
	}
	CHECK(ok, "each front point has design, predicted and metrics");
	CHECK(json_integer_value(json_object_get(res, "evaluations")) ==
	      30 + (json_int_t)json_array_size(front), "design + one run per "
	      "front point");
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

static char *dump_nowall(json_t *res)
{
	json_t *c = json_deep_copy(res);
	char *s;

	json_object_del(c, "wall_s");
	s = json_dumps(c, JSON_SORT_KEYS);
	json_decref(c);
	return s;
}

static void test_resume(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		"\"surrogate\": {\"design\": {\"type\": \"latin-hypercube\","
		"\"points\": 24, \"seed\": 5}}");
	struct ctx x, y;
	struct err e;
	json_t *full, *part, *again;
	char *a = NULL, *c = NULL;

	ctx_init(&x, 1);
	full = run_kind(&job_kind_optimization, b, &x, &e);
	CHECK(full != NULL, "uninterrupted run: %s", e.msg);
	ctx_init(&y, 1);
	y.stop_after = 7;
	part = run_kind(&job_kind_optimization, b, &y, &e);
	CHECK(!part && e.status == ERR_CANCELLED, "cancelled (%d %s)", e.status,
	      e.msg);
	CHECK(y.last != NULL, "a checkpoint was saved");
	CHECK(y.last && json_integer_value(json_object_get(y.last, "checkpoint")) == 2 &&
	      json_is_string(json_object_get(y.last, "state")) &&
	      !strcmp(json_string_value(json_object_get(y.last, "study")) ?
		      json_string_value(json_object_get(y.last, "study")) : "", "surrogate"),
	      "stored as {\"checkpoint\": 2, \"study\": \"surrogate\", \"state\"}");
	y.resume = y.last;
	y.stop_after = 0;
	y.progress_calls = 0;
	again = run_kind(&job_kind_optimization, b, &y, &e);
	CHECK(again != NULL, "resumed run: %s", e.msg);
	if (full && again) {
		a = dump_nowall(full);
		c = dump_nowall(again);
		CHECK(!strcmp(a, c), "resumed = uninterrupted");
	}
	/* the resumed session reports from the checkpoint's count on: fewer
	 * progress calls than the 24 points */
	CHECK(y.progress_calls < 24, "resumed run did not redo the design (%d)",
	      y.progress_calls);
	free(a);
	free(c);
	json_decref(y.last);
	json_decref(x.last);
	json_decref(full);
	json_decref(again);
	json_decref(b);
}

static void test_doe_kind(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"], \"surrogate\": {\"design\":"
		"{\"type\": \"full-factorial\", \"levels\": [2, 2, 2, 2]},"
		"\"surface\": \"linear\"}"), *res;
	struct ctx x;
	struct err e;

	json_object_del(b, "strategy"); /* implied by the doe kind */
	ctx_init(&x, 2);
	res = run_kind(&job_kind_doe, b, &x, &e);
	CHECK(res != NULL, "doe runs: %s", e.msg);
	CHECK(json_object_size(res) == 4 && json_object_get(res, "design") &&
	      json_object_get(res, "responses") && json_object_get(res, "fit") &&
	      json_object_get(res, "d_efficiency"), "doe prints exactly four keys");
	CHECK(json_array_size(json_object_get(res, "design")) == 16, "2^4 points");
	/* 2^4 factorial, linear: orthogonal, D-efficiency 1 to rounding */
	CHECK_NEAR(json_number_value(json_object_get(res, "d_efficiency")), 1.0,
		   1e-12, "2^4 linear D-efficiency");
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

static void expect_error(const char *extra, int status, const char *field)
{
	json_t *b = problem(extra), *c;
	struct err e;

	err_clear(&e);
	c = job_kind_optimization.validate(b, &e);
	CHECK(!c && e.status == status && !strcmp(e.field, field),
	      "%s: want %d '%s', got %d '%s' (%s)", extra, status, field, e.status,
	      e.field, e.msg);
	json_decref(c);
	json_decref(b);
}

static void test_errors(void)
{
	static const struct { const char *rest; int status; const char *field; } bad[] = {
		{"\"surrogate\": {\"design\": {\"points\": 10}}", ERR_UNUSABLE,
		 "surrogate.design.points"},
		{"\"surrogate\": {\"design\": {\"type\": \"latin-hypercube\", "
		 "\"levels\": 3}}", ERR_UNUSABLE, "surrogate.design.levels"},
		{"\"surrogate\": {\"design\": {\"type\": \"box\"}}", ERR_BAD_INPUT,
		 "surrogate.design.type"},
		{"\"surrogate\": {\"surface\": \"cubic\"}", ERR_BAD_INPUT,
		 "surrogate.surface"},
		{"\"surrogate\": {\"design\": {\"type\": \"full-factorial\", "
		 "\"levels\": 2}}", ERR_UNUSABLE, "surrogate.design.levels"},
		{"\"surrogate\": {\"colour\": 1}", ERR_BAD_INPUT, "surrogate"},
		{"\"speeds_kmh\": [40, 56]", ERR_UNUSABLE, "speeds_kmh"},
	};
	const char *o = "\"objectives\": [\"hic15\"]";
	char t[512];

	for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
		snprintf(t, sizeof(t), "%s, %s", o, bad[k].rest);
		expect_error(t, bad[k].status, bad[k].field);
	}
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	snprintf(t, sizeof(t), "%s, \"evaluator\": {\"command\": [\"true\"]}", o);
	expect_error(t, ERR_UNUSABLE, "evaluator");
	/* a bad strategy value: the problem is not silently optimised */
	json_t *b = problem(o), *c;
	struct err e;
	json_object_set_new(b, "strategy", json_string("direct"));
	c = job_kind_optimization.validate(b, &e);
	CHECK(!c && !strcmp(e.field, "strategy"), "unknown strategy");
	json_decref(b);
}

static void test_canonical(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"]"), *c1, *c2;
	struct err e;
	char *s1, *s2;

	c1 = job_kind_optimization.validate(b, &e);
	CHECK(c1 != NULL, "defaults: %s", e.msg);
	c2 = c1 ? job_kind_optimization.validate(c1, &e) : NULL;
	s1 = c1 ? json_dumps(c1, JSON_SORT_KEYS) : NULL;
	s2 = c2 ? json_dumps(c2, JSON_SORT_KEYS) : NULL;
	CHECK(s1 && s2 && !strcmp(s1, s2), "canonical is a fixed point");
	CHECK(c1 && json_integer_value(json_object_get(json_object_get(
		json_object_get(c1, "surrogate"), "design"), "points")) == 30,
	      "default points: twice the 15 terms");
	free(s1);
	free(s2);
	json_decref(c1);
	json_decref(c2);
	json_decref(b);
}

int main(void)
{
	test_kamal_eidv();
	test_front();
	test_resume();
	test_doe_kind();
	test_errors();
	test_canonical();
	TEST_MAIN_END();
}
