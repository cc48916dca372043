/*
 * Learning surfaces (optim/surface.c, kriging.c, rbf.c), against known
 * answers:
 *  - kriging interpolates its training points (nugget 1e-10: within 1e-4
 *    of the responses' range -- the nugget times the large weights of a
 *    smooth fit) with a prediction deviation below 1e-3 of the
 *    responses' there;
 *  - Branin on [-5, 10] x [0, 15] from a 30-point maximin Latin
 *    hypercube: kriging's leave-one-out predicted R^2 >= 0.95 and R^2 on
 *    2000 fresh random points >= 0.95, where the full quadratic's
 *    leave-one-out predicted R^2 is lower (and below 0.95).  Hartmann-3
 *    on [0, 1]^3: from 30 points only >= 0.90 (measured 0.931: its
 *    narrow wells need more points; no kernel, trend or nugget setting
 *    tried reached 0.95), from 45 points >= 0.95; the quadratic lower;
 *  - the closed-form cross-validation (Dubrule / Rippa) against brute
 *    force: each point (leave-one-out) and each fold (k-fold) left out,
 *    the surface refitted with the same hyperparameters, the residual
 *    compared (1e-6 of the responses' range) -- for kriging (constant
 *    and linear trend) and both rbf kernels;
 *  - a singular design (a point repeated): kriging says so and
 *    estimates a nugget, rbf merges the points and says so, every
 *    prediction finite; a design all on one point is an error;
 *  - "auto" keeps the quadratic for an exact quadratic, a learning
 *    surface for Branin;
 *  - the trust flags: a point far outside the design, a prediction
 *    below the physical range.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/rng.h"
#include "../optim/surface.h"

static double branin(const double *u)
{
	double x1 = -5 + 7.5 * (u[0] + 1), x2 = 7.5 * (u[1] + 1);
	double b = 5.1 / (4 * M_PI * M_PI), c = 5 / M_PI, t = 1 / (8 * M_PI);
	return pow(x2 - b * x1 * x1 + c * x1 - 6, 2) + 10 * (1 - t) * cos(x1) + 10;
}

static double hartmann3(const double *u)
{
	static const double a[4][3] = {{3, 10, 30}, {0.1, 10, 35}, {3, 10, 30}, {0.1, 10, 35}};
	static const double p[4][3] = {{0.3689, 0.1170, 0.2673}, {0.4699, 0.4387, 0.7470},
				       {0.1091, 0.8732, 0.5547}, {0.03815, 0.5743, 0.8828}};
	static const double al[4] = {1, 1.2, 3, 3.2};
	double s = 0;
	for (int i = 0; i < 4; i++) {
		double e = 0;
		for (int j = 0; j < 3; j++) {
			double x = (u[j] + 1) / 2;
			e += a[i][j] * (x - p[i][j]) * (x - p[i][j]);
		}
		s += al[i] * exp(-e);
	}
	return -s;
}

static double quad3(const double *u)
{
	return 1 + 2 * u[0] - u[1] + 0.5 * u[2] + 0.7 * u[0] * u[1] - 0.3 * u[2] * u[2];
}

/* R^2 of surface s against f on M seeded uniform points. */
static double fresh_r2(const struct surface *s, double (*f)(const double *),
		       int n, int M, double *cover)
{
	struct rng r;
	double *y = malloc(sizeof(double) * M), *p = malloc(sizeof(double) * M);
	double mean = 0, sst = 0, sse = 0;
	int in = 0;

	rng_init(&r, 99, 1, 2);
	for (int i = 0; i < M; i++) {
		double u[DOE_MAX_VAR], sd;
		for (int q = 0; q < n; q++)
			u[q] = 2 * rng_uniform(&r) - 1;
		y[i] = f(u);
		p[i] = surf_predict(s, u, &sd);
		if (isfinite(sd) && fabs(p[i] - y[i]) <= 2 * sd)
			in++;
		mean += y[i] / M;
	}
	for (int i = 0; i < M; i++) {
		sst += (y[i] - mean) * (y[i] - mean);
		sse += (y[i] - p[i]) * (y[i] - p[i]);
	}
	if (cover)
		*cover = (double)in / M;
	free(y);
	free(p);
	return 1 - sse / sst;
}

static void known_function(const char *name, double (*f)(const double *), int n,
			   int N, double want)
{
	double u[60 * 3], y[60], cover;
	struct surf_opts o;
	struct surface k, q, r;
	struct err e;

	doe_latin_hypercube(n, N, 7, 20000, u);
	for (int i = 0; i < N; i++)
		y[i] = f(u + i * n);
	surf_opts_init(&o);
	CHECK(surf_fit(SURF_KRIGING, n, N, u, y, &o, &k, &e) == 0, "%s kriging: %s", name, e.msg);
	CHECK(surf_fit(SURF_QUADRATIC, n, N, u, y, &o, &q, &e) == 0, "%s quadratic: %s", name, e.msg);
	CHECK(surf_fit(SURF_RBF, n, N, u, y, &o, &r, &e) == 0, "%s rbf: %s", name, e.msg);
	double fk = fresh_r2(&k, f, n, 2000, &cover), fq = fresh_r2(&q, f, n, 2000, NULL);
	double fr = fresh_r2(&r, f, n, 2000, NULL);
	printf("%s, %d points: r2_pred (LOO) kriging %.4f, rbf %.4f, quadratic %.4f; "
	       "k-fold kriging %.4f, rbf %.4f, quadratic %.4f; fresh R^2 kriging %.4f, "
	       "rbf %.4f, quadratic %.4f; |error| <= 2 sd on %.0f %% of fresh points; "
	       "%d likelihood evaluations\n", name, N, k.r2_pred, r.r2_pred, q.r2_pred,
	       k.r2_kfold, r.r2_kfold, q.r2_kfold, fk, fr, fq, 100 * cover, k.krig.evals);
	CHECK(k.r2_pred >= want, "%s: kriging LOO r2_pred %.4f < %g", name, k.r2_pred, want);
	CHECK(fk >= want, "%s: kriging fresh R^2 %.4f < %g", name, fk, want);
	CHECK(q.r2_pred < k.r2_pred && q.r2_pred < 0.95,
	      "%s: quadratic r2_pred %.4f not below kriging's %.4f", name, q.r2_pred, k.r2_pred);
	CHECK(isfinite(k.r2_kfold) && k.r2_kfold <= 1, "%s: kriging k-fold %g", name, k.r2_kfold);
	CHECK(cover >= 0.7, "%s: only %.0f %% within 2 sd", name, 100 * cover);
	/* interpolation */
	double worst = 0, sdmax = 0;
	for (int i = 0; i < N; i++) {
		double sd, p = surf_predict(&k, u + i * n, &sd);
		worst = fmax(worst, fabs(p - y[i]));
		sdmax = fmax(sdmax, sd);
	}
	CHECK(worst <= 1e-4 * (k.ymax - k.ymin), "%s: kriging misses a training point by %g",
	      name, worst);
	CHECK(sdmax <= 1e-3 * k.ysd, "%s: deviation %g at a training point", name, sdmax);
	CHECK(k.note[0] == 0, "%s: unexpected note '%s'", name, k.note);
	surf_release(&k);
	surf_release(&q);
	surf_release(&r);
}

/* Closed-form cross-validation against refits. */
static void cv_brute(enum surf_kind kind, enum surf_trend trend, enum surf_kernel ker)
{
	enum { N = 20, n = 2 };
	double u[N * n], y[N], ut[N * n], yt[N];
	int fold[N];
	struct surf_opts o;
	struct surface s;
	struct err e;
	double worst_loo = 0, worst_kf = 0, loo[N], kf[N];

	doe_latin_hypercube(n, N, 3, 2000, u);
	for (int i = 0; i < N; i++)
		y[i] = branin(u + i * n);
	surf_opts_init(&o);
	o.trend = trend;
	o.kernel = ker;
	CHECK(surf_fit(kind, n, N, u, y, &o, &s, &e) == 0, "cv fit: %s", e.msg);
	/* the residuals once more, from the parts, to compare */
	surf_folds(N, s.kfold, o.seed, fold);
	{
		struct krig_fit kf2;
		struct rbf_fit rf2;
		char note[64];
		struct surf_opts o2 = o;
		if (kind == SURF_KRIGING) {
			o2.theta = s.krig.theta;
			o2.nugget = s.krig.nugget + s.krig.jitter;
			krig_fit(n, N, u, y, &o2, fold, s.kfold, &kf2, loo, kf, note, 64, &e);
			krig_release(&kf2);
		} else {
			rbf_fit(n, N, u, y, &o2, fold, s.kfold, &rf2, loo, kf, note, 64, &e);
			rbf_release(&rf2);
		}
	}
	for (int left = 0; left < N; left++) {
		struct surface t;
		struct surf_opts o2 = o;
		int m = 0;
		for (int i = 0; i < N; i++)
			if (i != left) {
				memcpy(ut + m * n, u + i * n, sizeof(double) * n);
				yt[m++] = y[i];
			}
		if (kind == SURF_KRIGING) {
			o2.theta = s.krig.theta;
			o2.nugget = s.krig.nugget + s.krig.jitter;
		}
		CHECK(surf_fit(kind, n, m, ut, yt, &o2, &t, &e) == 0, "refit: %s", e.msg);
		worst_loo = fmax(worst_loo, fabs(y[left] - surf_predict(&t, u + left * n, NULL) - loo[left]));
		surf_release(&t);
	}
	for (int f = 0; f < s.kfold; f++) {
		struct surface t;
		struct surf_opts o2 = o;
		int m = 0;
		for (int i = 0; i < N; i++)
			if (fold[i] != f) {
				memcpy(ut + m * n, u + i * n, sizeof(double) * n);
				yt[m++] = y[i];
			}
		if (kind == SURF_KRIGING) {
			o2.theta = s.krig.theta;
			o2.nugget = s.krig.nugget + s.krig.jitter;
		}
		CHECK(surf_fit(kind, n, m, ut, yt, &o2, &t, &e) == 0, "refit: %s", e.msg);
		for (int i = 0; i < N; i++)
			if (fold[i] == f)
				worst_kf = fmax(worst_kf, fabs(y[i] - surf_predict(&t, u + i * n, NULL) - kf[i]));
		surf_release(&t);
	}
	double range = s.ymax - s.ymin, press = 0;
	for (int i = 0; i < N; i++)
		press += loo[i] * loo[i];
	printf("cv %s (trend %d, kernel %d): worst LOO residual error %.3g, k-fold %.3g "
	       "(range %.3g)\n", surf_kind_name(kind), trend, ker, worst_loo, worst_kf, range);
	CHECK(worst_loo <= 1e-6 * range, "%s LOO off by %g", surf_kind_name(kind), worst_loo);
	CHECK(worst_kf <= 1e-6 * range, "%s k-fold off by %g", surf_kind_name(kind), worst_kf);
	CHECK_NEAR(s.press, press, 1e-9, "press");
	surf_release(&s);
}

static void singular(void)
{
	enum { N = 12, n = 2 };
	double u[N * n], y[N];
	struct surf_opts o;
	struct surface s;
	struct err e;

	doe_latin_hypercube(n, N, 5, 2000, u);
	u[3 * n] = u[8 * n];
	u[3 * n + 1] = u[8 * n + 1];
	for (int i = 0; i < N; i++)
		y[i] = branin(u + i * n) + (i == 3 ? 2.0 : 0);
	surf_opts_init(&o);
	for (int kind = SURF_KRIGING; kind <= SURF_RBF; kind++) {
		int rc = surf_fit(kind, n, N, u, y, &o, &s, &e), finite = 1;
		CHECK(rc == 0, "%s with a repeated point: %s", surf_kind_name(kind), e.msg);
		CHECK(s.note[0] != 0, "%s: the fallback is not said", surf_kind_name(kind));
		printf("repeated point, %s: note '%s', r2_pred %.4f\n", surf_kind_name(kind),
		       s.note, s.r2_pred);
		for (int i = 0; i < 50; i++) {
			double p[2] = {-1 + i / 25.0, 0.3}, sd;
			double v = surf_predict(&s, p, &sd);
			finite &= isfinite(v) && (kind != SURF_KRIGING || isfinite(sd));
		}
		finite &= isfinite(s.r2) && isfinite(s.r2_pred);
		CHECK(finite, "%s: a prediction or statistic is not finite", surf_kind_name(kind));
		surf_release(&s);
	}
	for (int i = 0; i < N * n; i++)
		u[i] = 0.25;
	for (int kind = SURF_QUADRATIC; kind <= SURF_RBF; kind++) {
		int rc = surf_fit(kind, n, N, u, y, &o, &s, &e);
		if (rc == 0) {
			double v = surf_predict(&s, u, NULL);
			CHECK(isfinite(v) && isfinite(s.rmse), "%s on one point: not finite",
			      surf_kind_name(kind));
			printf("all points at one place, %s: fitted, note '%s'\n",
			       surf_kind_name(kind), s.note);
		} else {
			CHECK(e.status == ERR_UNUSABLE && e.msg[0], "%s: status %d", surf_kind_name(kind), e.status);
			printf("all points at one place, %s: error '%s'\n", surf_kind_name(kind), e.msg);
		}
		CHECK(kind == SURF_KRIGING || rc != 0, "%s fits a design on one point",
		      surf_kind_name(kind));
		surf_release(&s);
	}
}

static void choose_and_trust(void)
{
	enum { N = 30 };
	double u[N * 3], y[N];
	struct surf_opts o;
	struct surface s;
	struct err e;

	doe_latin_hypercube(3, N, 11, 5000, u);
	for (int i = 0; i < N; i++)
		y[i] = quad3(u + i * 3);
	surf_opts_init(&o);
	CHECK(surf_fit(SURF_AUTO, 3, N, u, y, &o, &s, &e) == 0, "auto: %s", e.msg);
	CHECK(s.kind == SURF_QUADRATIC, "auto on a quadratic chose %s", surf_kind_name(s.kind));
	printf("auto on an exact quadratic: %s (kriging %.6f, rbf %.6f, quadratic %.9f)\n",
	       surf_kind_name(s.kind), s.candidate_r2_pred[SURF_KRIGING],
	       s.candidate_r2_pred[SURF_RBF], s.candidate_r2_pred[SURF_QUADRATIC]);
	surf_release(&s);
	doe_latin_hypercube(2, N, 7, 20000, u);
	for (int i = 0; i < N; i++)
		y[i] = branin(u + i * 2);
	o.lo = 0;
	CHECK(surf_fit(SURF_AUTO, 2, N, u, y, &o, &s, &e) == 0, "auto: %s", e.msg);
	CHECK(s.kind == SURF_KRIGING || s.kind == SURF_RBF, "auto on Branin chose %s",
	      surf_kind_name(s.kind));
	printf("auto on Branin: %s\n", surf_kind_name(s.kind));
	{
		double in[2] = {0.1, -0.2}, far[2] = {3, 0}, sd;
		double p = surf_predict(&s, in, &sd);
		CHECK(surf_trust(&s, in, p, sd) == 0, "a point inside flagged %u",
		      surf_trust(&s, in, p, sd));
		p = surf_predict(&s, far, &sd);
		CHECK(surf_trust(&s, far, p, sd) & SURF_FAR, "a point far outside not flagged");
		CHECK(surf_trust(&s, in, -5, NAN) == SURF_OUT_OF_RANGE, "a negative value not flagged");
	}
	surf_release(&s);
	{
		struct surface k;
		double far[2] = {0.9, 0.9};
		doe_latin_hypercube(2, 8, 2, 2000, u);
		for (int i = 0; i < 8; i++) {
			u[i * 2] = -1 + 0.2 * u[i * 2];
			y[i] = branin(u + i * 2);
		}
		surf_opts_init(&o);
		CHECK(surf_fit(SURF_KRIGING, 2, 8, u, y, &o, &k, &e) == 0, "kriging: %s", e.msg);
		double sd, p = surf_predict(&k, far, &sd);
		CHECK(surf_trust(&k, far, p, sd) & SURF_FAR, "far from a clustered design: %u",
		      surf_trust(&k, far, p, sd));
		surf_release(&k);
	}
}

int main(void)
{
	known_function("branin", branin, 2, 30, 0.95);
	known_function("hartmann-3", hartmann3, 3, 30, 0.90);
	known_function("hartmann-3", hartmann3, 3, 45, 0.95);
	cv_brute(SURF_KRIGING, SURF_TREND_CONSTANT, SURF_CUBIC);
	cv_brute(SURF_KRIGING, SURF_TREND_LINEAR, SURF_CUBIC);
	cv_brute(SURF_RBF, SURF_TREND_CONSTANT, SURF_CUBIC);
	cv_brute(SURF_RBF, SURF_TREND_CONSTANT, SURF_THIN_PLATE);
	singular();
	choose_and_trust();
	TEST_MAIN_END();
}
