/*
 * The cost of fitting the learning surfaces (optim/surface.h): for N =
 * 30, 100 and 300 points of a 4-variable maximin Latin hypercube of a
 * smooth test response (a sum of sines and a product term), the wall and
 * CPU time of one kriging fit (Gaussian kernel, constant trend,
 * hyperparameters by maximum likelihood from 5 starts, leave-one-out and
 * 5-fold cross-validation included), of one cubic rbf fit and of one
 * quadratic fit, with the likelihood evaluations and the predicted R^2.
 * Usage: surfaces [N...]  (default 30 100 300)
 * Prints one line per N and surface: surface=, points=, ms_per_fit=,
 * cpu_ms=, evals=, r2_pred=, r2_kfold=.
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
			surf_release(&s);
		}
		free(u);
		free(y);
	}
	return 0;
}
