/*
 * uq.h - the uncertainty core (SPEC 14): input distributions, seeded
 * sampling of the unit cube (Monte Carlo, Latin hypercube, Sobol'
 * sequence), the Saltelli design, the statistics of a sampled response
 * (mean, deviation, quantiles, exceedance probability with its Wilson
 * interval) and Sobol' first- and total-order indices with bootstrap
 * intervals.  Pure C over plain arrays.
 *
 * Sampling works in the open unit cube (0, 1)^d; uq_dist_quantile maps a
 * coordinate to the input's own units by the inverse distribution
 * function, so every method serves every distribution.
 *   monte-carlo      independent uniforms (optim/rng.h streams)
 *   latin-hypercube  each coordinate takes each of N equal bins once
 *                    (a seeded permutation per coordinate), uniformly
 *                    within its bin
 *   sobol            the Sobol' sequence (Bratley and Fox's Gray-code
 *                    construction, direction numbers of Joe and Kuo
 *                    2008, up to UQ_SOBOL_MAX_DIM coordinates) with a
 *                    seeded random digital shift, each point moved to
 *                    the centre of its 2^-32 cell (never 0 or 1)
 *
 * Sobol' indices (Saltelli et al. 2010, Computer Physics Comm. 181):
 * from two independent N x d samples A and B and the d matrices AB_i (A
 * with its column i from B), with f_A, f_B, f_ABi the responses and V
 * the variance of f_A and f_B pooled,
 *   first order  S_i  = (1/N) sum_j (f_B,j - m) (f_ABi,j - f_A,j) / V
 *   total order  ST_i = (1/2N) sum_j (f_A,j - f_ABi,j)^2 / V   (Jansen)
 * The intervals: percentile bootstrap (2.5 %, 97.5 %) over rows j drawn
 * with replacement.
 */
#ifndef CRASHPULSE_UQ_H
#define CRASHPULSE_UQ_H

#include <stdint.h>
#include "../common/err.h"

enum { UQ_SOBOL_MAX_DIM = 37 };

enum uq_dist_kind { UQ_NORMAL, UQ_UNIFORM, UQ_LOGNORMAL, UQ_NORMAL_REL };

/* normal: a mean, b standard deviation; uniform: a lower, b upper bound;
 * lognormal: a mean, b standard deviation of the variable itself (not of
 * its logarithm); normal_rel: b the deviation relative to the nominal
 * value, a the nominal value (set by uq_dist_resolve). */
struct uq_dist {
	enum uq_dist_kind kind;
	double a, b;
};

/* "normal", "uniform", "lognormal", "normal_rel"; find: -1 if none. */
const char *uq_dist_name(enum uq_dist_kind k);
int uq_dist_find(const char *name);
/* 0, or -1 with ERR_UNUSABLE naming field: a value not finite, a
 * non-positive deviation, crossed (or equal) bounds, a lognormal with a
 * non-positive mean. */
int uq_dist_check(const struct uq_dist *d, const char *field, struct err *e);
/* A relative normal made absolute around nominal (a = nominal); other
 * kinds unchanged.  -1 with ERR_UNUSABLE naming field when nominal is 0
 * or not finite. */
int uq_dist_resolve(struct uq_dist *d, double nominal, const char *field,
		    struct err *e);
/* The value at cumulative probability p in (0, 1). */
double uq_dist_quantile(const struct uq_dist *d, double p);
double uq_dist_mean(const struct uq_dist *d);
double uq_dist_sd(const struct uq_dist *d);

/* The standard normal distribution function and its inverse (Acklam's
 * rational approximation polished by one Halley step: in the lower tail
 * Phi(x) is p to about 1e-15 (1 + x^2) relative, the rounding of x). */
double uq_norm_cdf(double x);
double uq_norm_inv(double p);

enum uq_method { UQ_MONTE_CARLO, UQ_LATIN_HYPERCUBE, UQ_SOBOL };
const char *uq_method_name(enum uq_method m);
int uq_method_find(const char *name);

/* N points of the open unit cube in d dimensions into p (N * d,
 * point-major) by method m; deterministic in (m, d, N, seed).  sobol
 * needs d <= UQ_SOBOL_MAX_DIM (asserted). */
void uq_sample(enum uq_method m, int d, int N, uint64_t seed, double *p);

/* The Saltelli design from a 2d-dimensional unit sample p2 (N * 2d: A
 * its first d coordinates, B the last d) into x (N (d + 2) rows of d):
 * the rows of A, then of B, then of AB_1 .. AB_d. */
void uq_saltelli_design(int d, int N, const double *p2, double *x);

struct uq_stats {
	int n;                    /* finite values used */
	double mean, std;         /* std with n - 1 */
	double p05, p50, p95;     /* linear interpolation between order
				   * statistics (Hyndman and Fan type 7) */
};
/* Of the finite values among y[N] (NAN where fewer than 1, std NAN
 * where fewer than 2). */
void uq_stats(const double *y, int N, struct uq_stats *s);

/* P(y > limit) over the finite values of y[N] into *p, its Wilson score
 * interval at 95 % into ci[2] (exact for independent draws; for the
 * stratified methods it is conservative).  Returns the count used. */
int uq_exceedance(const double *y, int N, double limit, double *p, double *ci);
/* The Wilson score interval of k successes in n at normal quantile z. */
void uq_wilson(int k, int n, double z, double *lo, double *hi);

struct uq_sobol {
	double first, total;
	double first_ci[2], total_ci[2];
};
/* The indices of each of the d inputs into out[d] from the responses y
 * (N (d + 2), in uq_saltelli_design's order), with `boot` bootstrap
 * resamples (seeded).  Rows j where any response is not finite are left
 * out.  Returns the rows used; with fewer than 2, or a response that does
 * not vary, every index is NAN. */
int uq_sobol_indices(int d, int N, const double *y, int boot, uint64_t seed,
		     struct uq_sobol *out);

#endif
