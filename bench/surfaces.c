/*
 * The cost of fitting the learning surfaces (optim/surface.h): for N =
 * 30, 100 and 300 points of a 4-variable maximin Latin hypercube of a
 * smooth test response (a sum of sines and a product term), the wall and
 * CPU time of one kriging fit (Gaussian kernel, constant trend,
 * hyperparameters by maximum likelihood from 5 starts, leave-one-out and
 * 5-fold cross-validation included), of one cubic rbf fit and of one
 * quadratic fit, with the likelihood evaluations and the predicted R^2;
 * for kriging and rbf also what POST /api/v1/jobs/{id}/predict costs
 * (api/surrogate_predict.c): the rebuild with the hyperparameters held
 * and 20000 predictions (kriging with its deviation), and how far the
 * rebuilt surface is from the fitted one at those points.
 * Usage: surfaces [N...]  (default 30 100 300)
 * Prints one line per N and surface: surface=, points=, ms_per_fit=,
 * cpu_ms=, evals=, r2_pred=, r2_kfold=; then surface=, points=,
 * rebuild_ms=, predict_20000_ms=, max_rel_diff=.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "../optim/surface.h"

static double now(clockid_t c)
{
	struct timespec ts;
	clock_gettime(c, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double response(const double *u)
{
	return sin(2 * u[0]) + 0.5 * cos(3 * u[1]) + u[2] * u[3] + 0.3 * u[2] * u[2];
}

/* The predict route's work on the fitted s: rebuilt with its
 * hyperparameters held, then 20000 seeded points predicted. */
static void predict_cost(enum surf_kind k, int n, int N, const double *u,
			 const double *y, const struct surface *s)
{
	enum { P = 20000 };
	struct surf_opts o;
	struct surface r;
	struct err e;
	double *x = malloc(sizeof(double) * P * n), diff = 0, scale = 0;
	unsigned long long st = 12345;

	for (int i = 0; i < P * n; i++) {
		st = st * 6364136223846793005ULL + 1442695040888963407ULL;
		x[i] = 2.0 * (double)(st >> 11) / 9007199254740992.0 - 1;
	}
	surf_opts_init(&o);
	if (k == SURF_KRIGING) {
		o.theta = s->krig.theta;
		o.nugget = s->krig.nugget;
	}
	double w0 = now(CLOCK_MONOTONIC);
	int rc = surf_fit(k, n, N, u, y, &o, &r, &e);
	double w1 = now(CLOCK_MONOTONIC);
	double *yr = malloc(sizeof(double) * P);
	for (int i = 0; !rc && i < P; i++) {
		double sd;
		yr[i] = surf_predict(&r, x + i * n, &sd);
	}
	double w2 = now(CLOCK_MONOTONIC);
	for (int i = 0; !rc && i < P; i++) {
		diff = fmax(diff, fabs(yr[i] - surf_predict(s, x + i * n, NULL)));
		scale = fmax(scale, fabs(yr[i]));
	}
	free(yr);
	if (rc)
		printf("surface=%s points=%d rebuild error: %s\n", surf_kind_name(k), N, e.msg);
	else
		printf("surface=%s points=%d rebuild_ms=%.1f predict_20000_ms=%.1f "
		       "max_rel_diff=%.2g\n", surf_kind_name(k), N, 1e3 * (w1 - w0),
		       1e3 * (w2 - w1), diff / (scale > 0 ? scale : 1));
	surf_release(&r);
	free(x);
}

int main(int argc, char **argv)
{
	int sizes[8] = {30, 100, 300}, ns = 3, n = 4;

	if (argc > 1) {
		ns = 0;
		for (int i = 1; i < argc && ns < 8; i++)
			sizes[ns++] = atoi(argv[i]);
	}
	for (int z = 0; z < ns; z++) {
		int N = sizes[z];
		double *u = malloc(sizeof(double) * N * n), *y = malloc(sizeof(double) * N);
		doe_latin_hypercube(n, N, 1, 2000, u);
		for (int i = 0; i < N; i++)
			y[i] = response(u + i * n);
		for (int k = SURF_QUADRATIC; k <= SURF_RBF; k++) {
			struct surf_opts o;
			struct surface s;
			struct err e;
			surf_opts_init(&o);
			double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
			int rc = surf_fit(k, n, N, u, y, &o, &s, &e);
			double w1 = now(CLOCK_MONOTONIC), c1 = now(CLOCK_PROCESS_CPUTIME_ID);
			if (rc)
				printf("surface=%s points=%d error: %s\n", surf_kind_name(k), N, e.msg);
			else
				printf("surface=%s points=%d ms_per_fit=%.1f cpu_ms=%.1f evals=%d "
				       "r2_pred=%.4f r2_kfold=%.4f\n", surf_kind_name(k), N,
				       1e3 * (w1 - w0), 1e3 * (c1 - c0),
				       k == SURF_KRIGING ? s.krig.evals : 0, s.r2_pred, s.r2_kfold);
			if (!rc && k != SURF_QUADRATIC)
				predict_cost(k, n, N, u, y, &s);
			surf_release(&s);
		}
		free(u);
		free(y);
	}
	return 0;
}
