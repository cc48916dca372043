/*
 * The optimiser table (optim/algo.h) and checkpoints of every algorithm:
 *  - every entry is complete (name, objective counts, cost, driver), the
 *    defaults are hybrid for one objective and nsga2 for more, and the
 *    canonical problem of each algorithm holds exactly the fields its
 *    flags name;
 *  - for sqp, ga, hybrid, weighted, de and nsga2 (one speed and two), a run
 *    cancelled after k checkpoints and resumed from the last one -- once,
 *    or cancelled again and resumed again -- ends with the same bytes as
 *    an uninterrupted run (wall_s aside), and so does a run handed a
 *    corrupt or foreign checkpoint (it starts afresh);
 *  - and so does a problem with reliability constraints (sqp, nsga2, over
 *    speeds, with a smooth schedule);
 *  - progress carries the snapshot: {"best": {design, metrics, feasible}}
 *    for one objective, {"front": [{design, metrics}, ...]} for a front.
 */
#include <string.h>
#include "test.h"
#include "../api/optimization.h"
#include "../api/scenario.h"

struct tctx {
	struct study_ctx c;
	struct job_run jr;
	int checkpoints, cancel_after;
	json_t *last;
	json_t *snapshot;
};

static void t_progress(void *ud, const struct study_progress *p)
{
	struct tctx *t = ud;
	json_t *snap = job_run_snapshot(&t->jr, p->snapshot);
	if (snap) {
		json_decref(t->snapshot);
		t->snapshot = snap;
	}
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

/* Run canon, cancelled after cancel_after checkpoints (0: never), from
 * resume (borrowed, may be NULL); *last gets the last checkpoint (new
 * reference or NULL).  The result without wall_s as text, or NULL. */
static char *run(json_t *canon, int cancel_after, json_t *resume, json_t **last,
		 int *status, json_t **snapshot)
{
	struct tctx t;
	struct err e;
	json_t *res;
	char *text = NULL;

	memset(&t, 0, sizeof(t));
	t.c.cancelled = t_cancelled;
	t.c.progress = t_progress;
	t.c.checkpoint = t_checkpoint;
	t.c.workers = 2;
	t.c.ud = &t;
	t.cancel_after = cancel_after;
	err_clear(&e);
	res = job_run_init(&t.jr, &job_kind_optimization, canon, resume, &e) == 0 ?
		job_run_go(&t.jr, &t.c, &e) : NULL;
	job_run_release(&t.jr);
	*status = res ? 0 : e.status;
	if (res) {
		json_object_del(res, "wall_s");
		text = json_dump_exact(res, 0);
		json_decref(res);
	}
	if (last)
		*last = t.last;
	else
		json_decref(t.last);
	if (snapshot)
		*snapshot = t.snapshot;
	else
		json_decref(t.snapshot);
	return text;
}

static int snapshots_seen;

/* The shape of the last snapshot a run reported (a short run on a busy
 * machine may report none: progress goes out at most once a second). */
static void check_snapshot(const char *name, json_t *snap)
{
	json_t *best = json_object_get(snap, "best"), *front = json_object_get(snap, "front");
	json_t *pt = best ? best : json_array_get(front, 0);

	if (!snap)
		return;
	snapshots_seen++;
	CHECK(snap && json_object_size(snap) == 1 && (best || json_is_array(front)),
	      "%s: progress snapshot {best} or {front}", name);
	CHECK(pt && json_is_object(json_object_get(pt, "design")) &&
	      json_is_object(json_object_get(pt, "metrics")) &&
	      json_is_boolean(json_object_get(pt, "feasible")) &&
	      json_is_boolean(json_object_get(pt, "valid")),
	      "%s: snapshot point {design, metrics, feasible, valid}", name);
}

static void check_resume(const char *name, const char *body, int k1, int k2)
{
	json_t *b = json_loads(body, 0, NULL), *canon, *ck = NULL, *ck2 = NULL;
	json_t *snap = NULL;
	struct err e;
	char *full, *res;
	int st;

	canon = job_kind_optimization.validate(b, &e);
	CHECK(canon != NULL, "%s: valid (%s)", name, canon ? "" : e.msg);
	if (!canon)
		goto out;
	full = run(canon, 0, NULL, NULL, &st, &snap);
	CHECK(full != NULL, "%s: uninterrupted run", name);
	check_snapshot(name, snap);
	json_decref(snap);
	res = run(canon, k1, NULL, &ck, &st, NULL);
	CHECK(!res && st == ERR_CANCELLED && ck, "%s: cancelled after %d checkpoints "
	      "(status %d)", name, k1, st);
	free(res);
	/* the form the previous build stored, so its checkpoints resume */
	CHECK(ck && json_object_size(ck) == 3 &&
	      json_integer_value(json_object_get(ck, "checkpoint")) == 2 &&
	      !strcmp(json_string_value(json_object_get(ck, "study")) ?
		      json_string_value(json_object_get(ck, "study")) : "", "optimization") &&
	      json_is_string(json_object_get(ck, "state")),
	      "%s: stored as {\"checkpoint\": 2, \"study\": \"optimization\", \"state\"}",
	      name);
	if (k2 > 0) {
		/* cancelled again, k2 checkpoints into the resumed run */
		res = run(canon, k2, ck, &ck2, &st, NULL);
		CHECK(!res && st == ERR_CANCELLED && ck2, "%s: cancelled again", name);
		free(res);
		json_decref(ck);
		ck = ck2;
	}
	res = run(canon, 0, ck, NULL, &st, NULL);
	CHECK(full && res && strcmp(full, res) == 0, "%s: resumed run gives the same "
	      "bytes as an uninterrupted one", name);
	free(res);
	json_decref(ck);
	ck = json_pack("{s:i, s:s, s:s}", "checkpoint", 2, "study", "optimization",
		       "state", "AAAAAAAAAAA=");
	res = run(canon, 0, ck, NULL, &st, NULL);
	CHECK(full && res && strcmp(full, res) == 0, "%s: a corrupt checkpoint is "
	      "ignored", name);
	free(res);
	json_decref(ck);
	ck = json_pack("{s:i, s:s, s:s}", "checkpoint", 2, "study", "sweep", "state", "");
	res = run(canon, 0, ck, NULL, &st, NULL);
	CHECK(full && res && strcmp(full, res) == 0, "%s: another study's checkpoint "
	      "is ignored", name);
	free(res);
	json_decref(ck);
	free(full);
out:
	json_decref(canon);
	json_decref(b);
}

static void check_table(void)
{
	static const char *const fields[] = {"starts", "max_iterations", "population",
		"stall_generations", "weights", "front"};
	static const unsigned flag[] = {ALGO_STARTS, ALGO_LOCAL, ALGO_POPULATION,
		ALGO_STALL, ALGO_WEIGHTS, ALGO_FRONT};

	CHECK(algo_count == 6, "six algorithms (%d)", algo_count);
	for (int i = 0; i < algo_count; i++) {
		const struct algo *a = &algo_table[i];
		char body[512];
		struct err e;
		json_t *b, *c;
		CHECK(a->name && a->cost && a->run && a->min_obj >= 1 &&
		      a->min_obj <= a->max_obj && a->max_obj <= OPTIM_MAX_OBJ &&
		      algo_find(a->name) == a, "entry %d (%s) complete", i, a->name);
		snprintf(body, sizeof(body), "{\"model\": \"iv\", \"speed_kmh\": 50, "
			 "\"algorithm\": \"%s\", \"variables\": {\"mu1\": [0.1, 5]}, "
			 "\"objectives\": [\"hic15\"%s]}", a->name,
			 a->min_obj > 1 ? ", \"max_deformation_m\"" : "");
		b = json_loads(body, 0, NULL);
		c = job_kind_optimization.validate(b, &e);
		CHECK(c != NULL, "%s: a minimal problem is valid (%s)", a->name,
		      c ? "" : e.msg);
		for (size_t k = 0; c && k < sizeof(flag) / sizeof(flag[0]); k++)
			CHECK(!json_object_get(c, fields[k]) == !(a->flags & flag[k]),
			      "%s: canonical '%s' present iff the algorithm reads it",
			      a->name, fields[k]);
		json_decref(b);
		json_decref(c);
	}
	CHECK(algo_default(1) == algo_find("hybrid") && algo_default(2) ==
	      algo_find("nsga2") && algo_default(4) == algo_find("nsga2"),
	      "defaults: hybrid for one objective, nsga2 for more");
	CHECK(algo_find("simplex") == NULL, "unknown names are not found");
}

#define IV "\"model\": \"iv\", \"speed_kmh\": 50, \"end_time_s\": 0.12, " \
	"\"sample_rate_hz\": 5000, \"variables\": {\"mu1\": [0.1, 5], " \
	"\"lambda1\": [0.1, 0.8]}"

int main(void)
{
	check_table();
	check_resume("sqp", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 4, \"max_iterations\": 10}", 2, 0);
	check_resume("ga", "{" IV ", \"algorithm\": \"ga\", \"objectives\": "
		     "[\"hic15\"], \"population\": 10, \"generations\": 8}", 3, 2);
	check_resume("hybrid", "{" IV ", \"algorithm\": \"hybrid\", \"objectives\": "
		     "[\"max_deformation_m\"], \"population\": 10, \"generations\": 5, "
		     "\"max_iterations\": 10}", 4, 0);
	check_resume("weighted", "{" IV ", \"algorithm\": \"weighted\", \"objectives\": "
		     "[\"hic15\", \"max_deformation_m\"], \"weights\": [2, 1], "
		     "\"population\": 10, \"generations\": 5, \"max_iterations\": 10}",
		     2, 0);
	check_resume("de", "{" IV ", \"algorithm\": \"de\", \"objectives\": "
		     "[\"hic15\"], \"population\": 10, \"generations\": 8}", 3, 2);
	check_resume("hybrid cobyla", "{" IV ", \"algorithm\": \"hybrid\", \"objectives\": "
		     "[\"-addon_energy_ratio\"], \"population\": 10, \"generations\": 4, "
		     "\"max_iterations\": 5}", 3, 0);
	check_resume("nsga2", "{" IV ", \"objectives\": [\"hic15\", "
		     "\"max_deformation_m\"], \"population\": 12, \"generations\": 6}",
		     3, 2);
	check_resume("sqp speeds", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 2, \"max_iterations\": 8, "
		     "\"speeds_kmh\": [40, 50, 60]}", 3, 2);
	check_resume("sqp smooth schedule", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 2, \"max_iterations\": 8, "
		     "\"speeds_kmh\": [40, 50, 60], \"schedule_smoothing\": 0.5}", 4, 2);
	check_resume("nsga2 speeds anti-pareto", "{" IV ", \"objectives\": [\"hic15\", "
		     "\"max_deformation_m\"], \"front\": \"anti-pareto\", "
		     "\"population\": 8, \"generations\": 3, \"speeds_kmh\": [40, 60]}",
		     5, 0);
	/* reliability constraints: the candidates' draws are common, the
	 * verification runs at the end */
	check_resume("sqp reliability", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 2, \"max_iterations\": 6, \"constraints\": "
		     "[{\"metric\": \"max_deformation_m\", \"max\": 0.6, \"probability\": "
		     "0.9}], \"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}, "
		     "\"speed_kmh\": {\"normal\": [50, 1.5]}}, \"reliability\": "
		     "{\"samples\": 8, \"verify\": 10}}", 2, 0);
	check_resume("nsga2 reliability", "{" IV ", \"objectives\": [\"hic15\", "
		     "\"max_deformation_m\"], \"population\": 8, \"generations\": 4, "
		     "\"constraints\": [{\"metric\": \"hic15\", \"max\": 400, "
		     "\"probability\": 0.8}], \"uncertainty\": {\"lambda1\": "
		     "{\"normal_rel\": 0.05}}, \"reliability\": {\"samples\": 6, "
		     "\"method\": \"monte-carlo\", \"verify\": 10}}", 3, 2);
	check_resume("sqp speeds reliability", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 2, \"max_iterations\": 5, \"constraints\": "
		     "[{\"metric\": \"max_deformation_m\", \"max\": 0.6, \"probability\": "
		     "0.9}], \"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}}, "
		     "\"reliability\": {\"samples\": 6, \"verify\": 10}, "
		     "\"speeds_kmh\": [40, 50]}", 2, 1);
	check_resume("sqp smooth reliability", "{" IV ", \"algorithm\": \"sqp\", \"objectives\": "
		     "[\"hic15\"], \"starts\": 2, \"max_iterations\": 5, \"constraints\": "
		     "[{\"metric\": \"max_deformation_m\", \"max\": 0.6, \"probability\": "
		     "0.9}], \"uncertainty\": {\"mu1\": {\"normal_rel\": 0.05}}, "
		     "\"reliability\": {\"samples\": 6, \"verify\": 10}, "
		     "\"speeds_kmh\": [40, 50], \"schedule_smoothing\": 0.5}", 3, 1);
	CHECK(snapshots_seen > 0, "progress snapshots seen (%d)", snapshots_seen);
	TEST_MAIN_END();
}
