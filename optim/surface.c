/*
 * This file contains what every surface of surface.h shares: the
 * statistics, the polynomials' k-fold refits, the "auto" choice and the
 * trust flags (the folds and the bordered cross-validation, which
 * kriging.c and rbf.c call, are in surface_cv.c).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "dense.h"
#include "rng.h"
#include "surface.h"

static const char *const kind_names[] = {
	[SURF_LINEAR] = "linear",
	[SURF_QUADRATIC] = "quadratic",
	[SURF_KRIGING] = "kriging",
	[SURF_RBF] = "rbf",
	[SURF_AUTO] = "auto",
};

const char *surf_kind_name(enum surf_kind k)
{
	return k >= 0 && k <= SURF_AUTO ? kind_names[k] : "";
}

int surf_kind_find(const char *name)
{
	for (int k = 0; k <= SURF_AUTO; k++)
		if (strcmp(kind_names[k], name) == 0)
			return k;
	return -1;
}

void surf_opts_init(struct surf_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->trend = SURF_TREND_CONSTANT;
	o->nugget = 1e-10;
	o->restarts = 5;
	o->kernel = SURF_CUBIC;
	o->kfold = 5;
	o->seed = 1;
	o->lo = -INFINITY;
	o->hi = INFINITY;
}

/* r2, rmse, press, r2_pred, r2_kfold from the residuals. */
static void cv_stats(struct surface *s, const double *y, const double *res,
		     const double *loo, const double *kf)
{
	double mean = 0, sst = 0, sse = 0, press = 0, pk = 0;
	int N = s->N;

	for (int i = 0; i < N; i++)
		mean += y[i] / N;
	for (int i = 0; i < N; i++) {
		sst += (y[i] - mean) * (y[i] - mean);
		sse += res[i] * res[i];
		press += loo[i] * loo[i];
		pk += kf[i] * kf[i];
	}
	s->rmse = sqrt(sse / N);
	s->press = press;
	s->press_kfold = pk;
	s->r2 = sst > 0 ? 1 - sse / sst : NAN;
	s->r2_pred = sst > 0 ? 1 - press / sst : NAN;
	s->r2_kfold = sst > 0 ? 1 - pk / sst : NAN;
}

/* k-fold residuals of a polynomial: refitted without each fold. */
static void rsm_kfold(enum doe_model m, int n, int N, const double *u,
		      const double *y, const int *fold, int k, double *kf)
{
	double *ut = xmalloc(sizeof(double) * N * n), *yt = xmalloc(sizeof(double) * N);

	for (int f = 0; f < k; f++) {
		struct rsm_fit fit;
		struct err e;
		int m2 = 0, ok;
		for (int i = 0; i < N; i++)
			if (fold[i] != f) {
				memcpy(ut + (size_t)m2 * n, u + (size_t)i * n, sizeof(double) * n);
				yt[m2++] = y[i];
			}
		ok = rsm_fit(m, n, m2, ut, yt, &fit, &e) == 0;
		for (int i = 0; i < N; i++)
			if (fold[i] == f)
				kf[i] = ok ? y[i] - rsm_predict(&fit, u + (size_t)i * n) : NAN;
	}
	free(ut);
	free(yt);
}

static int fit_one(enum surf_kind k, struct surface *s, const double *y,
		   const struct surf_opts *o, const int *fold, int nf,
		   struct err *e)
{
	int n = s->n, N = s->N, rc = -1;
	double *loo = xmalloc(sizeof(double) * N), *kf = xmalloc(sizeof(double) * N);
	double *res = xmalloc(sizeof(double) * N);

	s->kind = k;
	s->note[0] = 0;
	if (k == SURF_LINEAR || k == SURF_QUADRATIC) {
		enum doe_model m = k == SURF_LINEAR ? DOE_LINEAR : DOE_QUADRATIC;
		if (rsm_fit(m, n, N, s->u, y, &s->rsm, e))
			goto out;
		rsm_kfold(m, n, N, s->u, y, fold, nf, kf);
		for (int i = 0; i < N; i++)
			res[i] = loo[i] = 0;
		cv_stats(s, y, res, loo, kf);
		s->r2 = s->rsm.r2;
		s->rmse = s->rsm.rmse;
		s->press = s->rsm.press;
		s->r2_pred = s->rsm.r2_pred;
	} else {
		if (k == SURF_KRIGING
		    ? krig_fit(n, N, s->u, y, o, fold, nf, &s->krig, loo, kf,
			       s->note, sizeof(s->note), e)
		    : rbf_fit(n, N, s->u, y, o, fold, nf, &s->rbf, loo, kf,
			      s->note, sizeof(s->note), e))
			goto out;
		for (int i = 0; i < N; i++)
			res[i] = y[i] - surf_predict(s, s->u + (size_t)i * n, NULL);
		cv_stats(s, y, res, loo, kf);
	}
	rc = 0;
out:
	free(loo);
	free(kf);
	free(res);
	return rc;
}

static void release_parts(struct surface *s)
{
	krig_release(&s->krig);
	rbf_release(&s->rbf);
}

/* The responses' range and deviation, and near_max: the largest
 * distance from a design point to its nearest neighbour. */
static void design_stats(struct surface *s, const double *y)
{
	int n = s->n, N = s->N;
	const double *u = s->u;
	double mean = 0;

	s->ymin = INFINITY;
	s->ymax = -INFINITY;
	for (int i = 0; i < N; i++) {
		s->ymin = fmin(s->ymin, y[i]);
		s->ymax = fmax(s->ymax, y[i]);
		mean += y[i] / N;
	}
	for (int i = 0; i < N; i++)
		s->ysd += (y[i] - mean) * (y[i] - mean) / N;
	s->ysd = sqrt(s->ysd);
	for (int i = 0; i < N; i++) {
		double dmin = INFINITY;
		for (int j = 0; j < N; j++) {
			double d = 0;
			if (j == i)
				continue;
			for (int q = 0; q < n; q++)
				d += pow(u[(size_t)i * n + q] - u[(size_t)j * n + q], 2);
			if (d > 0)
				dmin = fmin(dmin, d);
		}
		if (isfinite(dmin))
			s->near_max = fmax(s->near_max, sqrt(dmin));
	}
}

/* "auto": every kind fitted, the highest leave-one-out predicted R^2
 * kept (ties to the earlier kind).  0, or -1 when none fitted. */
static int fit_auto(struct surface *s, const double *y,
		    const struct surf_opts *o, const int *fold, int nf,
		    struct err *e)
{
	struct surface t;
	double best = -INFINITY;
	int have = 0;

	for (int c = 0; c < SURF_AUTO; c++) {
		struct err ec;
		t = *s;
		memset(&t.krig, 0, sizeof(t.krig));
		memset(&t.rbf, 0, sizeof(t.rbf));
		if (fit_one(c, &t, y, o, fold, nf, have ? &ec : e)) {
			release_parts(&t);
			continue;
		}
		s->candidate_r2_pred[c] = t.r2_pred;
		if (!have || t.r2_pred > best || (isnan(best) && !isnan(t.r2_pred))) {
			double cand[SURF_AUTO];
			memcpy(cand, s->candidate_r2_pred, sizeof(cand));
			if (have)
				release_parts(s);
			*s = t;
			memcpy(s->candidate_r2_pred, cand, sizeof(cand));
			best = t.r2_pred;
			have = 1;
		} else {
			release_parts(&t);
		}
	}
	if (have)
		err_clear(e);
	return have ? 0 : -1;
}

int surf_fit(enum surf_kind k, int n, int N, const double *u, const double *y,
	     const struct surf_opts *o, struct surface *s, struct err *e)
{
	int *fold = NULL, nf, rc;

	memset(s, 0, sizeof(*s));
	s->n = n;
	s->N = N;
	s->lo = o->lo;
	s->hi = o->hi;
	for (int c = 0; c < SURF_AUTO; c++)
		s->candidate_r2_pred[c] = NAN;
	if (N < 2)
		return err_set(e, ERR_UNUSABLE, "%d points cannot fit a surface", N);
	for (int i = 0; i < N; i++)
		if (!isfinite(y[i]))
			return err_set(e, ERR_BAD_INPUT, "response %d is not finite", i);
	s->u = xmalloc(sizeof(double) * N * n);
	memcpy(s->u, u, sizeof(double) * N * n);
	design_stats(s, y);
	nf = o->kfold < 2 ? 2 : o->kfold > N ? N : o->kfold;
	s->kfold = nf;
	fold = xmalloc(sizeof(int) * N);
	surf_folds(N, nf, o->seed, fold);
	rc = k != SURF_AUTO ? fit_one(k, s, y, o, fold, nf, e)
			    : fit_auto(s, y, o, fold, nf, e);
	free(fold);
	return rc;
}

double surf_predict(const struct surface *s, const double *u, double *sd)
{
	if (sd)
		*sd = NAN;
	switch (s->kind) {
	case SURF_KRIGING:
		return krig_predict(&s->krig, u, sd);
	case SURF_RBF:
		return rbf_predict(&s->rbf, u);
	default:
		return rsm_predict(&s->rsm, u);
	}
}

unsigned surf_trust(const struct surface *s, const double *u, double y,
		    double sd)
{
	unsigned flags = 0;
	double dmin = INFINITY;

	if (y < s->lo || y > s->hi)
		flags |= SURF_OUT_OF_RANGE;
	for (int i = 0; i < s->N; i++) {
		double d = 0;
		for (int q = 0; q < s->n; q++)
			d += pow(u[q] - s->u[(size_t)i * s->n + q], 2);
		dmin = fmin(dmin, d);
	}
	if (s->near_max > 0 && sqrt(dmin) > 2 * s->near_max)
		flags |= SURF_FAR;
	for (int q = 0; q < s->n; q++) {
		double lo = INFINITY, hi = -INFINITY, w;
		for (int i = 0; i < s->N; i++) {
			lo = fmin(lo, s->u[(size_t)i * s->n + q]);
			hi = fmax(hi, s->u[(size_t)i * s->n + q]);
		}
		w = hi - lo;
		if (u[q] < lo - 0.1 * w || u[q] > hi + 0.1 * w)
			flags |= SURF_FAR;
	}
	if (isfinite(sd) && s->ysd > 0 && sd > 0.5 * s->ysd)
		flags |= SURF_UNCERTAIN;
	return flags;
}

void surf_release(struct surface *s)
{
	release_parts(s);
	free(s->u);
	s->u = NULL;
}
