/*
 * This file contains the kriging surface of surface.h: the correlation
 * matrix and its guarded Cholesky factor, the concentrated likelihood
 * maximised by NLopt's BOBYQA from several starts, the prediction with
 * its variance, and the cross-validation residuals through the bordered
 * inverse (surf_cv_bordered).
 *
 * The squared coordinate differences of every pair of design points are
 * computed once (N (N - 1) / 2 * n doubles), so one likelihood costs the
 * N^2 n exponentials of K, its Cholesky factor (N^3 / 3 flops) and p + 1
 * triangular solves.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <nlopt.h>
#include "dense.h"
#include "rng.h"
#include "surface.h"

#define LOG_THETA_LO (-2.0)
#define LOG_THETA_HI 2.0
#define LOG_NUG_LO (-8.0)
#define LOG_NUG_HI 0.0
#define MIN_PIVOT 1e-12
#define JITTER_MAX 1e-4

struct kctx {
	int n, N, p, dim, est_nug;
	enum surf_trend trend;
	enum surf_corr corr;
	const double *u, *ys;
	double nugget;          /* fixed nugget (est_nug 0) */
	double *d2;             /* pair (i > j) at ((i (i - 1)) / 2 + j) * n */
	double *k;              /* N x N: K, then its factor */
	double *kif;            /* N x p */
	double *kiy;            /* N */
	double *col;            /* N scratch */
	double a[(1 + DOE_MAX_VAR) * (1 + DOE_MAX_VAR)];
	double b[1 + DOE_MAX_VAR], beta[1 + DOE_MAX_VAR];
	double jitter, sigma2;
	int evals;
};

/* The correlation at weighted squared distance s = sum theta_k d_k^2. */
static double corr(enum surf_corr k, double s)
{
	if (k == SURF_MATERN52) {
		double d = sqrt(5 * s);
		return (1 + d + d * d / 3) * exp(-d);
	}
	return exp(-s);
}

static void trend_row(enum surf_trend t, int n, const double *u, double *f)
{
	f[0] = 1;
	if (t == SURF_TREND_LINEAR)
		for (int k = 0; k < n; k++)
			f[1 + k] = u[k];
}

/* K for theta and nugget, factored; the smallest jitter of the ladder
 * that lets Cholesky pass into c->jitter.  0 or -1. */
static int kfactor(struct kctx *c, const double *theta, double nug)
{
	int N = c->N, n = c->n;

	for (double jit = 0; jit <= JITTER_MAX * 1.0001;
	     jit = jit == 0 ? 1e-12 : jit * 10) {
		for (int i = 0; i < N; i++) {
			double *ri = c->k + (size_t)i * N;
			const double *d = c->d2 + (size_t)i * (i - 1) / 2 * n;
			for (int j = 0; j < i; j++, d += n) {
				double s = 0;
				for (int q = 0; q < n; q++)
					s += theta[q] * d[q];
				ri[j] = corr(c->corr, s);
			}
			ri[i] = 1 + nug + jit;
		}
		if (dense_chol(c->k, N, MIN_PIVOT) == 0) {
			c->jitter = jit;
			return 0;
		}
	}
	return -1;
}

/* From the factor: K^-1 F, K^-1 y, beta and sigma^2.  0 or -1. */
static int ksolve(struct kctx *c)
{
	int N = c->N, p = c->p;
	double f[1 + DOE_MAX_VAR], yky = 0, by = 0;

	for (int j = 0; j < p; j++) {
		for (int i = 0; i < N; i++)
			c->col[i] = j == 0 ? 1 : c->u[(size_t)i * c->n + j - 1];
		dense_chol_solve(c->k, N, c->col);
		for (int i = 0; i < N; i++)
			c->kif[(size_t)i * p + j] = c->col[i];
	}
	memcpy(c->kiy, c->ys, sizeof(double) * N);
	dense_chol_solve(c->k, N, c->kiy);
	memset(c->a, 0, sizeof(c->a));
	memset(c->b, 0, sizeof(c->b));
	for (int i = 0; i < N; i++) {
		trend_row(c->trend, c->n, c->u + (size_t)i * c->n, f);
		for (int r = 0; r < p; r++) {
			for (int s = 0; s < p; s++)
				c->a[r * p + s] += f[r] * c->kif[(size_t)i * p + s];
			c->b[r] += f[r] * c->kiy[i];
		}
		yky += c->ys[i] * c->kiy[i];
	}
	if (dense_chol(c->a, p, 1e-300))
		return -1;
	memcpy(c->beta, c->b, sizeof(double) * p);
	dense_chol_solve(c->a, p, c->beta);
	for (int r = 0; r < p; r++)
		by += c->b[r] * c->beta[r];
	c->sigma2 = (yky - by) / N;
	if (!(c->sigma2 > 0) || !isfinite(c->sigma2))
		c->sigma2 = 1e-300;
	return 0;
}

static void unpack(const struct kctx *c, const double *x, double *theta,
		   double *nug)
{
	for (int q = 0; q < c->n; q++)
		theta[q] = pow(10, x[q]);
	*nug = c->est_nug ? pow(10, x[c->n]) : c->nugget;
}

/* The negative concentrated log likelihood (NLopt minimises). */
static double neg_loglik(unsigned dim, const double *x, double *grad,
			 void *data)
{
	struct kctx *c = data;
	double theta[DOE_MAX_VAR], nug, s;

	(void)dim;
	(void)grad;
	c->evals++;
	unpack(c, x, theta, &nug);
	if (kfactor(c, theta, nug) || ksolve(c))
		return 1e300;
	s = 0.5 * c->N * log(c->sigma2);
	for (int i = 0; i < c->N; i++)
		s += log(c->k[(size_t)i * c->N + i]);
	return isfinite(s) ? s : 1e300;
}

/* The first pair of coinciding points into *a, *b; 0 if none. */
static int find_duplicate(int n, int N, const double *d2, int *a, int *b)
{
	for (int i = 1; i < N; i++)
		for (int j = 0; j < i; j++) {
			const double *d = d2 + ((size_t)i * (i - 1) / 2 + j) * n;
			double s = 0;
			for (int q = 0; q < n; q++)
				s += d[q];
			if (s < 1e-24) {
				*a = j;
				*b = i;
				return 1;
			}
		}
	return 0;
}

/* theta (and the nugget) by maximum likelihood into best[dim]. */
static void krig_search(struct kctx *c, int restarts, uint64_t seed,
			double *best)
{
	double lo[DOE_MAX_VAR + 1], hi[DOE_MAX_VAR + 1], x[DOE_MAX_VAR + 1];
	double fbest = INFINITY;
	struct rng r;
	nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, (unsigned)c->dim);

	for (int q = 0; q < c->dim; q++) {
		lo[q] = q < c->n ? LOG_THETA_LO : LOG_NUG_LO;
		hi[q] = q < c->n ? LOG_THETA_HI : LOG_NUG_HI;
	}
	nlopt_set_lower_bounds(opt, lo);
	nlopt_set_upper_bounds(opt, hi);
	nlopt_set_min_objective(opt, neg_loglik, c);
	nlopt_set_xtol_abs1(opt, 1e-3);
	nlopt_set_ftol_abs(opt, 1e-7);
	nlopt_set_maxeval(opt, 40 * c->dim + 80);
	nlopt_set_initial_step1(opt, 0.5);
	rng_init(&r, seed, 0x6b726967, 0);
	for (int s = 0; s < restarts; s++) {
		double f = INFINITY;
		for (int q = 0; q < c->dim; q++)
			x[q] = s == 0 ? (q < c->n ? 0 : -6)
				      : lo[q] + (hi[q] - lo[q]) * rng_uniform(&r);
		nlopt_optimize(opt, x, &f);
		if (f < fbest) {
			fbest = f;
			memcpy(best, x, sizeof(double) * c->dim);
		}
	}
	nlopt_destroy(opt);
	if (!isfinite(fbest) || fbest >= 1e300)
		for (int q = 0; q < c->dim; q++)
			best[q] = q < c->n ? 0 : -6;
}

/* Q = K^-1 - K^-1 F (F' K^-1 F)^-1 F' K^-1 into q (N x N). */
static void krig_q(const struct kctx *c, double *q)
{
	int N = c->N, p = c->p;
	double z[1 + DOE_MAX_VAR];

	for (int j = 0; j < N; j++) {
		memset(c->col, 0, sizeof(double) * N);
		c->col[j] = 1;
		dense_chol_solve(c->k, N, c->col);
		for (int i = 0; i < N; i++)
			q[(size_t)i * N + j] = c->col[i];
	}
	for (int i = 0; i < N; i++) {
		memcpy(z, c->kif + (size_t)i * p, sizeof(double) * p);
		dense_chol_solve(c->a, p, z);
		for (int j = 0; j < N; j++) {
			double s = 0;
			for (int r = 0; r < p; r++)
				s += c->kif[(size_t)j * p + r] * z[r];
			q[(size_t)i * N + j] -= s;
		}
	}
}

/* The responses standardised into c->ys (f->ymean, f->ysd), the pair
 * distances, the work arrays, and the nugget: fixed, or estimated when
 * asked or when design points coincide (said in note). */
static void krig_setup(struct kctx *c, struct krig_fit *f, const double *u,
		       const double *y, const struct surf_opts *o, char *note,
		       int note_size)
{
	int n = c->n, N = c->N, da, db;
	double *ys = xmalloc(sizeof(double) * N);

	for (int i = 0; i < N; i++)
		f->ymean += y[i] / N;
	for (int i = 0; i < N; i++)
		f->ysd += (y[i] - f->ymean) * (y[i] - f->ymean) / N;
	f->ysd = f->ysd > 0 ? sqrt(f->ysd) : 1;
	for (int i = 0; i < N; i++)
		ys[i] = (y[i] - f->ymean) / f->ysd;
	c->u = u;
	c->ys = ys;
	c->d2 = xmalloc(sizeof(double) * ((size_t)N * (N - 1) / 2 * n + 1));
	for (int i = 1; i < N; i++)
		for (int j = 0; j < i; j++)
			for (int t = 0; t < n; t++) {
				double d = u[(size_t)i * n + t] - u[(size_t)j * n + t];
				c->d2[((size_t)i * (i - 1) / 2 + j) * n + t] = d * d;
			}
	c->k = xmalloc(sizeof(double) * N * N);
	c->kif = xmalloc(sizeof(double) * N * c->p);
	c->kiy = xmalloc(sizeof(double) * N);
	c->col = xmalloc(sizeof(double) * N);
	c->nugget = o->nugget;
	c->est_nug = o->nugget < 0;
	if (!c->est_nug && !o->theta && o->nugget < 1e-6 &&
	    find_duplicate(n, N, c->d2, &da, &db)) {
		c->est_nug = 1;
		snprintf(note, note_size, "design points %d and %d coincide: "
			 "the nugget is estimated", da, db);
	}
	c->dim = n + c->est_nug;
}

/* The fitted parts from the final factor of c into f (which takes K's
 * factor and K^-1 F), and the cross-validation residuals. */
static void krig_store(struct kctx *c, struct krig_fit *f, const double *best,
		       const int *fold, int k, double *loo, double *kf)
{
	int N = c->N, n = c->n;
	double *q;

	f->jitter = c->jitter;
	f->sigma2 = c->sigma2;
	f->loglik = -neg_loglik((unsigned)c->dim, best, NULL, c);
	f->evals = c->evals;
	memcpy(f->beta, c->beta, sizeof(double) * c->p);
	f->u = xmalloc(sizeof(double) * N * n);
	memcpy(f->u, c->u, sizeof(double) * N * n);
	f->alpha = xmalloc(sizeof(double) * N);
	for (int i = 0; i < N; i++) {
		double s = c->kiy[i];
		for (int r = 0; r < c->p; r++)
			s -= c->kif[(size_t)i * c->p + r] * c->beta[r];
		f->alpha[i] = s;
	}
	q = xmalloc(sizeof(double) * N * N);
	krig_q(c, q);
	if (surf_cv_bordered(N, q, c->ys, f->ysd, fold, k, loo, kf))
		for (int i = 0; i < N; i++)
			kf[i] = NAN;
	free(q);
	f->l = c->k;
	c->k = NULL;
	f->kif = c->kif;
	c->kif = NULL;
	f->g = xmalloc(sizeof(double) * c->p * c->p);
	memcpy(f->g, c->a, sizeof(double) * c->p * c->p);
}

int krig_fit(int n, int N, const double *u, const double *y,
	     const struct surf_opts *o, const int *fold, int k,
	     struct krig_fit *f, double *loo, double *kf, char *note,
	     int note_size, struct err *e)
{
	struct kctx c;
	double best[DOE_MAX_VAR + 1], theta[DOE_MAX_VAR], nug;
	int rc = -1;

	memset(f, 0, sizeof(*f));
	memset(&c, 0, sizeof(c));
	note[0] = 0;
	f->n = c.n = n;
	f->N = c.N = N;
	f->trend = c.trend = o->trend;
	f->corr = c.corr = o->corr;
	f->p = c.p = o->trend == SURF_TREND_LINEAR ? 1 + n : 1;
	if (N < c.p + 1)
		return err_set(e, ERR_UNUSABLE, "%d points cannot fit a kriging "
			       "surface with %d trend terms", N, c.p);
	krig_setup(&c, f, u, y, o, note, note_size);
	if (o->theta) {
		c.est_nug = 0;
		c.dim = n;
		c.nugget = o->nugget > 0 ? o->nugget : 0;
		for (int t = 0; t < n; t++)
			best[t] = log10(o->theta[t]);
	} else {
		krig_search(&c, o->restarts > 0 ? o->restarts : 1, o->seed, best);
	}
	unpack(&c, best, theta, &nug);
	if (kfactor(&c, theta, nug) || ksolve(&c)) {
		err_set(e, ERR_UNUSABLE, "the kriging correlation matrix stays "
			"singular with a jitter of %g on its diagonal", JITTER_MAX);
		goto out;
	}
	if (c.jitter > 0 && !note[0])
		snprintf(note, note_size, "the kriging correlation matrix was "
			 "numerically singular: %g added to its diagonal",
			 c.jitter);
	memcpy(f->theta, theta, sizeof(double) * n);
	f->nugget = nug;
	krig_store(&c, f, best, fold, k, loo, kf);
	rc = 0;
out:
	free((double *)c.ys);
	free(c.d2);
	free(c.k);
	free(c.kif);
	free(c.kiy);
	free(c.col);
	if (rc)
		krig_release(f);
	return rc;
}

double krig_predict(const struct krig_fit *f, const double *u, double *sd)
{
	int N = f->N, n = f->n, p = f->p;
	double fr[1 + DOE_MAX_VAR], y = 0, *r = NULL;

	if (sd)
		r = xmalloc(sizeof(double) * N);
	trend_row(f->trend, n, u, fr);
	for (int j = 0; j < p; j++)
		y += fr[j] * f->beta[j];
	for (int i = 0; i < N; i++) {
		const double *ui = f->u + (size_t)i * n;
		double s = 0, ri;
		for (int q = 0; q < n; q++)
			s += f->theta[q] * (u[q] - ui[q]) * (u[q] - ui[q]);
		ri = corr(f->corr, s);
		y += ri * f->alpha[i];
		if (r)
			r[i] = ri;
	}
	if (sd) {
		double v[1 + DOE_MAX_VAR], rkr = 0, vav = 0, w[1 + DOE_MAX_VAR];
		for (int j = 0; j < p; j++) {
			v[j] = -fr[j];
			for (int i = 0; i < N; i++)
				v[j] += f->kif[(size_t)i * p + j] * r[i];
		}
		dense_lower_solve(f->l, N, r);
		for (int i = 0; i < N; i++)
			rkr += r[i] * r[i];
		memcpy(w, v, sizeof(double) * p);
		dense_chol_solve(f->g, p, w);
		for (int j = 0; j < p; j++)
			vav += v[j] * w[j];
		double s2 = f->sigma2 * (1 - rkr + vav);
		*sd = sqrt(s2 > 0 ? s2 : 0) * f->ysd;
		free(r);
	}
	return f->ymean + f->ysd * y;
}

void krig_release(struct krig_fit *f)
{
	free(f->u);
	free(f->l);
	free(f->alpha);
	free(f->kif);
	free(f->g);
	f->u = f->l = f->alpha = f->kif = f->g = NULL;
}
