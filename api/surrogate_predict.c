/*
 * This file contains the predictions of a finished surrogate study's
 * kriging or RBF surface at given points (api/surrogate_predict.h): the
 * request checked, the surface rebuilt from the result's design,
 * responses, region and hyperparameters (optim/surface.h with theta
 * held, so no likelihood search), and the answer encoded.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "budget.h"
#include "surrogate_predict.h"
#include "../optim/doe.h"
#include "../optim/surface.h"

/* The variables of the surface: the region's names and bounds. */
struct pvars {
	int n;
	const char *name[DOE_MAX_VAR];
	double lo[DOE_MAX_VAR], hi[DOE_MAX_VAR];
};

/* What the request names: the stage (the study, or one iteration of a
 * sequential one), its fit of the metric, and the surface's variables. */
struct pwant {
	json_t *stage, *fit;
	const char *metric;
	int iteration;              /* 0: a one-stage study */
	enum surf_kind kind;
	struct pvars v;
};

static json_t *num(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

static int only_keys(json_t *body, struct err *e)
{
	const char *k;
	json_t *v;

	if (!json_is_object(body))
		return err_field(e, ERR_BAD_INPUT, "", "a prediction request must be a "
				 "JSON object {\"metric\", \"points\", \"iteration\"}");
	json_object_foreach(body, k, v)
		if (strcmp(k, "metric") && strcmp(k, "points") && strcmp(k, "iteration"))
			return err_field(e, ERR_BAD_INPUT, k, "unknown key '%.60s' (a "
					 "prediction request takes metric, points, "
					 "iteration)", k);
	return 0;
}

/* The stage: a sequential study's iteration (default its answer's),
 * else the study itself. */
static int find_stage(json_t *res, json_t *body, struct pwant *w, struct err *e)
{
	json_t *its = json_object_get(res, "iterations"), *it = json_object_get(body, "iteration");
	long n = (long)json_array_size(its), k;

	if (!json_is_array(its)) {
		if (it)
			return err_field(e, ERR_UNUSABLE, "iteration", "'iteration': this "
					 "study has one stage, not iterations");
		w->stage = res;
		return 0;
	}
	if (it && !json_is_integer(it))
		return err_field(e, ERR_BAD_INPUT, "iteration", "'iteration' must be an "
				 "integer");
	k = it ? (long)json_integer_value(it) :
	    (long)json_integer_value(json_object_get(res, "best_iteration"));
	if (k < 1 || k > n)
		return err_field(e, ERR_UNUSABLE, "iteration", "'iteration' must be in "
				 "[1, %ld], got %ld", n, k);
	w->stage = json_array_get(its, (size_t)(k - 1));
	w->iteration = (int)k;
	return 0;
}

/* The metric's fit: kriging or RBF with the prediction's region. */
static int find_fit(json_t *body, struct pwant *w, struct err *e)
{
	json_t *m = json_object_get(body, "metric"), *fits = json_object_get(w->stage, "fit");
	json_t *reg, *b;
	const char *s, *k;

	if (!json_is_string(m))
		return err_field(e, ERR_BAD_INPUT, "metric", "'metric' must be the name "
				 "of a fitted response (a key of the result's fit)");
	w->metric = json_string_value(m);
	w->fit = json_object_get(fits, w->metric);
	if (!w->fit)
		return err_field(e, ERR_UNUSABLE, "metric", "'metric': '%.60s' is not a "
				 "fitted response of this study", w->metric);
	s = json_string_value(json_object_get(w->fit, "surface"));
	reg = json_object_get(json_object_get(w->fit, "prediction"), "region");
	w->kind = s && !strcmp(s, "kriging") ? SURF_KRIGING : s && !strcmp(s, "rbf") ? SURF_RBF : SURF_AUTO;
	if (w->kind == SURF_AUTO || !json_is_object(reg))
		return err_field(e, ERR_UNUSABLE, "metric", "'metric': the '%.60s' "
				 "surface is %s (predictions here are for kriging and RBF "
				 "surfaces through an optimum; a polynomial is its "
				 "coefficients)", w->metric, s ? s : "a polynomial");
	json_object_foreach(reg, k, b) {
		if (w->v.n == DOE_MAX_VAR || !json_is_number(json_array_get(b, 0)) ||
		    !json_is_number(json_array_get(b, 1)))
			return err_set(e, ERR_INTERNAL, "the stored region is not readable");
		w->v.name[w->v.n] = k;
		w->v.lo[w->v.n] = json_number_value(json_array_get(b, 0));
		w->v.hi[w->v.n++] = json_number_value(json_array_get(b, 1));
	}
	return 0;
}

/* The design's coded points that ran and their responses of the metric
 * (u: N * n, y: N); the count, or -1 with e. */
static int design_of(const struct pwant *w, double *u, double *y, struct err *e)
{
	json_t *d = json_object_get(w->stage, "design"), *r = json_object_get(w->stage, "responses");
	int m = 0, n = w->v.n;
	double x[DOE_MAX_VAR];

	if (!json_is_array(d) || json_array_size(d) != json_array_size(r) ||
	    json_array_size(d) > DOE_MAX_POINTS)
		return err_set(e, ERR_INTERNAL, "the stored design is not readable");
	for (size_t k = 0; k < json_array_size(d); k++) {
		json_t *rk = json_array_get(r, k), *yk;
		if (json_is_null(rk))
			continue;       /* a failed point: not in the fit */
		yk = json_object_get(rk, w->metric);
		for (int i = 0; i < n; i++) {
			json_t *xi = json_object_get(json_array_get(d, k), w->v.name[i]);
			if (!json_is_number(xi))
				return err_set(e, ERR_INTERNAL, "the stored design is not readable");
			x[i] = json_number_value(xi);
		}
		if (!json_is_number(yk))
			return err_set(e, ERR_INTERNAL, "design point %zu has no '%.60s'",
				       k, w->metric);
		doe_encode(n, 1, w->v.lo, w->v.hi, x, u + (size_t)m * n);
		y[m++] = json_number_value(yk);
	}
	return m;
}

/* The fit's hyperparameters into o (theta into theta[n]). */
static int hyper_of(const struct pwant *w, struct surf_opts *o, double *theta,
		    struct err *e)
{
	json_t *f = w->fit;
	const char *s;

	surf_opts_init(o);
	o->lo = -INFINITY;
	o->hi = INFINITY;
	if (w->kind == SURF_RBF) {
		s = json_string_value(json_object_get(f, "kernel"));
		o->kernel = s && !strcmp(s, "thin-plate") ? SURF_THIN_PLATE : SURF_CUBIC;
		return 0;
	}
	for (int i = 0; i < w->v.n; i++) {
		json_t *t = json_object_get(json_object_get(f, "theta"), w->v.name[i]);
		if (!json_is_number(t) || !(json_number_value(t) > 0))
			return err_set(e, ERR_INTERNAL, "the stored fit has no theta of '%.60s'",
				       w->v.name[i]);
		theta[i] = json_number_value(t);
	}
	o->theta = theta;
	o->nugget = json_is_number(json_object_get(f, "nugget")) ?
		    json_number_value(json_object_get(f, "nugget")) : 0;
	s = json_string_value(json_object_get(f, "trend"));
	o->trend = s && !strcmp(s, "linear") ? SURF_TREND_LINEAR : SURF_TREND_CONSTANT;
	s = json_string_value(json_object_get(f, "correlation"));
	o->corr = s && !strcmp(s, "matern52") ? SURF_MATERN52 : SURF_GAUSSIAN;
	return 0;
}

/* The surface rebuilt from the stage; 0 or -1 with e (sf released by
 * the caller either way). */
static int rebuild(const struct pwant *w, struct surface *sf, struct err *e)
{
	size_t N = json_array_size(json_object_get(w->stage, "design"));
	double *u = xmalloc(sizeof(double) * (N ? N : 1) * w->v.n);
	double *y = xmalloc(sizeof(double) * (N ? N : 1)), theta[DOE_MAX_VAR];
	struct surf_opts o;
	int m = design_of(w, u, y, e), rc = -1;

	memset(sf, 0, sizeof(*sf));
	if (m >= 0 && hyper_of(w, &o, theta, e) == 0) {
		rc = surf_fit(w->kind, w->v.n, m, u, y, &o, sf, e);
		if (rc)
			e->status = ERR_INTERNAL;   /* the study fitted it */
	}
	free(u);
	free(y);
	return rc;
}

/* Point i: every variable once, a number inside the region. */
static int read_point(json_t *p, size_t i, const struct pvars *v, double *x,
		      struct err *e)
{
	char f[160];
	const char *k;
	json_t *val;

	snprintf(f, sizeof(f), "points[%zu]", i);
	if (!json_is_object(p))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be an object {VAR: "
				 "value} naming each variable", f);
	json_object_foreach(p, k, val) {
		int known = 0;
		for (int j = 0; j < v->n; j++)
			known |= !strcmp(k, v->name[j]);
		snprintf(f, sizeof(f), "points[%zu].%.60s", i, k);
		if (!known)
			return err_field(e, ERR_BAD_INPUT, f, "'%s': not a variable of "
					 "the surface", f);
	}
	for (int j = 0; j < v->n; j++) {
		double w = v->hi[j] - v->lo[j], t;
		snprintf(f, sizeof(f), "points[%zu].%.60s", i, v->name[j]);
		val = json_object_get(p, v->name[j]);
		if (!json_is_number(val))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a number "
					 "(every point names each variable)", f);
		t = json_number_value(val);
		if (!(t >= v->lo[j] - 1e-9 * w && t <= v->hi[j] + 1e-9 * w))
			return err_field(e, ERR_UNUSABLE, f, "'%s' must be in the "
					 "surface's region [%.10g, %.10g], got %.10g", f,
					 v->lo[j], v->hi[j], t);
		x[j] = t;
	}
	return 0;
}

/* The points (n * v->n, malloc'd) and their count, or -1 with e. */
static long read_points(json_t *body, const struct pvars *v, double **x,
			struct err *e)
{
	json_t *pts = json_object_get(body, "points");
	size_t n = json_array_size(pts);

	if (!json_is_array(pts) || !n)
		return err_field(e, ERR_BAD_INPUT, "points", "'points' must be a "
				 "non-empty array of {VAR: value}");
	if (budget_check(BUDGET_PREDICT_POINTS, "points", (double)n, e))
		return -1;
	*x = xmalloc(sizeof(double) * n * v->n);
	for (size_t i = 0; i < n; i++)
		if (read_point(json_array_get(pts, i), i, v, *x + i * v->n, e)) {
			free(*x);
			*x = NULL;
			return -1;
		}
	return (long)n;
}

static json_t *answer(const struct pwant *w, const struct surface *sf,
		      const double *x, long np)
{
	json_t *mean = json_array(), *sd = w->kind == SURF_KRIGING ? json_array() : NULL;
	json_t *o = json_pack("{ssss}", "metric", w->metric, "surface",
			      surf_kind_name(w->kind));
	double u[DOE_MAX_VAR];

	if (w->iteration)
		json_object_set_new(o, "iteration", json_integer(w->iteration));
	json_object_set_new(o, "points", json_integer(np));
	for (long i = 0; i < np; i++) {
		double s = NAN, y;
		doe_encode(w->v.n, 1, w->v.lo, w->v.hi, x + (size_t)i * w->v.n, u);
		y = surf_predict(sf, u, &s);
		json_array_append_new(mean, num(y));
		if (sd)
			json_array_append_new(sd, num(s));
	}
	json_object_set_new(o, "mean", mean);
	if (sd)
		json_object_set_new(o, "sd", sd);
	return o;
}

json_t *surrogate_predict(json_t *result, json_t *body, struct err *e)
{
	struct pwant w;
	struct surface sf;
	double *x = NULL;
	long np;
	json_t *o = NULL;

	memset(&w, 0, sizeof(w));
	if (only_keys(body, e) || find_stage(result, body, &w, e) ||
	    find_fit(body, &w, e))
		return NULL;
	if ((np = read_points(body, &w.v, &x, e)) < 0)
		return NULL;
	if (rebuild(&w, &sf, e) == 0)
		o = answer(&w, &sf, x, np);
	surf_release(&sf);
	free(x);
	return o;
}
