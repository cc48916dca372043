/*
 * The optimisation job kind on the crash models (SPEC 6):
 *  - the EIDV problem of SPEC 6 at 50 km/h (config 1 ranges, HIC15 <= 350,
 *    deformation <= 0.55 m) and the IV problem (mu1 in [0.1, 5], lambda1
 *    in [0.1, 0.8]) with NSGA-II: the front is non-dominated, spans the
 *    HIC-deformation trade-off (sorted by HIC15 its deformation falls),
 *    its ends lie within tolerance of the single-objective optima found
 *    by hybrid (GA + SLSQP) for each objective, and every point of the
 *    anti-Pareto front is dominated by (or equal to) a point of the front;
 *  - sqp with several starts reports every start and keeps the best;
 *  - weighted with weights (1, 0) and (0, 1) lands on the HIC15 and the
 *    deformation optimum of IV (within 3 % / 1 % of hybrid's);
 *  - three objectives (HIC15, deformation, -addon_energy_ratio): a
 *    non-empty front with a positive 3-D hypervolume;
 *  - same seed => same bytes on 1 and 2 threads (wall_s aside), and a job
 *    cancelled after a few generations and resumed from its last
 *    checkpoint ends with the same bytes as an uninterrupted one;
 *  - bad problems: each error names its field with a 4xx status.
 */
#include <string.h>
#include "test.h"
#include "../api/optimization.h"
#include "../api/scenario.h"

struct tctx {
	struct study_ctx c;
	struct job_run jr;
	int progress_calls, checkpoints, cancel_after;
	json_t *last;
};

static void t_progress(void *ud, const struct study_progress *p)
{
	struct tctx *t = ud;
	(void)p;
	t->progress_calls++;
}

static int t_cancelled(void *ud)
{
	struct tctx *t = ud;
	return t->cancel_after > 0 && t->checkpoints >= t->cancel_after;
}

/* kept as the daemon keeps it (api/job.h) */
static void t_checkpoint(void *ud, const void *state, size_t len)
{
	struct tctx *t = ud;
	json_decref(t->last);
	t->last = job_checkpoint_json(&t->jr, state, len);
	t->checkpoints++;
}

static void tctx_init(struct tctx *t, int workers)
{
	memset(t, 0, sizeof(*t));
	t->c.progress = t_progress;
	t->c.cancelled = t_cancelled;
	t->c.checkpoint = t_checkpoint;
	t->c.workers = workers;
	t->c.ud = t;
}

/* Decode, run (from resume, a stored checkpoint, or NULL), encode. */
static json_t *t_run(struct tctx *t, json_t *canon, json_t *resume, struct err *e)
{
	json_t *res = NULL;

	if (job_run_init(&t->jr, &job_kind_optimization, canon, resume, e) == 0)
		res = job_run_go(&t->jr, &t->c, e);
	job_run_release(&t->jr);
	return res;
}

static json_t *solve(const char *text, int workers, struct err *e)
{
	struct tctx t;
	json_t *body = json_loads(text, 0, NULL), *canon, *res = NULL;

	tctx_init(&t, workers);
	canon = job_kind_optimization.validate(body, e);
	if (canon)
		res = t_run(&t, canon, NULL, e);
	json_decref(body);
	json_decref(canon);
	json_decref(t.last);
	return res;
}

static double metric(json_t *pt, const char *name)
{
	return json_number_value(json_object_get(json_object_get(pt, "metrics"), name));
}

/* The result without its wall time, as exact text. */
static char *bytes(json_t *res)
{
	json_t *c = json_deep_copy(res);
	json_object_del(c, "wall_s");
	char *t = json_dump_exact(c, 0);
	json_decref(c);
	return t;
}

static const char *eidv_vars =
	"\"variables\": {\"lambda1\": [0.1, 0.3], \"lambda2\": [0.1, 0.3], "
	"\"mu1\": [0.1, 2], \"mu2\": [0.1, 5]}, "
	"\"constraints\": [{\"metric\": \"hic15\", \"max\": 350}, "
	"{\"metric\": \"max_deformation_m\", \"max\": 0.55}]";
static const char *iv_vars =
	"\"variables\": {\"mu1\": [0.1, 5], \"lambda1\": [0.1, 0.8]}";

static void check_model(const char *model, const char *vars)
{
	char buf[2048];
	struct err e;
	json_t *front_res, *anti_res, *opt[2];
	const char *objs[2] = {"hic15", "max_deformation_m"};

	snprintf(buf, sizeof(buf), "{\"model\": \"%s\", \"speed_kmh\": 50, %s, "
		 "\"algorithm\": \"nsga2\", \"objectives\": [\"hic15\", "
		 "\"max_deformation_m\"], \"population\": 40, \"generations\": 30, "
		 "\"seed\": 3}", model, vars);
	front_res = solve(buf, 2, &e);
	CHECK(front_res != NULL, "%s front: %s", model, front_res ? "" : e.msg);
	snprintf(buf, sizeof(buf), "{\"model\": \"%s\", \"speed_kmh\": 50, %s, "
		 "\"algorithm\": \"nsga2\", \"front\": \"anti-pareto\", "
		 "\"objectives\": [\"hic15\", \"max_deformation_m\"], "
		 "\"population\": 40, \"generations\": 30, \"seed\": 3}", model, vars);
	anti_res = solve(buf, 2, &e);
	CHECK(anti_res != NULL, "%s anti-front: %s", model, anti_res ? "" : e.msg);
	for (int k = 0; k < 2; k++) {
		snprintf(buf, sizeof(buf), "{\"model\": \"%s\", \"speed_kmh\": 50, %s, "
			 "\"algorithm\": \"hybrid\", \"objectives\": [\"%s\"], "
			 "\"population\": 30, \"generations\": 25, \"seed\": 2}",
			 model, vars, objs[k]);
		opt[k] = solve(buf, 2, &e);
		CHECK(opt[k] != NULL, "%s hybrid on %s: %s", model, objs[k],
		      opt[k] ? "" : e.msg);
	}
	if (!front_res || !anti_res || !opt[0] || !opt[1])
		goto out;

	json_t *fr = json_object_get(front_res, "front");
	json_t *an = json_object_get(anti_res, "front");
	size_t n = json_array_size(fr), na = json_array_size(an);
	int nondom = 1, sorted = 1;
	CHECK(n >= 10, "%s: %zu front points (>= 10 of 40)", model, n);
	for (size_t i = 0; i < n; i++) {
		json_t *a = json_array_get(fr, i);
		for (size_t j = 0; j < n; j++) {
			json_t *b = json_array_get(fr, j);
			if (i != j && metric(b, "hic15") <= metric(a, "hic15") &&
			    metric(b, "max_deformation_m") <= metric(a, "max_deformation_m") &&
			    (metric(b, "hic15") < metric(a, "hic15") ||
			     metric(b, "max_deformation_m") < metric(a, "max_deformation_m")))
				nondom = 0;
		}
		if (i > 0 && !(metric(a, "hic15") >= metric(json_array_get(fr, i - 1), "hic15") &&
			       metric(a, "max_deformation_m") <=
			       metric(json_array_get(fr, i - 1), "max_deformation_m")))
			sorted = 0;
	}
	CHECK(nondom, "%s: front non-dominated", model);
	CHECK(sorted, "%s: sorted by HIC15, deformation falls along the front", model);
	double h0 = metric(json_array_get(fr, 0), "hic15");
	double h1 = metric(json_array_get(fr, n - 1), "hic15");
	double d0 = metric(json_array_get(fr, 0), "max_deformation_m");
	double d1 = metric(json_array_get(fr, n - 1), "max_deformation_m");
	printf("%s front: %zu points, HIC15 %.2f..%.2f, deformation %.4f..%.4f m, "
	       "hypervolume %.4g, %lld evaluations, %.2f s\n", model, n, h0, h1, d1, d0,
	       json_number_value(json_object_get(front_res, "hypervolume")),
	       json_integer_value(json_object_get(front_res, "evaluations")),
	       json_number_value(json_object_get(front_res, "wall_s")));
	/* spans the trade-off: both objectives move by more than 5 % */
	CHECK(h1 > 1.05 * h0 && d0 > 1.05 * d1, "%s: front spans the trade-off", model);

	double hic_opt = metric(json_object_get(opt[0], "best"), "hic15");
	double def_opt = metric(json_object_get(opt[1], "best"), "max_deformation_m");
	printf("%s optima: HIC15 %.3f (front end %.3f), deformation %.5f m (front end %.5f)\n",
	       model, hic_opt, h0, def_opt, d1);
	CHECK(json_is_true(json_object_get(json_object_get(opt[0], "best"), "feasible")),
	      "%s: HIC-optimum feasible", model);
	/* the front's ends reach the single-objective optima: within 3 % of
	 * HIC15 and 1 % of deformation (NSGA-II's 1240 evaluations against a
	 * GA + SLSQP polish); and no front point beats an optimum by more
	 * than the same margins (else the optimiser missed the optimum) */
	CHECK_NEAR(h0, hic_opt, 0.03, "front's lowest HIC15 vs the HIC optimum");
	CHECK_NEAR(d1, def_opt, 0.01, "front's lowest deformation vs the deformation optimum");

	int dominated = 1;
	for (size_t i = 0; i < na; i++) {
		json_t *a = json_array_get(an, i);
		int hit = 0;
		for (size_t j = 0; j < n && !hit; j++) {
			json_t *b = json_array_get(fr, j);
			hit = metric(b, "hic15") <= metric(a, "hic15") &&
			      metric(b, "max_deformation_m") <= metric(a, "max_deformation_m");
		}
		dominated &= hit;
	}
	CHECK(na >= 1 && dominated, "%s: the %zu anti-Pareto points are dominated by the front",
	      model, na);
	printf("%s anti-front: %zu points, HIC15 up to %.2f, deformation up to %.4f m\n",
	       model, na, metric(json_array_get(an, na - 1), "hic15"),
	       metric(json_array_get(an, 0), "max_deformation_m"));
out:
	json_decref(front_res);
	json_decref(anti_res);
	json_decref(opt[0]);
	json_decref(opt[1]);
}

static void check_bad(const char *body, int status, const char *field)
{
	struct err e;
	json_t *b = json_loads(body, 0, NULL);
	json_t *c;

	err_clear(&e);
	c = job_kind_optimization.validate(b, &e);
	CHECK(!c && e.status == status && strcmp(e.field, field) == 0,
	      "bad problem %s: got status %d field '%s' (%s), want %d '%s'", body,
	      e.status, e.field, e.msg, status, field);
	json_decref(c);
	json_decref(b);
}

int main(void)
{
	check_model("eidv", eidv_vars);
	check_model("iv", iv_vars);

	/* sqp: every start reported, best kept */
	{
		struct err e;
		json_t *r = solve("{\"model\": \"iv\", \"speed_kmh\": 50, \"variables\": "
				  "{\"mu1\": [0.1, 5], \"lambda1\": [0.1, 0.8]}, "
				  "\"algorithm\": \"sqp\", \"objectives\": [\"hic15\"], "
				  "\"starts\": 4}", 2, &e);
		CHECK(r != NULL, "iv sqp: %s", r ? "" : e.msg);
		if (r) {
			json_t *st = json_object_get(r, "starts");
			double best = metric(json_object_get(r, "best"), "hic15"), lo = 1e30;
			for (size_t i = 0; i < json_array_size(st); i++) {
				double v = json_number_value(json_object_get(json_array_get(st, i),
									       "objective"));
				lo = v < lo ? v : lo;
			}
			CHECK(json_array_size(st) == 4, "sqp: 4 starts reported");
			CHECK(best == lo, "sqp: best %g is the best start %g", best, lo);
			json_decref(r);
		}
	}

	/* weighted: the weights pick an end of the trade-off */
	{
		struct err e;
		const char *fmt = "{\"model\": \"iv\", \"speed_kmh\": 50, \"variables\": "
			"{\"mu1\": [0.1, 5], \"lambda1\": [0.1, 0.8]}, \"algorithm\": \"%s\", "
			"\"objectives\": %s, %s \"population\": 30, \"generations\": 25, "
			"\"seed\": 2}";
		char b1[512];
		double ref[2], got[2];
		const char *objs[2] = {"hic15", "max_deformation_m"};
		for (int k = 0; k < 2; k++) {
			json_t *r;
			snprintf(b1, sizeof(b1), fmt, "hybrid", k ? "[\"max_deformation_m\"]"
				 : "[\"hic15\"]", "");
			r = solve(b1, 2, &e);
			ref[k] = r ? metric(json_object_get(r, "best"), objs[k]) : -1;
			json_decref(r);
			snprintf(b1, sizeof(b1), fmt, "weighted",
				 "[\"hic15\", \"max_deformation_m\"]",
				 k ? "\"weights\": [0, 1]," : "\"weights\": [1, 0],");
			r = solve(b1, 2, &e);
			CHECK(r && json_array_size(json_object_get(r, "scales")) == 2,
			      "weighted reports its scales");
			got[k] = r ? metric(json_object_get(r, "best"), objs[k]) : -1;
			json_decref(r);
		}
		CHECK_NEAR(got[0], ref[0], 0.03, "weighted (1, 0) vs the HIC15 optimum");
		CHECK_NEAR(got[1], ref[1], 0.01, "weighted (0, 1) vs the deformation optimum");
	}

	/* three objectives */
	{
		struct err e;
		json_t *r = solve("{\"model\": \"iv\", \"speed_kmh\": 56, \"variables\": "
				  "{\"mu1\": [0.1, 5], \"lambda1\": [0.1, 0.8]}, \"objectives\": "
				  "[\"hic15\", \"max_deformation_m\", \"-addon_energy_ratio\"], "
				  "\"population\": 24, \"generations\": 10}", 2, &e);
		CHECK(r && json_array_size(json_object_get(r, "front")) > 3 &&
		      json_number_value(json_object_get(r, "hypervolume")) > 0 &&
		      json_object_get(json_object_get(r, "reference_point"), "-addon_energy_ratio"),
		      "three objectives: front, 3-D hypervolume, reference point by objective");
		json_decref(r);
	}

	/* same seed, 1 vs 2 threads: same bytes; and resume */
	{
		const char *p = "{\"model\": \"eidv\", \"speed_kmh\": 50, \"variables\": "
			"{\"lambda1\": [0.1, 0.3], \"lambda2\": [0.1, 0.3], \"mu1\": [0.1, 2], "
			"\"mu2\": [0.1, 5]}, \"objectives\": [\"hic15\", \"max_deformation_m\"], "
			"\"population\": 16, \"generations\": 8, \"seed\": 11, "
			"\"speeds_kmh\": [40, 60]}";
		struct err e;
		json_t *r1 = solve(p, 1, &e), *r2 = solve(p, 2, &e);
		char *b1 = r1 ? bytes(r1) : NULL, *b2 = r2 ? bytes(r2) : NULL;
		CHECK(b1 && b2 && strcmp(b1, b2) == 0, "same seed: same bytes on 1 and 2 threads");

		json_t *body = json_loads(p, 0, NULL);
		json_t *canon = job_kind_optimization.validate(body, &e);
		struct tctx t;
		tctx_init(&t, 2);
		t.cancel_after = 13; /* into the second speed */
		json_t *rc = t_run(&t, canon, NULL, &e);
		CHECK(!rc && e.status == 499, "cancelled run returns NULL with 499 (%d)", e.status);
		CHECK(t.last != NULL, "a checkpoint was written");
		json_t *saved = t.last;
		t.last = NULL;
		tctx_init(&t, 2);
		json_t *rr = t_run(&t, canon, saved, &e);
		char *b3 = rr ? bytes(rr) : NULL;
		CHECK(b3 && b1 && strcmp(b1, b3) == 0, "resumed run: same bytes as uninterrupted");
		CHECK(t.progress_calls > 0, "progress reported");
		free(b1);
		free(b2);
		free(b3);
		json_decref(r1);
		json_decref(r2);
		json_decref(rr);
		json_decref(saved);
		json_decref(t.last);
		json_decref(body);
		json_decref(canon);
	}

	/* the same problem with keys in another order: same canonical text */
	{
		struct err e;
		json_t *a = json_loads("{\"model\": \"iv\", \"speed_kmh\": 50, \"objectives\": "
				       "[\"hic15\"], \"variables\": {\"mu1\": [0.1, 5], "
				       "\"lambda1\": [0.1, 0.8]}}", 0, NULL);
		json_t *b = json_loads("{\"variables\": {\"lambda1\": [0.1, 0.8], \"mu1\": "
				       "[0.1, 5]}, \"objectives\": \"hic15\", \"model\": \"iv\", "
				       "\"speed_kmh\": 50, \"seed\": 1}", 0, NULL);
		json_t *ca = job_kind_optimization.validate(a, &e);
		json_t *cb = job_kind_optimization.validate(b, &e);
		char *ta = ca ? json_dump_exact(ca, 0) : NULL, *tb = cb ? json_dump_exact(cb, 0) : NULL;
		CHECK(ta && tb && strcmp(ta, tb) == 0, "canonical form independent of key order");
		CHECK(ca && job_kind_optimization.cost(ca) ==
		      50 * 101 + (HYBRID_POLISH + HYBRID_SCAN_ROUNDS * HYBRID_SCAN_POLISH) *
		      100 * 5 + HYBRID_SCAN_ROUNDS * HYBRID_SCAN * 2 + 1,
		      "hybrid cost: population x (generations + 1) + %d local runs "
		      "+ the coordinate scans (%d points a variable)",
		      HYBRID_POLISH + HYBRID_SCAN_ROUNDS * HYBRID_SCAN_POLISH, HYBRID_SCAN);
		free(ta);
		free(tb);
		json_decref(a);
		json_decref(b);
		json_decref(ca);
		json_decref(cb);
	}

#define BASE "\"model\": \"eidv\", \"speed_kmh\": 50, \"objectives\": [\"hic15\", \"max_deformation_m\"]"
	check_bad("{" BASE ", \"variables\": {\"mu9\": [0, 1]}}", 422, "variables.mu9");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [1, 1]}}", 422, "variables.mu1");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [2, 1]}}", 422, "variables.mu1");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 50]}}", 422, "variables.mu1");
	check_bad("{" BASE ", \"variables\": {\"mu1\": \"x\"}}", 400, "variables.mu1");
	check_bad("{" BASE ", \"variables\": {}}", 422, "variables");
	check_bad("{" BASE "}", 400, "variables");
	check_bad("{\"model\": \"eidv\", \"speed_kmh\": 50, \"objectives\": [\"hic99\"], "
		  "\"variables\": {\"mu1\": [0.1, 2]}}", 422, "objectives[0]");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"population\": 0}", 422,
		  "population");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"population\": 10000, "
		  "\"generations\": 10000}", 413, "generations");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"algorithm\": \"simplex\"}",
		  422, "algorithm");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"algorithm\": \"sqp\"}",
		  422, "objectives");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"constraints\": "
		  "[{\"metric\": \"hic15\"}]}", 422, "constraints[0]");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"constraints\": "
		  "[{\"metric\": \"nope\", \"max\": 1}]}", 422, "constraints[0]");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"front\": \"both\"}", 422,
		  "front");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"colour\": 1}", 400, "colour");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"speeds_kmh\": [50, 500]}",
		  400, "speeds_kmh[1]");
	check_bad("{" BASE ", \"variables\": {\"mu1\": [0.1, 2]}, \"seed\": -1}", 400, "seed");
	TEST_MAIN_END();
}
