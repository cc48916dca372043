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
 *    and verified metrics; the front holds only verified feasible points
 *    no other verified point dominates (the rest in front_dropped), with
 *    its verified hypervolume;
 *  - issue 23's wide box (eidv, 56 km/h, lambda 0.1-0.3, mu1 0.1-2,
 *    mu2 0.1-5): the quadratic's negative HIC15 is warned of and its
 *    predicted hypervolume withheld, the verified front non-dominated;
 *    "auto" picks kriging there;
 *  - cancel after 7 design points with checkpoints, then resume: the same
 *    result as an uninterrupted run (wall_s aside), and the resumed run
 *    simulates only the points still missing;
 *  - the doe kind prints exactly {design, responses, d_efficiency, fit};
 *  - reliability constraints: an analytic problem with a known
 *    reliability-based optimum (through tests/external/analytic.sh) and
 *    kamal_eidv with scattered stiffness factors; their errors;
 *  - the sequential strategy (SRSM): kamal_eidv at deformation <=
 *    0.215 m ends feasible, an analytic problem reaches its optimum, and
 *    with two objectives (tests/external/analytic_front.sh) its verified
 *    front lies on the known curve, non-dominated, with the closed-form
 *    hypervolume;
 *  - an external solver's study without a model: the same result as
 *    with one, a canonical problem without it, free variable names;
 *  - load cases: the worst case and the mean of the per-case responses,
 *    two identical cases the same as none;
 *  - latin-hypercube and full-factorial designs; the fields' errors.
 */
#include <limits.h>
#include <stdlib.h>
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
	/* the verified front: no point dominated by another's verified
	 * metrics, each feasible; the others in front_dropped */
	for (size_t i = 0; i < json_array_size(front); i++) {
		json_t *p = json_array_get(front, i);
		CHECK(json_is_true(json_object_get(p, "feasible")), "front point %zu infeasible", i);
		for (size_t k = 0; k < json_array_size(front); k++) {
			json_t *q = json_array_get(front, k);
			double ph = metric(p, "hic15"), pd = metric(p, "max_deformation_m");
			double qh = metric(q, "hic15"), qd = metric(q, "max_deformation_m");
			CHECK(k == i || !(qh <= ph && qd <= pd && (qh < ph || qd < pd)),
			      "verified front point %zu dominated by %zu", i, k);
		}
	}
	CHECK(json_is_number(json_object_get(res, "hypervolume")),
	      "a verified hypervolume");
	CHECK(json_integer_value(json_object_get(res, "evaluations")) ==
	      30 + (json_int_t)(json_array_size(front) +
				json_array_size(json_object_get(res, "front_dropped"))),
	      "design + one run per front point");
	printf("nsga2 on the surfaces: %zu front points verified non-dominated, %zu dropped, "
	       "hypervolume verified %.6g (predicted %.6g)\n", json_array_size(front),
	       json_array_size(json_object_get(res, "front_dropped")),
	       json_number_value(json_object_get(res, "hypervolume")),
	       json_number_value(json_object_get(res, "hypervolume_predicted")));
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

/* The verified front of res: each point feasible, none dominated by
 * another's verified (hic15, max_deformation_m). */
static int front_nondominated(json_t *front)
{
	int ok = 1;
	for (size_t i = 0; i < json_array_size(front); i++) {
		json_t *p = json_array_get(front, i);
		ok &= json_is_true(json_object_get(p, "feasible"));
		for (size_t k = 0; k < json_array_size(front); k++) {
			json_t *q = json_array_get(front, k);
			double ph = metric(p, "hic15"), pd = metric(p, "max_deformation_m");
			double qh = metric(q, "hic15"), qd = metric(q, "max_deformation_m");
			ok &= k == i || !(qh <= ph && qd <= pd && (qh < ph || qd < pd));
		}
	}
	return ok;
}

static int has_warning(json_t *res, const char *part)
{
	json_t *w = json_object_get(res, "warnings");
	for (size_t i = 0; i < json_array_size(w); i++)
		if (strstr(json_string_value(json_array_get(w, i)), part))
			return 1;
	return 0;
}

/* Issue 23: eidv at 56 km/h over a wide box, 30-point D-optimal.  The
 * quadratic predicts negative HIC15 along the front: a warning says so,
 * the predicted hypervolume is withheld, the front keeps only verified
 * non-dominated points.  "auto" picks kriging for both responses (LOO
 * predicted R^2 above the quadratic's) and predicts no negative HIC. */
static void test_wide_box(void)
{
	static const char *fmt = "{\"model\": \"eidv\", \"speed_kmh\": 56,"
		"\"variables\": {\"lambda1\": [0.1, 0.3], \"mu1\": [0.1, 2],"
		"\"lambda2\": [0.1, 0.3], \"mu2\": [0.1, 5]},"
		"\"objectives\": [\"hic15\", \"max_deformation_m\"],"
		"\"algorithm\": \"nsga2\", \"population\": 20, \"generations\": 30,"
		"\"strategy\": \"surrogate\", \"surrogate\": {\"design\": {\"type\":"
		"\"d-optimal\", \"points\": 30, \"seed\": 1}, \"surface\": \"%s\"}}";
	const char *kinds[] = {"quadratic", "auto"};

	for (int t = 0; t < 2; t++) {
		char text[1024];
		json_error_t je;
		struct ctx x;
		struct err e;
		json_t *b, *res, *front, *fit;
		snprintf(text, sizeof(text), fmt, kinds[t]);
		b = json_loads(text, 0, &je);
		ctx_init(&x, 2);
		res = run_kind(&job_kind_optimization, b, &x, &e);
		CHECK(res != NULL, "wide box %s: %s", kinds[t], e.msg);
		if (!res) {
			json_decref(b);
			continue;
		}
		front = json_object_get(res, "front");
		fit = json_object_get(res, "fit");
		CHECK(json_array_size(front) > 1, "wide box %s: a front", kinds[t]);
		CHECK(front_nondominated(front), "wide box %s: the verified front has a "
		      "dominated or infeasible point", kinds[t]);
		CHECK(json_is_number(json_object_get(res, "hypervolume")),
		      "wide box %s: no verified hypervolume", kinds[t]);
		if (t == 0) {
			CHECK(has_warning(res, "'hic15' is predicted outside its physical range"),
			      "wide box quadratic: no warning of negative HIC15");
			CHECK(json_is_null(json_object_get(res, "hypervolume_predicted")),
			      "wide box quadratic: a hypervolume on negative HIC15");
		} else {
			double q = json_number_value(json_object_get(json_object_get(
				json_object_get(fit, "hic15"), "candidates_r2_pred"), "quadratic"));
			CHECK(!strcmp(json_string_value(json_object_get(json_object_get(fit, "hic15"),
				"surface")), "kriging"), "wide box auto: hic15 not kriging");
			CHECK(json_number_value(json_object_get(json_object_get(fit, "hic15"),
				"r2_pred")) > q, "wide box auto: kriging no better than the quadratic");
			CHECK(!has_warning(res, "physical range"), "wide box auto: negative HIC15");
			printf("wide box, auto: hic15 %s r2_pred %.4f (quadratic %.4f), %zu front points "
			       "kept, %zu dropped\n",
			       json_string_value(json_object_get(json_object_get(fit, "hic15"), "surface")),
			       json_number_value(json_object_get(json_object_get(fit, "hic15"), "r2_pred")),
			       q, json_array_size(front),
			       json_array_size(json_object_get(res, "front_dropped")));
		}
		for (size_t i = 0; i < json_array_size(json_object_get(res, "warnings")); i++)
			printf("  wide box %s warning: %s\n", kinds[t], json_string_value(
				json_array_get(json_object_get(res, "warnings"), i)));
		json_decref(x.last);
		json_decref(res);
		json_decref(b);
	}
}

/* Issue 23's narrow box with deformation <= 0.215 m: the single-stage
 * surrogate lands on the constraint and its verification is 0.06 % over
 * (no feasible design); the sequential strategy (SRSM) ends with a
 * feasible verified design.  Every iteration has its region, design and
 * verified optimum; the evaluations add up; a study cancelled after its
 * second iteration's design and resumed gives the same result. */
static void test_sequential_kamal(void)
{
	static const char *seq = "\"strategy\": \"sequential\", \"objectives\": [\"hic15\"],"
		"\"algorithm\": \"sqp\", \"constraints\": [{\"metric\": "
		"\"max_deformation_m\", \"max\": 0.215}], \"surrogate\": {\"design\": "
		"{\"type\": \"d-optimal\", \"points\": 30, \"seed\": 1}}";
	char text[2048];
	json_error_t je;
	struct ctx x, y;
	struct err e;
	json_t *b, *res, *best, *its, *r2;
	long sum = 0;

	snprintf(text, sizeof(text), "{%s, %s}", box, seq);
	/* box carries "strategy": "surrogate" first; the later key wins */
	b = json_loads(text, 0, &je);
	CHECK(b != NULL, "sequential problem json: %s", je.text);
	ctx_init(&x, 2);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	CHECK(res != NULL, "sequential kamal_eidv: %s", e.msg);
	if (!res) {
		json_decref(b);
		return;
	}
	best = json_object_get(res, "best");
	its = json_object_get(res, "iterations");
	CHECK(!strcmp(json_string_value(json_object_get(res, "strategy")), "sequential"),
	      "strategy sequential");
	CHECK(json_is_true(json_object_get(best, "feasible")), "sequential: the verified "
	      "design is not feasible (deformation %.7f m)", metric(best, "max_deformation_m"));
	CHECK(json_array_size(its) >= 2, "sequential: %zu iterations", json_array_size(its));
	for (size_t i = 0; i < json_array_size(its); i++) {
		json_t *it = json_array_get(its, i);
		CHECK(json_is_object(json_object_get(it, "region")) &&
		      json_array_size(json_object_get(it, "design")) == 30 &&
		      json_is_object(json_object_get(json_object_get(it, "best"), "metrics")),
		      "iteration %zu has region, 30 design points and a verified optimum", i + 1);
		sum += (long)json_integer_value(json_object_get(it, "evaluations"));
		printf("  sequential iteration %zu: hic15 verified %.4f, deformation %.7f m, %s\n",
		       i + 1, metric(json_object_get(it, "best"), "hic15"),
		       metric(json_object_get(it, "best"), "max_deformation_m"),
		       json_is_true(json_object_get(json_object_get(it, "best"), "feasible")) ?
		       "feasible" : "infeasible");
	}
	CHECK(sum == json_integer_value(json_object_get(res, "evaluations")),
	      "evaluations %lld, the iterations' sum %ld",
	      (long long)json_integer_value(json_object_get(res, "evaluations")), sum);
	printf("sequential kamal_eidv, deformation <= 0.215 m: HIC15 %.4f at %.7f m "
	       "(iteration %lld), %s; %lld real runs\n", metric(best, "hic15"),
	       metric(best, "max_deformation_m"),
	       (long long)json_integer_value(json_object_get(res, "best_iteration")),
	       json_string_value(json_object_get(res, "stop")),
	       (long long)json_integer_value(json_object_get(res, "evaluations")));
	/* cancel in the second iteration, then resume */
	ctx_init(&y, 2);
	y.stop_after = x.progress_calls / 2;
	r2 = run_kind(&job_kind_optimization, b, &y, &e);
	CHECK(r2 == NULL && e.status == ERR_CANCELLED, "sequential: not cancelled");
	if (!r2 && y.last) {
		json_t *ck = y.last;
		ctx_init(&y, 2);
		y.resume = ck;
		r2 = run_kind(&job_kind_optimization, b, &y, &e);
		CHECK(r2 != NULL, "sequential resume: %s", e.msg);
		if (r2) {
			char *s1 = dump_nowall(res), *s2 = dump_nowall(r2);
			CHECK(!strcmp(s1, s2), "the resumed sequential study differs");
			free(s1);
			free(s2);
		}
		json_decref(ck);
	}
	json_decref(y.last);
	json_decref(r2);
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

/* SRSM on an analytic constrained problem through the external solver
 * (tests/external/analytic.sh): minimise lambda1 + mu1 subject to
 * lambda1 mu1 >= 1 over [0.2, 2] x [0.2, 5] with linear surfaces, which
 * cannot follow the curved constraint from one design: the verified best
 * reaches the known optimum 2 within 1 % (and (1, 1) within 5 %). */
static void test_sequential_analytic(void)
{
	char path[PATH_MAX], text[PATH_MAX + 1024];
	json_error_t je;
	struct ctx x;
	struct err e;
	json_t *b, *res, *best;

	if (!realpath("tests/external/analytic.sh", path)) {
		CHECK(0, "tests/external/analytic.sh not found (run from the repository)");
		return;
	}
	snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, "
		 "\"strategy\": \"sequential\", \"variables\": {\"lambda1\": [0.2, 2], "
		 "\"mu1\": [0.2, 5]}, \"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		 "\"constraints\": [{\"metric\": \"max_deformation_m\", \"min\": 1}],"
		 "\"evaluator\": {\"command\": [\"%s\", \"{design}\"]},"
		 "\"surrogate\": {\"design\": {\"type\": \"d-optimal\", \"points\": 6,"
		 "\"seed\": 1}, \"surface\": \"linear\", \"iterations\": 20}}", path);
	b = json_loads(text, 0, &je);
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	ctx_init(&x, 1);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	CHECK(res != NULL, "sequential analytic: %s", e.msg);
	if (res) {
		best = json_object_get(res, "best");
		double f = metric(best, "hic15");
		double l = json_number_value(json_object_get(json_object_get(best, "design"), "lambda1"));
		double m = json_number_value(json_object_get(json_object_get(best, "design"), "mu1"));
		printf("sequential analytic: best %.6f at (%.4f, %.4f), known 2 at (1, 1); %zu "
		       "iterations, %s\n", f, l, m, json_array_size(json_object_get(res, "iterations")),
		       json_string_value(json_object_get(res, "stop")));
		CHECK(json_is_true(json_object_get(best, "feasible")), "analytic: infeasible");
		CHECK_NEAR(f, 2, 0.01, "analytic objective");
		CHECK(fabs(l - 1) < 0.05 && fabs(m - 1) < 0.05, "analytic design (%g, %g)", l, m);
		/* one stage of the same: far from it */
		json_t *first = json_array_get(json_object_get(res, "iterations"), 0);
		printf("  its first iteration (= the single-stage study): %.4f, %s\n",
		       metric(json_object_get(first, "best"), "hic15"),
		       json_is_true(json_object_get(json_object_get(first, "best"), "feasible")) ?
		       "feasible" : "infeasible");
	}
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

/* SRSM with two objectives on an analytic problem through the external
 * solver (tests/external/analytic_front.sh): minimise lambda1 and mu1
 * subject to lambda1 mu1 >= 1 over [0.2, 2] x [0.2, 5].  The Pareto
 * front is mu1 = 1 / lambda1; with the reference point (2, 5) its
 * hypervolume is the integral of 5 - 1/l over [0.2, 2] = 9 - ln 10 =
 * 6.697415.  The quadratic surfaces are exact here (lambda1, mu1 and
 * their product), so what is off the curve is NSGA-II's (60 generations
 * on the surfaces: measured at most 5 % over, 61 of 82 within 1 %).  Known
 * answers: every point of the verified front is feasible, none
 * dominates another, all lie within 15 % of the curve (lambda1 mu1 <=
 * 1.15) and at least half within 1 %, and the verified hypervolume (a
 * staircase under the curve) lies within 3 % below the closed form. */
static void test_sequential_front(void)
{
	char path[PATH_MAX], text[PATH_MAX + 1024];
	json_error_t je;
	struct ctx x;
	struct err e;
	json_t *b, *res, *front;
	const double exact = 9 - log(10);

	if (!realpath("tests/external/analytic_front.sh", path)) {
		CHECK(0, "tests/external/analytic_front.sh not found (run from the repository)");
		return;
	}
	snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, "
		 "\"strategy\": \"sequential\", \"variables\": {\"lambda1\": [0.2, 2], "
		 "\"mu1\": [0.2, 5]}, \"objectives\": [\"peak_vehicle_decel_g\", \"hic36\"],"
		 "\"algorithm\": \"nsga2\", \"population\": 40, \"generations\": 60,"
		 "\"reference_point\": [2, 5], \"require_valid\": false,"
		 "\"constraints\": [{\"metric\": \"max_deformation_m\", \"min\": 1}],"
		 "\"evaluator\": {\"command\": [\"%s\", \"{design}\"], \"parallel\": 2},"
		 "\"surrogate\": {\"design\": {\"type\": \"d-optimal\", \"points\": 12,"
		 "\"seed\": 1}, \"surface\": \"quadratic\", \"iterations\": 4}}", path);
	b = json_loads(text, 0, &je);
	CHECK(b != NULL, "front problem json: %s", je.text);
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	ctx_init(&x, 1);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	CHECK(res != NULL, "sequential front: %s", e.msg);
	if (res) {
		size_t n;
		int dominated = 0, off = 0, infeasible = 0, near = 0;
		double hv = json_number_value(json_object_get(res, "hypervolume")), worst = 0;
		front = json_object_get(res, "front");
		n = json_array_size(front);
		for (size_t i = 0; i < n; i++) {
			json_t *pi = json_array_get(front, i);
			double l = metric(pi, "peak_vehicle_decel_g"), m = metric(pi, "hic36");
			infeasible += !json_is_true(json_object_get(pi, "feasible")) || l * m < 1 - 1e-6;
			off += l * m > 1.15;
			near += l * m <= 1.01;
			worst = fmax(worst, l * m - 1);
			for (size_t k = 0; k < n; k++) {
				json_t *pk = json_array_get(front, k);
				double l2 = metric(pk, "peak_vehicle_decel_g"), m2 = metric(pk, "hic36");
				dominated += k != i && l2 <= l && m2 <= m && (l2 < l || m2 < m);
			}
		}
		printf("sequential front: %zu points over %zu iterations (%s), lambda1 mu1 - 1 "
		       "at most %.3f (%d within 0.01), hypervolume %.5f (closed form %.5f, %.2f %% below), %lld "
		       "runs\n", n, json_array_size(json_object_get(res, "iterations")),
		       json_string_value(json_object_get(res, "stop")), worst, near, hv, exact,
		       100 * (exact - hv) / exact,
		       (long long)json_integer_value(json_object_get(res, "evaluations")));
		CHECK(n >= 10, "the verified front has %zu points", n);
		CHECK(!infeasible && !off && !dominated, "front: %d infeasible, %d off the "
		      "curve by more than 15 %%, %d dominated", infeasible, off, dominated);
		CHECK(2 * near >= (int)n, "only %d of %zu front points within 1 %% of the "
		      "curve", near, n);
		CHECK(hv <= exact + 1e-9 && hv >= 0.97 * exact, "hypervolume %.6f against "
		      "%.6f", hv, exact);
		json_t *it0 = json_array_get(json_object_get(res, "iterations"), 0);
		CHECK(json_is_array(json_object_get(it0, "front")) &&
		      json_is_number(json_object_get(it0, "front_hypervolume")),
		      "an iteration lists its front and the hypervolume so far");
		CHECK(!json_object_get(res, "best"), "a front has no 'best'");
	}
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

/* A study with an external solver needs no built-in model: the analytic
 * SRSM problem without "model" gives exactly the result it gives with
 * one (the solver is the same); its canonical problem has no model and
 * parses again to itself; a free variable name (no model's) is taken,
 * a name that is not one is a 422 naming it; without an evaluator the
 * model is still required (400). */
static void test_no_model(void)
{
	char path[PATH_MAX], text[PATH_MAX + 1024];
	const char *fmt = "{%s\"speed_kmh\": 56, \"strategy\": \"sequential\", "
		"\"variables\": {\"lambda1\": [0.2, 2], \"mu1\": [0.2, 5]}, \"objectives\": "
		"[\"hic15\"], \"algorithm\": \"sqp\", \"constraints\": [{\"metric\": "
		"\"max_deformation_m\", \"min\": 1}], \"evaluator\": {\"command\": [\"%s\", "
		"\"{design}\"]}, \"surrogate\": {\"design\": {\"type\": \"d-optimal\", "
		"\"points\": 6, \"seed\": 1}, \"surface\": \"linear\", \"iterations\": 20}}";
	json_error_t je;
	struct ctx x;
	struct err e;
	json_t *b, *res[2] = {NULL, NULL};

	if (!realpath("tests/external/analytic.sh", path)) {
		CHECK(0, "tests/external/analytic.sh not found (run from the repository)");
		return;
	}
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	for (int k = 0; k < 2; k++) {
		snprintf(text, sizeof(text), fmt, k ? "" : "\"model\": \"eidv\", ", path);
		b = json_loads(text, 0, &je);
		ctx_init(&x, 1);
		res[k] = run_kind(&job_kind_optimization, b, &x, &e);
		CHECK(res[k] != NULL, "analytic study %s a model: %s", k ? "without" : "with",
		      e.msg);
		json_decref(x.last);
		json_decref(b);
	}
	if (res[0] && res[1]) {
		json_object_del(res[0], "wall_s");
		json_object_del(res[1], "wall_s");
		char *a = json_dumps(res[0], JSON_SORT_KEYS), *c = json_dumps(res[1], JSON_SORT_KEYS);
		CHECK(!strcmp(a, c), "without a model the study's result differs");
		printf("no model: the analytic SRSM study gives the same result (best hic15 "
		       "%.6f)\n", metric(json_object_get(res[1], "best"), "hic15"));
		free(a);
		free(c);
	}
	json_decref(res[0]);
	json_decref(res[1]);
	/* the canonical problem: no model, a free name, parsed again to itself */
	snprintf(text, sizeof(text), "{\"speed_kmh\": 40, \"strategy\": \"surrogate\", "
		 "\"variables\": {\"t_rail_mm\": [1.5, 3], \"yield_mpa\": [240, 420]}, "
		 "\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\", \"evaluator\": "
		 "{\"command\": [\"%s\", \"{design}\"]}}", path);
	b = json_loads(text, 0, &je);
	err_clear(&e);
	json_t *c1 = job_kind_optimization.validate(b, &e);
	CHECK(c1 != NULL, "a free-name study: %s", e.msg);
	if (c1) {
		json_t *c2 = job_kind_optimization.validate(c1, &e);
		char *a = json_dumps(c1, JSON_SORT_KEYS), *d = c2 ? json_dumps(c2, JSON_SORT_KEYS) : NULL;
		CHECK(!json_object_get(c1, "model") && !json_object_get(c1, "params") &&
		      json_object_get(json_object_get(c1, "variables"), "t_rail_mm") &&
		      json_number_value(json_object_get(c1, "speed_kmh")) == 40,
		      "the canonical free-name study: %s", a);
		CHECK(d && !strcmp(a, d), "the canonical study does not parse to itself: %s", a);
		free(a);
		free(d);
		json_decref(c2);
	}
	json_decref(c1);
	json_decref(b);
	static const struct { const char *vars; int eval; int status; const char *field; } bad[] = {
		{"{\"2x\": [0, 1]}", 1, ERR_UNUSABLE, "variables.2x"},
		{"{\"a-b\": [0, 1]}", 1, ERR_UNUSABLE, "variables.a-b"},
		{"{\"t\": [1, 1]}", 1, ERR_UNUSABLE, "variables.t"},
		{"{\"t\": [0, 1]}", 0, ERR_BAD_INPUT, "model"},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(text, sizeof(text), "{\"speed_kmh\": 40, \"strategy\": \"surrogate\", "
			 "\"variables\": %s, \"objectives\": [\"hic15\"], \"algorithm\": \"sqp\"%s%s%s}",
			 bad[i].vars, bad[i].eval ? ", \"evaluator\": {\"command\": [\"" : "",
			 bad[i].eval ? path : "", bad[i].eval ? "\"]}" : "");
		b = json_loads(text, 0, &je);
		err_clear(&e);
		json_t *c = job_kind_optimization.validate(b, &e);
		CHECK(!c && e.status == bad[i].status && !strcmp(e.field, bad[i].field),
		      "no model, bad %zu: status %d field '%s' (want %d '%s'): %s", i, e.status,
		      e.field, bad[i].status, bad[i].field, e.msg);
		json_decref(c);
		json_decref(b);
	}
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
}

/* Load cases (docs/load_cases.md) in a surrogate study: each design
 * point runs every case; an objective or constraint read in one case or
 * as the mean has a surface of its own, a plain metric is the worst
 * case.  Known answers: with cases A (56 km/h) and B (40 km/h) every
 * design point's hic15 is the larger of hic15@A and hic15@B and
 * hic15@mean their mean (1e-12); with two identical cases at 56 km/h
 * the responses, the fit and the verified optimum are those of the
 * study without load cases (1e-12); with an external solver, 422. */
static void test_load_cases(void)
{
	static const char *cases = "\"objectives\": [\"hic15@A\"], \"algorithm\": \"sqp\","
		"\"constraints\": [{\"metric\": \"hic15@B\", \"max\": 1000},"
		"{\"metric\": \"hic15\", \"over\": \"mean\", \"max\": 1000},"
		"{\"metric\": \"hic15\", \"max\": 1000}],"
		"\"surrogate\": {\"design\": {\"points\": 20}}, \"load_cases\": [{\"name\": \"A\","
		"\"speed_kmh\": 56}, {\"name\": \"B\", \"speed_kmh\": %d}]";
	char extra[1024];
	struct ctx x;
	struct err e;
	json_t *b, *res[3] = {NULL, NULL, NULL};

	for (int k = 0; k < 2; k++) {
		snprintf(extra, sizeof(extra), cases, k ? 56 : 40);
		b = problem(extra);
		ctx_init(&x, 2);
		res[k] = run_kind(&job_kind_optimization, b, &x, &e);
		CHECK(res[k] != NULL, "load cases %d: %s", k, e.msg);
		json_decref(x.last);
		json_decref(b);
	}
	b = problem("\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		    "\"surrogate\": {\"design\": {\"points\": 20}}");
	ctx_init(&x, 2);
	res[2] = run_kind(&job_kind_optimization, b, &x, &e);
	json_decref(x.last);
	json_decref(b);
	if (res[0]) {
		json_t *y = json_object_get(res[0], "responses");
		double worst = 0, A0 = 0, B0 = 0;
		for (size_t i = 0; i < json_array_size(y); i++) {
			json_t *r = json_array_get(y, i);
			double a = json_number_value(json_object_get(r, "hic15@A"));
			double c = json_number_value(json_object_get(r, "hic15@B"));
			double w = json_number_value(json_object_get(r, "hic15"));
			double m = json_number_value(json_object_get(r, "hic15@mean"));
			worst = fmax(worst, fmax(fabs(w - fmax(a, c)), fabs(m - (a + c) / 2)));
			if (i == 0) {
				A0 = a;
				B0 = c;
			}
		}
		printf("load cases A 56, B 40 km/h: %zu points, first hic15@A %.3f, hic15@B %.3f; "
		       "worst |hic15 - max|, |mean - average| %.2e; fit surfaces %zu\n",
		       json_array_size(y), A0, B0, worst,
		       json_object_size(json_object_get(res[0], "fit")));
		CHECK(json_array_size(y) == 20 && worst <= 1e-12 && A0 > B0,
		      "load-case responses: worst case and mean off by %g", worst);
		CHECK(json_object_get(json_object_get(res[0], "fit"), "hic15@A") &&
		      json_object_get(json_object_get(res[0], "fit"), "hic15@mean"),
		      "a surface per objective read in a case or as the mean");
		CHECK(json_is_true(json_object_get(json_object_get(res[0], "best"), "feasible")),
		      "load cases: the verified optimum is infeasible");
	}
	if (res[1] && res[2]) {
		json_t *y1 = json_object_get(res[1], "responses"), *y2 = json_object_get(res[2], "responses");
		double worst = 0;
		for (size_t i = 0; i < json_array_size(y2); i++)
			worst = fmax(worst, fabs(json_number_value(json_object_get(json_array_get(y1, i),
				"hic15@A")) - json_number_value(json_object_get(json_array_get(y2, i), "hic15"))));
		double b1 = metric(json_object_get(res[1], "best"), "hic15");
		double b2 = metric(json_object_get(res[2], "best"), "hic15");
		printf("two identical cases: responses off the plain study's by %.2e, verified "
		       "optimum %.6f vs %.6f\n", worst, b1, b2);
		CHECK(json_array_size(y1) == json_array_size(y2) && worst <= 1e-12 &&
		      fabs(b1 - b2) <= 1e-12 * b2, "identical cases differ from no cases");
	}
	for (int k = 0; k < 3; k++)
		json_decref(res[k]);
	snprintf(extra, sizeof(extra), cases, 40);
	strcat(extra, ", \"evaluator\": {\"command\": [\"/bin/true\"]}");
	b = problem(extra);
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	err_clear(&e);
	json_t *c = job_kind_optimization.validate(b, &e);
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	CHECK(!c && e.status == ERR_UNUSABLE && !strcmp(e.field, "load_cases"),
	      "load cases with an external solver: status %d field '%s'", e.status, e.field);
	json_decref(c);
	json_decref(b);
}

static void test_sequential_errors(void)
{
	static const struct {
		const char *extra, *field;
	} bad[] = {
		{"\"strategy\": \"sequential\", \"objectives\": [\"hic15\", \"max_deformation_m\"],"
		 "\"algorithm\": \"weighted\"", "objectives"},
		{"\"strategy\": \"sequential\", \"objectives\": [\"hic15\"], \"surrogate\":"
		 "{\"verify\": false}", "surrogate.verify"},
		{"\"strategy\": \"sequential\", \"objectives\": [\"hic15\"], \"surrogate\":"
		 "{\"iterations\": 0}", "surrogate.iterations"},
		{"\"strategy\": \"sequential\", \"objectives\": [\"hic15\"], \"surrogate\":"
		 "{\"initial_range_pct\": 0}", "surrogate.initial_range_pct"},
		{"\"objectives\": [\"hic15\"], \"surrogate\": {\"iterations\": 5}",
		 "surrogate.iterations"},
		{"\"objectives\": [\"hic15\"], \"surrogate\": {\"kriging\": {\"trend\": \"linear\"}}",
		 "surrogate.kriging"},
		{"\"objectives\": [\"hic15\"], \"surrogate\": {\"surface\": \"kriging\","
		 "\"kriging\": {\"nugget\": 2}}", "surrogate.kriging.nugget"},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		char text[2048];
		json_error_t je;
		json_t *b, *c;
		struct err e;
		snprintf(text, sizeof(text), "{%s, %s}", box, bad[i].extra);
		b = json_loads(text, 0, &je);
		err_clear(&e);
		c = job_kind_optimization.validate(b, &e);
		CHECK(c == NULL && e.status == ERR_UNUSABLE && !strcmp(e.field, bad[i].field),
		      "sequential error %zu: status %d field '%s' (want 422 '%s'): %s", i,
		      e.status, e.field, bad[i].field, e.msg);
		json_decref(c);
		json_decref(b);
	}
}

/* The kriging options: a linear trend and an estimated nugget reach the
 * fit (and the canonical problem), a bad trend names its field. */
static void test_kriging_options(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		"\"surrogate\": {\"design\": {\"points\": 30}, \"surface\": \"kriging\","
		"\"kriging\": {\"trend\": \"linear\", \"nugget\": \"estimate\"}}");
	struct ctx x;
	struct err e;
	json_t *res, *canon, *f;

	canon = job_kind_optimization.validate(b, &e);
	CHECK(canon && !strcmp(json_string_value(json_object_get(json_object_get(json_object_get(
		canon, "surrogate"), "kriging"), "nugget")), "estimate"), "canonical kriging options");
	json_decref(canon);
	ctx_init(&x, 2);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	CHECK(res != NULL, "kriging options: %s", e.msg);
	f = json_object_get(json_object_get(res, "fit"), "hic15");
	CHECK(f && !strcmp(json_string_value(json_object_get(f, "trend")), "linear") &&
	      json_number_value(json_object_get(f, "r2_pred")) > 0.99,
	      "kriging linear trend: r2_pred %g", json_number_value(json_object_get(f, "r2_pred")));
	printf("kriging, linear trend, estimated nugget, narrow box: hic15 r2_pred %.5f, nugget "
	       "%.3g; optimum hic15 verified %.4f\n", json_number_value(json_object_get(f, "r2_pred")),
	       json_number_value(json_object_get(f, "nugget")),
	       metric(json_object_get(res, "best"), "hic15"));
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
	b = problem("\"objectives\": [\"hic15\"], \"surrogate\": {\"surface\": \"auto\","
		    "\"kriging\": {\"trend\": \"cubic\"}}");
	canon = job_kind_optimization.validate(b, &e);
	CHECK(!canon && e.status == ERR_BAD_INPUT && !strcmp(e.field, "surrogate.kriging.trend"),
	      "bad trend: %d '%s'", e.status, e.field);
	json_decref(canon);
	json_decref(b);
}

/* A reliability-based design with a known answer, through the external
 * solver tests/external/analytic.sh: minimise lambda1 + mu1 subject to
 * P(lambda1 mu1 >= 1) >= 0.95 with both scattered N(x, 5 % of x).  The
 * product is lambda1 mu1 W, W = (1 + 0.05 z1)(1 + 0.05 z2) whatever the
 * design, so the constraint is lambda1 mu1 >= 1 / q, q = W's 5 % quantile
 * = 0.88584 (Monte Carlo over 2e7 draws), and the optimum is lambda1 = mu1
 * = 1 / sqrt(q) = 1.06249, objective 2.12497.  Quadratic surfaces are
 * exact for the product: the design within 1 %, the objective within 1 %;
 * the 200 verification runs' Wilson interval holds 0.95 and the
 * surfaces' P is within 0.02 of it. */
static void test_reliability_analytic(void)
{
	char path[PATH_MAX], text[PATH_MAX + 1024];
	json_error_t je;
	struct ctx x;
	struct err e;
	json_t *b, *res, *best, *rel;

	if (!realpath("tests/external/analytic.sh", path)) {
		CHECK(0, "tests/external/analytic.sh not found (run from the repository)");
		return;
	}
	snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, "
		 "\"strategy\": \"surrogate\", \"variables\": {\"lambda1\": [0.5, 2], "
		 "\"mu1\": [0.5, 2]}, \"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		 "\"constraints\": [{\"metric\": \"max_deformation_m\", \"min\": 1,"
		 "\"probability\": 0.95}], \"uncertainty\": {\"lambda1\": {\"normal_rel\":"
		 "0.05}, \"mu1\": {\"normal_rel\": 0.05}},"
		 "\"evaluator\": {\"command\": [\"%s\", \"{design}\"]},"
		 "\"surrogate\": {\"design\": {\"type\": \"d-optimal\", \"points\": 9,"
		 "\"seed\": 1}, \"surface\": \"quadratic\"}}", path);
	b = json_loads(text, 0, &je);
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	ctx_init(&x, 1);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	CHECK(res != NULL, "reliability analytic: %s", e.msg);
	if (res) {
		best = json_object_get(res, "best");
		rel = json_array_get(json_object_get(best, "reliability"), 0);
		double l = json_number_value(json_object_get(json_object_get(best, "design"), "lambda1"));
		double m = json_number_value(json_object_get(json_object_get(best, "design"), "mu1"));
		double f = metric(best, "hic15"), t = 1.0624855, p = json_number_value(json_object_get(rel, "p"));
		double lo = json_number_value(json_array_get(json_object_get(rel, "ci95"), 0));
		double hi = json_number_value(json_array_get(json_object_get(rel, "ci95"), 1));
		double pp = json_number_value(json_object_get(rel, "p_predicted"));
		printf("reliability analytic: (%.5f, %.5f) objective %.5f, known (%.5f, %.5f) %.5f; "
		       "P verified %.3f [%.3f, %.3f] over %lld runs, on the surfaces %.3f\n", l, m, f,
		       t, t, 2 * t, p, lo, hi,
		       (long long)json_integer_value(json_object_get(rel, "runs")), pp);
		CHECK_NEAR(l, t, 0.01, "lambda1");
		CHECK_NEAR(m, t, 0.01, "mu1");
		CHECK_NEAR(f, 2 * t, 0.01, "objective");
		CHECK(lo <= 0.95 && 0.95 <= hi, "0.95 outside [%g, %g]", lo, hi);
		CHECK(fabs(pp - 0.95) <= 0.02, "surfaces' P %g", pp);
		CHECK(json_integer_value(json_object_get(res, "evaluations")) == 9 + 1 + 200,
		      "runs: design, optimum, 200 scattered");
	}
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

/* Reliability under a field that is not a design variable: minimise
 * lambda1 + mu1 subject to P(lambda1 mu1 + (v - 56) / 56 >= 1) >= 0.95
 * with the impact speed v ~ N(56, 5.6) km/h (tests/external/
 * analytic_speed.sh).  The constraint is lambda1 mu1 + 0.1 Z >= 1, so
 * the optimum is lambda1 = mu1 = sqrt(1 + 0.1 z_0.95) = sqrt(1.1644854)
 * = 1.0791132, objective 2.1582263.  The design spans the speed too
 * (its 0.1 %..99.9 % range), the optimiser moves the design variables
 * only, the verification scatters the speed: the optimum within 1 %, the
 * verified P's interval holds 0.95; the canonical problem keeps the
 * distribution; a scattered field the scenario has not is a 422. */
static void test_reliability_speed(void)
{
	char path[PATH_MAX], text[PATH_MAX + 1024];
	json_error_t je;
	struct ctx x;
	struct err e;
	json_t *b, *res, *best, *rel, *canon;
	const double t = sqrt(1 + 0.1 * 1.6448536269514722);

	if (!realpath("tests/external/analytic_speed.sh", path)) {
		CHECK(0, "tests/external/analytic_speed.sh not found (run from the repository)");
		return;
	}
	snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, "
		 "\"strategy\": \"surrogate\", \"variables\": {\"lambda1\": [0.5, 2], "
		 "\"mu1\": [0.5, 2]}, \"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		 "\"constraints\": [{\"metric\": \"max_deformation_m\", \"min\": 1,"
		 "\"probability\": 0.95}], \"uncertainty\": {\"speed_kmh\": {\"normal\":"
		 "[56, 5.6]}}, \"evaluator\": {\"command\": [\"%s\", \"{design}\"]},"
		 "\"surrogate\": {\"design\": {\"type\": \"d-optimal\", \"seed\": 1},"
		 "\"surface\": \"quadratic\"}}", path);
	b = json_loads(text, 0, &je);
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 1);
	canon = job_kind_optimization.validate(b, &e);
	CHECK(canon != NULL, "speed reliability problem: %s", e.msg);
	if (canon) {
		json_t *d = json_object_get(json_object_get(canon, "uncertainty"), "speed_kmh");
		json_t *nv = json_object_get(d, "normal");
		CHECK(json_number_value(json_array_get(nv, 0)) == 56 &&
		      json_number_value(json_array_get(nv, 1)) == 5.6 &&
		      !json_object_get(json_object_get(canon, "variables"), "speed_kmh") &&
		      json_integer_value(json_object_get(json_object_get(json_object_get(canon,
			"surrogate"), "design"), "points")) == 20,
		      "canonical: the speed's distribution kept, not a variable, 20 points "
		      "(twice the 10 terms of a quadratic in 3)");
		json_t *c2 = job_kind_optimization.validate(canon, &e);
		char *t1 = json_dumps(canon, JSON_SORT_KEYS), *t2 = c2 ? json_dumps(c2, JSON_SORT_KEYS) : NULL;
		CHECK(t2 && !strcmp(t1, t2), "the canonical problem does not parse to itself: %s", t1);
		free(t1);
		free(t2);
		json_decref(c2);
	}
	json_decref(canon);
	ctx_init(&x, 1);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	unsetenv("CRASHPULSE_ALLOW_EXTERNAL");
	CHECK(res != NULL, "speed reliability: %s", e.msg);
	if (res) {
		best = json_object_get(res, "best");
		rel = json_array_get(json_object_get(best, "reliability"), 0);
		double l = json_number_value(json_object_get(json_object_get(best, "design"), "lambda1"));
		double m = json_number_value(json_object_get(json_object_get(best, "design"), "mu1"));
		double f = metric(best, "hic15"), p = json_number_value(json_object_get(rel, "p"));
		double lo = json_number_value(json_array_get(json_object_get(rel, "ci95"), 0));
		double hi = json_number_value(json_array_get(json_object_get(rel, "ci95"), 1));
		double pp = json_number_value(json_object_get(rel, "p_predicted"));
		json_t *d0 = json_array_get(json_object_get(res, "design"), 0);
		printf("reliability under the speed's scatter: (%.5f, %.5f) objective %.5f, known "
		       "(%.5f, %.5f) %.5f; P verified %.3f [%.3f, %.3f], on the surfaces %.3f; "
		       "%lld runs\n", l, m, f, t, t, 2 * t, p, lo, hi, pp,
		       (long long)json_integer_value(json_object_get(res, "evaluations")));
		CHECK(fabs(l - t) <= 0.01 * t && fabs(m - t) <= 0.01 * t, "design (%g, %g)", l, m);
		CHECK(fabs(f - 2 * t) <= 0.01 * 2 * t, "objective %g", f);
		CHECK(lo <= 0.95 && 0.95 <= hi, "0.95 outside [%g, %g]", lo, hi);
		CHECK(fabs(pp - 0.95) <= 0.02, "surfaces' P %g", pp);
		CHECK(json_is_number(json_object_get(d0, "speed_kmh")) &&
		      !json_object_get(json_object_get(best, "design"), "speed_kmh"),
		      "the design of experiments spans the speed, the optimum is a design");
		CHECK(json_integer_value(json_object_get(res, "evaluations")) == 20 + 1 + 200,
		      "runs: design, optimum, 200 scattered");
	}
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
	/* a field the scenario has not; a full factorial cannot span the speed */
	static const char *const bad[][2] = {
		{"\"uncertainty\": {\"no_such\": {\"normal\": [1, 0.1]}}", "uncertainty.no_such"},
		{"\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 30]}}", "uncertainty.speed_kmh"},
		{"\"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 2]}}, \"surrogate\": "
		 "{\"design\": {\"type\": \"full-factorial\", \"levels\": 3}}", "surrogate.design.type"},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(text, sizeof(text), "{\"model\": \"eidv\", \"speed_kmh\": 56, \"strategy\": "
			 "\"surrogate\", \"variables\": {\"lambda1\": [0.5, 2]}, \"objectives\": "
			 "[\"hic15\"], \"algorithm\": \"sqp\", \"constraints\": [{\"metric\": "
			 "\"max_deformation_m\", \"max\": 0.5, \"probability\": 0.9}], %s}", bad[i][0]);
		b = json_loads(text, 0, &je);
		err_clear(&e);
		json_t *c = job_kind_optimization.validate(b, &e);
		CHECK(!c && e.status == ERR_UNUSABLE && !strcmp(e.field, bad[i][1]),
		      "scattered field error %zu: status %d field '%s' (want 422 '%s'): %s", i,
		      e.status, e.field, bad[i][1], e.msg);
		json_decref(c);
		json_decref(b);
	}
}

/* kamal_eidv over the narrow box with lambda1 and lambda2 scattered by
 * 5 %: P(deformation <= 0.222 m) >= 0.95 moves the optimum off the
 * deterministic one (the corner, 0.2209 m), verified by 200 runs; the
 * reliability is reported (and warned of where the surfaces, which
 * extrapolate beyond the box there, disagree with the runs). */
static void test_reliability_kamal(void)
{
	json_t *b = problem("\"objectives\": [\"hic15\"], \"algorithm\": \"sqp\","
		"\"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.222,"
		"\"probability\": 0.95}], \"uncertainty\": {\"lambda1\": {\"normal_rel\": 0.05},"
		"\"lambda2\": {\"normal_rel\": 0.05}}, \"surrogate\": {\"design\": {\"points\": 30}}");
	struct ctx x;
	struct err e;
	json_t *res, *best, *rel, *canon;

	canon = job_kind_optimization.validate(b, &e);
	CHECK(canon && json_number_value(json_object_get(json_array_get(json_object_get(canon,
		"constraints"), 0), "probability")) == 0.95 &&
	      json_is_object(json_object_get(canon, "uncertainty")),
	      "canonical: the probability and the uncertainty kept");
	json_decref(canon);
	ctx_init(&x, 2);
	res = run_kind(&job_kind_optimization, b, &x, &e);
	CHECK(res != NULL, "reliability kamal: %s", e.msg);
	if (res) {
		best = json_object_get(res, "best");
		rel = json_array_get(json_object_get(best, "reliability"), 0);
		double l2 = json_number_value(json_object_get(json_object_get(best, "design"), "lambda2"));
		printf("reliability kamal_eidv: lambda2 %.4f (deterministic 0.09), HIC15 %.4f, "
		       "deformation %.5f m; P(<= 0.222 m) verified %.3f [%.3f, %.3f], on the surfaces "
		       "%.3f\n", l2, metric(best, "hic15"), metric(best, "max_deformation_m"),
		       json_number_value(json_object_get(rel, "p")),
		       json_number_value(json_array_get(json_object_get(rel, "ci95"), 0)),
		       json_number_value(json_array_get(json_object_get(rel, "ci95"), 1)),
		       json_number_value(json_object_get(rel, "p_predicted")));
		CHECK(json_integer_value(json_object_get(rel, "runs")) == 200, "200 runs");
		CHECK(json_is_true(json_object_get(rel, "met")), "reliability not met");
		CHECK(l2 > 0.09 + 1e-4, "the reliable design stayed at the deterministic corner");
		CHECK(json_integer_value(json_object_get(res, "evaluations")) == 30 + 1 + 200,
		      "runs %lld", (long long)json_integer_value(json_object_get(res, "evaluations")));
	}
	json_decref(x.last);
	json_decref(res);
	json_decref(b);
}

static void test_reliability_errors(void)
{
	static const struct {
		const char *extra, *field;
		int status;
	} bad[] = {
		{"\"objectives\": [\"hic15\"], \"constraints\": [{\"metric\": \"hic15\", \"max\": 50,"
		 "\"probability\": 1.5}], \"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}}",
		 "constraints[0].probability", 422},
		{"\"objectives\": [\"hic15\"], \"constraints\": [{\"metric\": \"hic15\", \"max\": 50,"
		 "\"probability\": 0.9}]", "uncertainty", 422},
		{"\"objectives\": [\"hic15\"], \"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}}",
		 "uncertainty", 422},
		{"\"objectives\": [\"hic15\"], \"constraints\": [{\"metric\": \"hic15\", \"max\": 50,"
		 "\"probability\": 0.9}], \"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 0]}}",
		 "uncertainty.speed_kmh", 422},
		{"\"objectives\": [\"hic15\"], \"constraints\": [{\"metric\": \"hic15\", \"max\": 50,"
		 "\"probability\": 0.9}], \"uncertainty\": {\"mu1\": {\"normal\": [2, 0.1]}}",
		 "uncertainty.mu1", 400},
		{"\"objectives\": [\"hic15\", \"max_deformation_m\"], \"algorithm\": \"nsga2\","
		 "\"constraints\": [{\"metric\": \"hic15\", \"max\": 50, \"probability\": 0.9}],"
		 "\"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}}", "objectives", 422},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		char text[2048];
		json_error_t je;
		json_t *b, *c;
		struct err e;
		snprintf(text, sizeof(text), "{%s, %s}", box, bad[i].extra);
		b = json_loads(text, 0, &je);
		err_clear(&e);
		c = job_kind_optimization.validate(b, &e);
		CHECK(c == NULL && e.status == bad[i].status && !strcmp(e.field, bad[i].field),
		      "reliability error %zu: status %d field '%s' (want %d '%s'): %s", i,
		      e.status, e.field, bad[i].status, bad[i].field, e.msg);
		json_decref(c);
		json_decref(b);
	}
}

int main(void)
{
	test_kamal_eidv();
	test_reliability_analytic();
	test_reliability_speed();
	test_reliability_kamal();
	test_reliability_errors();
	test_kriging_options();
	test_front();
	test_wide_box();
	test_sequential_kamal();
	test_sequential_analytic();
	test_sequential_front();
	test_no_model();
	test_load_cases();
	test_sequential_errors();
	test_resume();
	test_doe_kind();
	test_errors();
	test_canonical();
	TEST_MAIN_END();
}
