/*
 * This file contains the encoders of the "optimization" kind: the
 * canonical problem (every default filled, only the fields its algorithm
 * reads, hashed for the job id), the result as JSON (SPEC 6, key for key
 * as docs/optim.md shows it), the progress snapshot as JSON, and the
 * result as CSV with the one CSV writer (common/csv.h).
 */
#include <math.h>
#include <string.h>
#include "optimization.h"
#include "optimization_rel.h"
#include "scenario.h"
#include "../common/csv.h"
#include "../optim/sqp.h"

static json_t *reals(const double *v, int n)
{
	json_t *a = json_array();
	for (int i = 0; i < n; i++)
		json_array_append_new(a, json_real(v[i]));
	return a;
}

static void canonical_scenario(const struct opt_problem *s, json_t *c)
{
	const struct model *m = s->base.model;
	json_t *p = json_object_get(c, "params"), *d = json_object_get(c, "design");

	/* a default target follows each speed; only a user's own is kept */
	if (!s->base.target_set)
		json_object_del(c, "target");
	/* only the parameters the user set: the others follow the model's
	 * defaults and vehicle mass scaling (which a variable may change) */
	for (int i = 0; p && i < m->n_params; i++)
		if (!s->base.params_set[i])
			json_object_del(p, m->params[i].name);
	for (int i = 0; i < s->n_var; i++) {
		if (d)
			json_object_del(d, s->var[i]);
		if (p)
			json_object_del(p, s->var[i]);
	}
	if (p && json_object_size(p) == 0)
		json_object_del(c, "params");
	json_object_del(c, "pulse");
}

static char *objective_name(const struct opt_problem *s, int i, char *n,
			     size_t len)
{
	int c = s->n_case ? s->obj_over[i] : 0;
	snprintf(n, len, "%s%s%s%s", s->obj_max[i] ? "-" : "",
		 metric_names[s->obj_metric[i]], c > 0 ? "@" : "",
		 c > 0 ? s->cases[c - 1].name : "");
	return n;
}

/* An objective or constraint metric across load cases: "name@CASE", or
 * {"metric", "over"} for the worst case and the mean. */
static json_t *over_json(const char *name, int over)
{
	if (over > 0)
		return NULL;
	return json_pack("{s:s,s:s}", "metric", name, "over",
			 over == OPT_OVER_MEAN ? "mean" : "max");
}

/* The fields the algorithm reads (its table flags), and no others. */
static void canonical_algorithm(const struct opt_problem *s, json_t *c)
{
	unsigned fl = s->algo->flags;

	if (fl & ALGO_STARTS)
		json_object_set_new(c, "starts", json_integer(s->starts));
	if (fl & ALGO_LOCAL)
		json_object_set_new(c, "max_iterations", json_integer(s->max_iter));
	/* only when chosen, so the ids of the problems solved before stay */
	if ((fl & ALGO_LOCAL) && s->local_method != SQP_AUTO)
		json_object_set_new(c, "local_method",
				    json_string(sqp_method_name(s->local_method)));
	if (fl & ALGO_POPULATION) {
		json_object_set_new(c, "population", json_integer(s->pop));
		json_object_set_new(c, "generations", json_integer(s->gens));
	}
	if (fl & ALGO_STALL) {
		json_object_set_new(c, "stall_generations", json_integer(s->stall));
		json_object_set_new(c, "tolerance", json_real(s->tol));
		json_object_set_new(c, "crossover_fraction", json_real(s->cx));
	}
	if (fl & ALGO_WEIGHTS)
		json_object_set_new(c, "weights", reals(s->weights, s->n_obj));
	if (fl & ALGO_FRONT)
		json_object_set_new(c, "front", json_string(s->anti ? "anti-pareto"
								     : "pareto"));
}

json_t *optimization_canonical(const struct opt_problem *s)
{
	json_t *c = scenario_canonical(&s->base), *v;
	char ver[96], n[80];

	canonical_scenario(s, c);
	if (s->n_speed) {
		json_object_del(c, "speed_kmh");
		json_object_set_new(c, "speeds_kmh", reals(s->speeds, s->n_speed));
	}
	snprintf(ver, sizeof(ver), "%s/%s", CRASHPULSE_VERSION, s->base.model->version);
	json_object_set_new(c, "version", json_string(ver));
	json_object_set_new(c, "algorithm", json_string(s->algo->name));
	v = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(v, s->var[i], json_pack("[ff]", s->lo[i], s->hi[i]));
	json_object_set_new(c, "variables", v);
	v = json_array();
	for (int i = 0; i < s->n_obj; i++) {
		json_t *ov = s->n_case ? over_json(objective_name(s, i, n, sizeof(n)),
						   s->obj_over[i]) : NULL;
		json_array_append_new(v, ov ? ov : json_string(objective_name(s, i, n,
									   sizeof(n))));
	}
	json_object_set_new(c, "objectives", v);
	v = json_array();
	for (int j = 0; j < s->n_con; j++) {
		int cv = s->n_case ? s->con_over[j] : 0;
		snprintf(n, sizeof(n), "%s%s%s", metric_names[s->con_metric[j]],
			 cv > 0 ? "@" : "", cv > 0 ? s->cases[cv - 1].name : "");
		json_t *o = json_pack("{ss}", "metric", n);
		if (s->n_case && cv <= 0)
			json_object_set_new(o, "over", json_string(cv == OPT_OVER_MEAN
								  ? "mean" : "max"));
		if (!isnan(s->con_min[j]))
			json_object_set_new(o, "min", json_real(s->con_min[j]));
		if (!isnan(s->con_max[j]))
			json_object_set_new(o, "max", json_real(s->con_max[j]));
		json_array_append_new(v, o);
	}
	json_object_set_new(c, "constraints", v);
	json_object_set_new(c, "seed", json_integer(s->seed));
	canonical_algorithm(s, c);
	if (s->has_ref)
		json_object_set_new(c, "reference_point", reals(s->ref, s->n_obj));
	if (s->n_case)
		json_object_set_new(c, "load_cases", load_cases_canonical(s->cases, s->n_case));
	if (s->adaptive)
		json_object_set_new(c, "adaptive", json_true());
	/* only when set, so the ids of the problems solved before stay */
	if (s->smoothing > 0)
		json_object_set_new(c, "schedule_smoothing", json_real(s->smoothing));
	/* only when off, so the ids of the problems solved before stay */
	if (!s->require_valid)
		json_object_set_new(c, "require_valid", json_false());
	if (s->metrics.n)
		json_object_set_new(c, "metrics", metric_list_canonical(&s->metrics));
	optimization_rel_canonical(s, c);
	return c;
}

/* ---- the result ---- */

static json_t *design_json(const struct opt_problem *s, const double *x)
{
	json_t *d = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(d, s->var[i], json_real(x[i]));
	return d;
}

json_t *optimization_point_scenario(const struct opt_problem *s,
				    const double *x, double speed)
{
	struct scenario sc;
	struct err e;

	memcpy(&sc, &s->base, sizeof sc);   /* shallow: scenario_set writes plain fields */
	if (scenario_set(&sc, "speed_kmh", speed, &e))
		return NULL;
	for (int i = 0; i < s->n_var; i++)
		if (scenario_set(&sc, s->var[i], x[i], &e))
			return NULL;
	return scenario_canonical(&sc);
}

/* The metrics of raw outputs v: every metric, or with a "metrics" list
 * only what the problem reports (written; searching 1: what the search
 * computes, opt_metric_searched).  A non-finite metric is left out
 * (json_real refuses it). */
static json_t *metrics_json(const struct opt_problem *s, const double *v, int searching)
{
	json_t *m = json_object();
	for (int k = 0; metric_names[k]; k++)
		if (searching ? opt_metric_searched(s, k) : opt_metric_written(s, k))
			json_object_set_new(m, metric_names[k], json_real(v[k]));
	return m;
}

/* A point's row in every load case (study/optimize.h's opt_speed.cases):
 * [{name, metrics (null: the run failed), valid, scenario}], the scenario
 * that case's `crashpulse run`. */
static json_t *cases_json(const struct opt_problem *s, const double *x,
			  const double *row)
{
	json_t *a = json_array();
	int nm = 0;

	while (metric_names[nm])
		nm++;
	for (int c = 0; c < s->n_case; c++) {
		const double *v = row + c * (nm + 1);
		json_t *o = json_object();
		struct scenario sc;
		struct err e;
		json_object_set_new(o, "name", json_string(s->cases[c].name));
		json_object_set_new(o, "metrics", v[nm] < 0 ? json_null() : metrics_json(s, v, 0));
		json_object_set_new(o, "valid", json_boolean(v[nm] >= 0.5));
		if (opt_case_scenario(s, c, x, &sc, &e) == 0)
			json_object_set_new(o, "scenario", scenario_canonical(&sc));
		json_array_append_new(a, o);
	}
	return a;
}

/* {design, metrics (null for a failed point), feasible, valid} and, at a
 * known speed (not NAN), the point's canonical scenario; with load cases
 * and a per-case row (cases, NULL: none), the point in every case; with
 * reliability constraints, its row of their outputs (rel).  Of a progress
 * snapshot (searching 1: only the metrics the search computes) or of a
 * result (0). */
static json_t *point_json_as(const struct opt_problem *s, const struct algo_point *pt,
			     double speed, int searching, const double *cases,
			     const double *rel)
{
	json_t *o = json_object(), *m = json_null(), *sc;
	int nm = 0;

	while (metric_names[nm])
		nm++;

	json_object_set_new(o, "design", design_json(s, pt->x));
	if (pt->ok) {
		json_decref(m);
		m = metrics_json(s, pt->raw, searching);
	}
	json_object_set_new(o, "metrics", m);
	json_object_set_new(o, "feasible", json_boolean(pt->feasible));
	/* the raw outputs end with the run's validity (study/optimize.c) */
	json_object_set_new(o, "valid", json_boolean(pt->ok && pt->raw[nm] >= 0.5));
	if (isfinite(speed) && (sc = optimization_point_scenario(s, pt->x, speed)))
		json_object_set_new(o, "scenario", sc);
	if (cases)
		json_object_set_new(o, "cases", cases_json(s, pt->x, cases));
	/* reliability constraints: over the common draws, and verified */
	if (s->n_rel)
		json_object_set_new(o, "reliability", optimization_rel_json(s, pt, rel));
	return o;
}

static json_t *point_json(const struct opt_problem *s, const struct algo_point *pt,
			  double speed, const double *cases, const double *rel)
{
	return point_json_as(s, pt, speed, 0, cases, rel);
}

/* sp: the speed whose per-case rows the points have (NULL: none). */
static json_t *points_json_as(const struct opt_problem *s, const struct algo_point *pts,
			      int n, double speed, int searching, const struct opt_speed *sp)
{
	json_t *a = json_array();
	for (int i = 0; i < n; i++)
		json_array_append_new(a, point_json_as(s, &pts[i], speed, searching,
						       sp ? opt_point_cases(sp, &pts[i]) : NULL,
						       sp ? opt_point_rel(sp, &pts[i]) : NULL));
	return a;
}

static json_t *points_json(const struct opt_problem *s, const struct algo_point *pts,
			   int n, double speed, const struct opt_speed *sp)
{
	return points_json_as(s, pts, n, speed, 0, sp);
}

static json_t *start_json(const struct opt_problem *s, const struct algo_start *st)
{
	json_t *o = json_object();
	json_object_set_new(o, "start", design_json(s, st->x0));
	json_object_set_new(o, "design", design_json(s, st->x));
	json_object_set_new(o, "objective", json_real(st->objective));
	json_object_set_new(o, "feasible", json_boolean(st->feasible));
	json_object_set_new(o, "status", json_string(st->status));
	json_object_set_new(o, "iterations", json_integer(st->iterations));
	return o;
}

/* Generations and the stop reason, where a run has them. */
static void phase_json(const struct algo_result *r, json_t *o)
{
	if (r->generations >= 0)
		json_object_set_new(o, "generations", json_integer(r->generations));
	if (r->stop[0])
		json_object_set_new(o, "stop", json_string(r->stop));
}

static void front_json(const struct opt_problem *s, const struct opt_speed *sp,
		       json_t *o)
{
	const struct algo_result *r = &sp->r;
	json_t *ref = json_object();
	char n[80];

	json_object_set_new(o, "front", points_json(s, r->front, r->n_front,
						    sp->speed_kmh, sp));
	json_object_set_new(o, "hypervolume", json_real(r->hypervolume));
	json_object_set_new(o, "hypervolume_method",
			    json_string(r->hv_monte_carlo ? "monte-carlo" : "exact"));
	for (int i = 0; i < s->n_obj; i++)
		json_object_set_new(ref, objective_name(s, i, n, sizeof(n)),
				    json_real(r->ref[i]));
	json_object_set_new(o, "reference_point", ref);
}

static json_t *speed_json(const struct opt_problem *s, const struct opt_speed *sp)
{
	const struct algo_result *r = &sp->r;
	json_t *o = json_object();

	json_object_set_new(o, "speed_kmh", json_real(sp->speed_kmh));
	if (r->n_scales)
		json_object_set_new(o, "scales", reals(r->scales, r->n_scales));
	if (r->has_polish) {
		json_t *ga = json_object();
		phase_json(r, ga);
		json_object_set_new(ga, "best", point_json(s, &r->ga_best, sp->speed_kmh,
							   opt_point_cases(sp, &r->ga_best),
							   opt_point_rel(sp, &r->ga_best)));
		json_object_set_new(o, "ga", ga);
		json_object_set_new(o, "sqp", start_json(s, &r->polish));
	} else {
		phase_json(r, o);
	}
	if (r->has_best)
		json_object_set_new(o, "best", point_json(s, &r->best, sp->speed_kmh,
							  opt_point_cases(sp, &r->best),
							  opt_point_rel(sp, &r->best)));
	if (r->n_starts) {
		json_t *a = json_array();
		for (int k = 0; k < r->n_starts; k++)
			json_array_append_new(a, start_json(s, &r->starts[k]));
		json_object_set_new(o, "starts", a);
	}
	if (r->has_front)
		front_json(s, sp, o);
	json_object_set_new(o, "evaluations", json_integer(sp->evaluations));
	json_object_set_new(o, "simulations", json_integer(sp->computed));
	return o;
}

/* The largest change of any factor between neighbouring speeds, as a
 * fraction of its range, of a schedule (n entries). */
static double max_change(const struct opt_problem *s, const struct opt_speed *sp,
			 int n)
{
	double m = 0;
	for (int j = 1; j < n; j++)
		for (int i = 0; i < s->n_var; i++) {
			double d = fabs(sp[j].r.best.x[i] - sp[j - 1].r.best.x[i]) /
				   (s->hi[i] - s->lo[i]);
			m = d > m ? d : m;
		}
	return m;
}

/* The smooth schedule: each speed's design and what it costs against the
 * speed's own optimum, in the objective's units (loss >= 0 is worse). */
static json_t *smooth_json(const struct opt_problem *s, const struct opt_result *res)
{
	json_t *o = json_object(), *a = json_array();
	int k = s->obj_metric[0], sg = opt_sign(s, 0);
	double total = 0;

	for (int j = 0; j < res->n_smooth; j++) {
		const struct opt_speed *sm = &res->smooth[j], *op = &res->speeds[j];
		double fs = sm->r.best.raw[k], fo = op->r.best.raw[k];
		json_t *e = json_object();
		json_object_set_new(e, "speed_kmh", json_real(sm->speed_kmh));
		json_object_set_new(e, "best", point_json(s, &sm->r.best, sm->speed_kmh, NULL,
							  opt_point_rel(sm, &sm->r.best)));
		json_object_set_new(e, "objective", json_real(fs));
		json_object_set_new(e, "optimum", json_real(fo));
		json_object_set_new(e, "loss", json_real(sg * (fs - fo)));
		json_object_set_new(e, "evaluations", json_integer(sm->evaluations));
		json_object_set_new(e, "simulations", json_integer(sm->computed));
		json_array_append_new(a, e);
		total += sg * (fs - fo);
	}
	json_object_set_new(o, "schedule_smoothing", json_real(s->smoothing));
	json_object_set_new(o, "speeds", a);
	json_object_set_new(o, "loss_mean", json_real(total / res->n_smooth));
	json_object_set_new(o, "max_change_fraction",
			    json_real(max_change(s, res->smooth, res->n_smooth)));
	json_object_set_new(o, "optimum_max_change_fraction",
			    json_real(max_change(s, res->speeds, res->n_speed)));
	return o;
}

/* An adapted design's reliability, read as its own solve (the objective
 * in case c) laid its outputs out. */
static void adapt_reliability(const struct opt_problem *s, int c,
			      const struct opt_adapt *a, json_t *x)
{
	struct opt_problem *q = xmalloc(sizeof(*q));

	opt_adapt_problem(s, c, q);
	json_object_set_new(x, "reliability", optimization_rel_json(q, &a->sp.r.best,
				    opt_point_rel(&a->sp, &a->sp.r.best)));
	free(q);
}

json_t *optimization_result_json(const struct opt_problem *s, const struct opt_result *res)
{
	json_t *o;

	if (res->per_speed) {
		json_t *a = json_array();
		for (int i = 0; i < res->n_speed; i++)
			json_array_append_new(a, speed_json(s, &res->speeds[i]));
		o = json_pack("{so}", "speeds", a);
		if (res->n_smooth > 0)
			json_object_set_new(o, "smooth_schedule", smooth_json(s, res));
	} else {
		o = speed_json(s, &res->speeds[0]);
	}
	if (res->n_adapt) {
		/* the passive design, each case's own optimum, what adapting
		 * gains (the objective read in each case) */
		json_t *ad = json_object(), *cs = json_array();
		char n[80];
		snprintf(n, sizeof(n), "%s%s", s->obj_max[0] ? "-" : "",
			 metric_names[s->obj_metric[0]]);
		json_object_set_new(ad, "objective", json_string(n));
		json_object_set_new(ad, "passive_design",
				    design_json(s, res->speeds[0].r.best.x));
		for (int c = 0; c < res->n_adapt; c++) {
			const struct opt_adapt *a = &res->adapt[c];
			json_t *x = json_object();
			json_object_set_new(x, "name", json_string(s->cases[c].name));
			const double *row = opt_point_cases(&a->sp, &a->sp.r.best);
			if (a->sp.r.has_best)
				json_object_set_new(x, "design", design_json(s, a->sp.r.best.x));
			if (a->sp.r.has_best && row)
				json_object_set_new(x, "cases", cases_json(s, a->sp.r.best.x, row));
			if (a->sp.r.has_best && s->n_rel)
				adapt_reliability(s, c, a, x);
			json_object_set_new(x, "own", json_real(a->own));
			json_object_set_new(x, "passive", json_real(a->passive));
			json_object_set_new(x, "gain", json_real(a->gain));
			json_object_set_new(x, "evaluations", json_integer(a->sp.evaluations));
			json_array_append_new(cs, x);
		}
		json_object_set_new(ad, "cases", cs);
		json_object_set_new(o, "adaptive", ad);
	}
	json_object_set_new(o, "algorithm", json_string(res->algo->name));
	json_object_set_new(o, "evaluations", json_integer(res->evaluations));
	json_object_set_new(o, "simulations", json_integer(res->computed));
	/* only with reliability constraints: the others' results stay */
	if (s->n_rel)
		json_object_set_new(o, "model_runs",
				    json_integer(optimization_rel_runs(s, res)));
	json_object_set_new(o, "wall_s", json_real(res->wall_s));
	return o;
}

/* The progress snapshot: {"best": point} or {"front": [points]}. */
json_t *optimization_snapshot_json(const struct opt_problem *s,
				   const void *snapshot)
{
	const struct opt_snapshot *sn = snapshot;

	/* during the search: the metrics it computes (issue 24) */
	if (sn->front)
		return json_pack("{so}", "front", points_json_as(s, sn->pts, sn->n, NAN, 1, NULL));
	return json_pack("{so}", "best", point_json_as(s, &sn->pts[0], NAN, 1, NULL, NULL));
}

/* A point's metrics in every load case ("cases", as the first point's
 * cases name them): each metric then valid, case by case; empty where a
 * run failed. */
static void csv_cases(struct csv *w, json_t *p, json_t *names)
{
	json_t *cs = json_object_get(p, "cases");

	for (size_t c = 0; c < json_array_size(names); c++) {
		json_t *m = json_object_get(json_array_get(cs, c), "metrics");
		for (int k = 0; metric_names[k]; k++) {
			json_t *v = json_is_object(m) ? json_object_get(m, metric_names[k]) : NULL;
			if (v)
				csv_num(w, json_number_value(v));
			else
				csv_empty(w);
		}
		csv_num(w, json_is_true(json_object_get(json_array_get(cs, c), "valid")));
	}
}

/* Reliability constraint k's verified P and interval (empty where the
 * point has none). */
static void csv_rel(struct csv *w, json_t *p, size_t n_rel)
{
	json_t *a = json_object_get(p, "reliability");

	for (size_t k = 0; k < n_rel; k++) {
		json_t *o = json_array_get(a, k), *ci = json_object_get(o, "ci95");
		json_t *v[3] = {json_object_get(o, "p"), json_array_get(ci, 0),
				json_array_get(ci, 1)};
		for (int q = 0; q < 3; q++)
			if (json_is_number(v[q]))
				csv_num(w, json_number_value(v[q]));
			else
				csv_empty(w);
	}
}

/* The rows of one speed: its front, or its best point (names: the load
 * cases' columns, an empty array without; n_rel: the reliability
 * constraints'). */
static void csv_points(struct csv *w, json_t *one, const char *const *vars, int nv,
		       json_t *names, size_t n_rel)
{
	json_t *pts = json_object_get(one, "front");
	double speed = json_number_value(json_object_get(one, "speed_kmh"));

	if (pts)
		json_incref(pts);
	else
		pts = json_pack("[O]", json_object_get(one, "best"));
	for (size_t i = 0; i < json_array_size(pts); i++) {
		json_t *p = json_array_get(pts, i);
		json_t *d = json_object_get(p, "design"), *m = json_object_get(p, "metrics");
		csv_num(w, speed);
		for (int k = 0; k < nv; k++)
			csv_num(w, json_number_value(json_object_get(d, vars[k])));
		for (int k = 0; metric_names[k]; k++) {
			json_t *v = m ? json_object_get(m, metric_names[k]) : NULL;
			if (v)
				csv_num(w, json_number_value(v));
			else
				csv_empty(w);
		}
		csv_num(w, json_is_true(json_object_get(p, "valid")));
		csv_num(w, json_is_true(json_object_get(p, "feasible")));
		csv_cases(w, p, names);
		csv_rel(w, p, n_rel);
		csv_end_row(w);
	}
	json_decref(pts);
}

char *optimization_result_csv(json_t *result)
{
	json_t *speeds = json_object_get(result, "speeds"), *one, *d, *v;
	const char *vars[OPTIM_MAX_VAR], *key;
	struct strbuf sb = STRBUF_INIT;
	struct csv w;
	int nv = 0;

	csv_init(&w, &sb);
	one = speeds ? json_array_get(speeds, 0) : result;
	/* the columns are the first point's design variables */
	v = json_object_get(one, "front");
	json_t *first = v ? json_array_get(v, 0) : json_object_get(one, "best");
	d = json_object_get(first, "design");
	json_object_foreach(d, key, v) {
		if (nv < OPTIM_MAX_VAR)
			vars[nv++] = key;
	}
	/* with load cases, each case's metrics after the worst case's:
	 * "hic15@FW56", ..., "valid@FW56" */
	json_t *names = json_array(), *cs = json_object_get(first, "cases");
	for (size_t c = 0; c < json_array_size(cs); c++)
		json_array_append(names, json_object_get(json_array_get(cs, c), "name"));
	csv_str(&w, "speed_kmh");
	for (int k = 0; k < nv; k++)
		csv_str(&w, vars[k]);
	for (int k = 0; metric_names[k]; k++)
		csv_str(&w, metric_names[k]);
	csv_str(&w, "valid");
	csv_str(&w, "feasible");
	for (size_t c = 0; c < json_array_size(names); c++) {
		const char *cn = json_string_value(json_array_get(names, c));
		char col[128];
		for (int k = 0; metric_names[k]; k++) {
			snprintf(col, sizeof(col), "%s@%s", metric_names[k], cn ? cn : "");
			csv_str(&w, col);
		}
		snprintf(col, sizeof(col), "valid@%s", cn ? cn : "");
		csv_str(&w, col);
	}
	/* reliability constraints: "p@constraints[j]", its interval's ends */
	size_t n_rel = json_array_size(json_object_get(first, "reliability"));
	for (size_t k = 0; k < n_rel; k++) {
		static const char *const pre[3] = {"p", "p_lo", "p_hi"};
		json_int_t j = json_integer_value(json_object_get(json_array_get(
				json_object_get(first, "reliability"), k), "constraint"));
		char col[64];
		for (int q = 0; q < 3; q++) {
			snprintf(col, sizeof(col), "%s@constraints[%lld]", pre[q], (long long)j);
			csv_str(&w, col);
		}
	}
	csv_end_row(&w);
	if (!speeds)
		csv_points(&w, result, vars, nv, names, n_rel);
	for (size_t i = 0; speeds && i < json_array_size(speeds); i++)
		csv_points(&w, json_array_get(speeds, i), vars, nv, names, n_rel);
	json_decref(names);
	return strbuf_detach(&sb, NULL);
}
