/*
 * The uncertainty core (optim/uq.c), against known answers:
 *  - the inverse normal: Phi(Phi^-1(p)) = p to 1e-14 (1 + x^2) relative
 *    for p in [1e-300, 0.5] (the lower tail, where p carries its digits;
 *    x's own rounding moves Phi by about x^2 ulp) and
 *    Phi^-1(0.975) = 1.959963984540054 to 1e-14;
 *  - the samplers: every coordinate of a Latin hypercube and of the
 *    first 2^10 Sobol' points (all 37 coordinates) puts exactly one
 *    point in each of the N equal bins; the first two Sobol' coordinates
 *    form a (0, 8, 2)-net (each 2^-a x 2^-(8-a) box holds one of the
 *    first 256 points); on the 8-dimensional Sobol' g-function (a_k = k,
 *    integral 1) Sobol' points err below 5e-3 at N = 4096 and less than
 *    Monte Carlo; the same seed gives the same points, another seed
 *    others;
 *  - distributions: a non-positive deviation, crossed bounds, a
 *    lognormal with a non-positive mean, a relative normal around 0 are
 *    each a 422 naming the field; a lognormal's sampled mean and
 *    deviation match its parameters (0.5 %);
 *  - statistics of y = 3 + 2 x, x ~ N(1, 0.5) (so y ~ N(5, 1)), 20000
 *    draws: mean within 0.02, deviation within 2 %, p05 / p50 / p95
 *    within 0.04 of 5 - 1.6449, 5, 5 + 1.6449; P(y > 6) within 3 of its
 *    standard errors of 1 - Phi(1) = 0.158655 with the exact value in
 *    the Wilson interval (Monte Carlo and Latin hypercube); Wilson's
 *    interval against its closed form for 0 of 10 and 5 of 10;
 *  - Sobol' indices of the Ishigami function (a = 7, b = 0.1, inputs
 *    U(-pi, pi)): first and total order within 0.05 of the closed form
 *    (S1 0.3139, S2 0.4424, S3 0; ST1 0.5576, ST2 0.4424, ST3 0.2437)
 *    from 8192 Sobol' base rows and from 16384 Monte Carlo ones, each
 *    bootstrap interval holding its estimate.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/uq.h"

static void norm_inv(void)
{
	double worst = 0;
	for (double lp = -300; lp <= log10(0.5); lp += 0.25) {
		double p = pow(10, lp), x = uq_norm_inv(p);
		/* x itself is rounded: Phi(x) moves by |x| dx relative */
		worst = fmax(worst, fabs(uq_norm_cdf(x) - p) / p / (1 + x * x));
	}
	CHECK(worst <= 1e-14, "Phi(Phi^-1(p)) off by %g relative / (1 + x^2)", worst);
	CHECK(fabs(uq_norm_inv(0.975) - 1.959963984540054) <= 1e-14,
	      "Phi^-1(0.975) = %.17g", uq_norm_inv(0.975));
	CHECK(fabs(uq_norm_inv(0.5)) < 1e-16, "Phi^-1(0.5) = %g", uq_norm_inv(0.5));
	printf("inverse normal: worst relative error of Phi(Phi^-1(p)) / (1 + x^2) %.2g\n", worst);
}

static int stratified(const double *p, int N, int d, int k)
{
	int *seen = calloc(N, sizeof(int)), ok = 1;
	for (int i = 0; i < N; i++) {
		int b = (int)floor(p[(size_t)i * d + k] * N);
		if (b < 0 || b >= N || seen[b]++)
			ok = 0;
	}
	free(seen);
	return ok;
}

static double gfun(const double *x, int d)
{
	double f = 1;
	for (int k = 0; k < d; k++)
		f *= (fabs(4 * x[k] - 2) + (k + 1)) / (1.0 + (k + 1));
	return f;
}

static void samplers(void)
{
	enum { N = 1024, D = UQ_SOBOL_MAX_DIM };
	double *p = malloc(sizeof(double) * N * D), *q = malloc(sizeof(double) * N * D);
	int all = 1, inside = 1;

	uq_sample(UQ_SOBOL, D, N, 3, p);
	for (int k = 0; k < D; k++)
		all &= stratified(p, N, D, k);
	for (int i = 0; i < N * D; i++)
		inside &= p[i] > 0 && p[i] < 1;
	CHECK(all, "a Sobol' coordinate is not stratified over 2^10 points");
	CHECK(inside, "a Sobol' point outside the open cube");
	{
		int net = 1;
		for (int a = 0; a <= 8; a++) {
			int cnt[256] = {0};
			for (int i = 0; i < 256; i++) {
				int bx = (int)(p[(size_t)i * D] * (1 << a));
				int by = (int)(p[(size_t)i * D + 1] * (1 << (8 - a)));
				cnt[bx * (1 << (8 - a)) + by]++;
			}
			for (int b = 0; b < 256; b++)
				net &= cnt[b] == 1;
		}
		CHECK(net, "the first two Sobol' coordinates are not a (0, 8, 2)-net");
	}
	uq_sample(UQ_SOBOL, D, N, 3, q);
	CHECK(memcmp(p, q, sizeof(double) * N * D) == 0, "Sobol' not reproducible");
	uq_sample(UQ_SOBOL, D, N, 4, q);
	CHECK(memcmp(p, q, sizeof(double) * N * D) != 0, "Sobol' ignores its seed");
	uq_sample(UQ_LATIN_HYPERCUBE, 5, N, 9, p);
	all = 1;
	for (int k = 0; k < 5; k++)
		all &= stratified(p, N, 5, k);
	CHECK(all, "a Latin hypercube coordinate is not stratified");
	uq_sample(UQ_MONTE_CARLO, 5, N, 9, q);
	CHECK(memcmp(p, q, sizeof(double) * N * 5) != 0, "MC equals LHS");
	{
		enum { M = 4096, d = 8 };
		double *s = malloc(sizeof(double) * M * d), es = 0, em = 0;
		uq_sample(UQ_SOBOL, d, M, 1, s);
		for (int i = 0; i < M; i++)
			es += gfun(s + i * d, d) / M;
		uq_sample(UQ_MONTE_CARLO, d, M, 1, s);
		for (int i = 0; i < M; i++)
			em += gfun(s + i * d, d) / M;
		printf("g-function, 8 dimensions, 4096 points: Sobol' error %.2g, Monte Carlo %.2g\n",
		       fabs(es - 1), fabs(em - 1));
		CHECK(fabs(es - 1) < 5e-3 && fabs(es - 1) < fabs(em - 1),
		      "Sobol' integration error %g (MC %g)", fabs(es - 1), fabs(em - 1));
		free(s);
	}
	free(p);
	free(q);
}

static void distributions(void)
{
	struct err e;
	struct uq_dist bad[] = {
		{UQ_NORMAL, 56, 0}, {UQ_NORMAL, 56, -1}, {UQ_UNIFORM, 2, 1},
		{UQ_UNIFORM, 2, 2}, {UQ_LOGNORMAL, -1, 1}, {UQ_NORMAL_REL, 0, 0},
		{UQ_NORMAL, NAN, 1},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		err_clear(&e);
		CHECK(uq_dist_check(&bad[i], "uncertainty.speed_kmh", &e) == -1 &&
		      e.status == ERR_UNUSABLE && strcmp(e.field, "uncertainty.speed_kmh") == 0 &&
		      strstr(e.msg, "uncertainty.speed_kmh"),
		      "bad distribution %zu accepted or not named: '%s'", i, e.msg);
	}
	printf("e.g. '%s'\n", e.msg);
	struct uq_dist rel = {UQ_NORMAL_REL, 0, 0.05};
	CHECK(uq_dist_check(&rel, "f", &e) == 0, "normal_rel 0.05: %s", e.msg);
	CHECK(uq_dist_resolve(&rel, 0, "f", &e) == -1, "normal_rel around 0 accepted");
	CHECK(uq_dist_resolve(&rel, 1500, "f", &e) == 0 && uq_dist_sd(&rel) == 75,
	      "normal_rel 5 %% of 1500: sd %g", uq_dist_sd(&rel));
	{
		enum { N = 20000 };
		double *p = malloc(sizeof(double) * N), *y = malloc(sizeof(double) * N);
		struct uq_dist ln = {UQ_LOGNORMAL, 1500, 150};
		struct uq_stats st;
		uq_sample(UQ_LATIN_HYPERCUBE, 1, N, 5, p);
		for (int i = 0; i < N; i++)
			y[i] = uq_dist_quantile(&ln, p[i]);
		uq_stats(y, N, &st);
		CHECK_NEAR(st.mean, 1500, 0.005, "lognormal mean");
		CHECK_NEAR(st.std, 150, 0.005, "lognormal sd");
		free(p);
		free(y);
	}
}

static void exceedance(enum uq_method m)
{
	enum { N = 20000 };
	double *p = malloc(sizeof(double) * N), *y = malloc(sizeof(double) * N);
	struct uq_dist x = {UQ_NORMAL, 1, 0.5};
	struct uq_stats st;
	double pe, ci[2], exact = 1 - uq_norm_cdf(1), se = sqrt(exact * (1 - exact) / N);

	uq_sample(m, 1, N, 11, p);
	for (int i = 0; i < N; i++)
		y[i] = 3 + 2 * uq_dist_quantile(&x, p[i]);
	uq_stats(y, N, &st);
	uq_exceedance(y, N, 6, &pe, ci);
	printf("%s: mean %.4f std %.4f p05 %.4f p50 %.4f p95 %.4f; P(y > 6) %.5f [%.5f, %.5f], "
	       "exact %.5f\n", uq_method_name(m), st.mean, st.std, st.p05, st.p50, st.p95,
	       pe, ci[0], ci[1], exact);
	CHECK(fabs(st.mean - 5) < 0.02, "mean %g", st.mean);
	CHECK_NEAR(st.std, 1, 0.02, "std");
	CHECK(fabs(st.p05 - (5 - 1.644854)) < 0.04, "p05 %g", st.p05);
	CHECK(fabs(st.p50 - 5) < 0.04, "p50 %g", st.p50);
	CHECK(fabs(st.p95 - (5 + 1.644854)) < 0.04, "p95 %g", st.p95);
	CHECK(fabs(pe - exact) < 3 * se, "P %g vs %g", pe, exact);
	CHECK(ci[0] <= exact && exact <= ci[1], "exact %g outside [%g, %g]", exact, ci[0], ci[1]);
	free(p);
	free(y);
}

static void wilson(void)
{
	double lo, hi;
	uq_wilson(0, 10, 1.959963984540054, &lo, &hi);
	CHECK(lo == 0 && fabs(hi - 0.277533) < 1e-6, "0 of 10: [%g, %g]", lo, hi);
	uq_wilson(5, 10, 1.959963984540054, &lo, &hi);
	CHECK(fabs(lo - 0.236593) < 1e-6 && fabs(hi - 0.763407) < 1e-6, "5 of 10: [%g, %g]", lo, hi);
}

static double ishigami(const double *x)
{
	return sin(x[0]) + 7 * pow(sin(x[1]), 2) + 0.1 * pow(x[2], 4) * sin(x[0]);
}

static void ishigami_indices(enum uq_method m, int N)
{
	enum { d = 3 };
	double a = 7, b = 0.1, pi4 = pow(M_PI, 4), pi8 = pow(M_PI, 8);
	double V = a * a / 8 + b * pi4 / 5 + b * b * pi8 / 18 + 0.5;
	double V1 = 0.5 * pow(1 + b * pi4 / 5, 2), V2 = a * a / 8, V13 = 8 * b * b * pi8 / 225;
	double S[d] = {V1 / V, V2 / V, 0}, ST[d] = {(V1 + V13) / V, V2 / V, V13 / V};
	double *p2 = malloc(sizeof(double) * N * 2 * d), *x = malloc(sizeof(double) * N * (d + 2) * d);
	double *y = malloc(sizeof(double) * N * (d + 2));
	struct uq_sobol out[d];
	struct uq_dist u = {UQ_UNIFORM, -M_PI, M_PI};

	uq_sample(m, 2 * d, N, 1, p2);
	uq_saltelli_design(d, N, p2, x);
	for (int r = 0; r < N * (d + 2); r++) {
		double v[d];
		for (int k = 0; k < d; k++)
			v[k] = uq_dist_quantile(&u, x[r * d + k]);
		y[r] = ishigami(v);
	}
	CHECK(uq_sobol_indices(d, N, y, 200, 1, out) == N, "rows dropped");
	for (int k = 0; k < d; k++) {
		printf("ishigami %s N %d: x%d first %.4f [%.4f, %.4f] (exact %.4f), total %.4f "
		       "[%.4f, %.4f] (exact %.4f)\n", uq_method_name(m), N, k + 1, out[k].first,
		       out[k].first_ci[0], out[k].first_ci[1], S[k], out[k].total,
		       out[k].total_ci[0], out[k].total_ci[1], ST[k]);
		CHECK(fabs(out[k].first - S[k]) <= 0.05, "S%d %g vs %g", k + 1, out[k].first, S[k]);
		CHECK(fabs(out[k].total - ST[k]) <= 0.05, "ST%d %g vs %g", k + 1, out[k].total, ST[k]);
		CHECK(out[k].first_ci[0] <= out[k].first && out[k].first <= out[k].first_ci[1],
		      "S%d outside its interval", k + 1);
		CHECK(out[k].total_ci[0] <= out[k].total && out[k].total <= out[k].total_ci[1],
		      "ST%d outside its interval", k + 1);
	}
	/* the design: AB_i is A but for column i, which is B's */
	int ok = 1;
	for (int j = 0; j < N; j++)
		for (int i = 0; i < d; i++)
			for (int k = 0; k < d; k++)
				ok &= x[((size_t)(2 + i) * N + j) * d + k] ==
				      x[((size_t)(k == i ? N : 0) + j) * d + k];
	CHECK(ok, "the Saltelli design is not A with one column of B");
	free(p2);
	free(x);
	free(y);
}

int main(void)
{
	norm_inv();
	samplers();
	distributions();
	exceedance(UQ_MONTE_CARLO);
	exceedance(UQ_LATIN_HYPERCUBE);
	wilson();
	ishigami_indices(UQ_SOBOL, 8192);
	ishigami_indices(UQ_MONTE_CARLO, 16384);
	TEST_MAIN_END();
}
