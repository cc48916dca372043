/*
 * This file contains the uncertainty core of uq.h: the distributions,
 * the three samplers, the Saltelli design, the statistics and the
 * Sobol' indices with their bootstrap.
 */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "rng.h"
#include "uq.h"

static const char *const dist_names[] = {
	[UQ_NORMAL] = "normal",
	[UQ_UNIFORM] = "uniform",
	[UQ_LOGNORMAL] = "lognormal",
	[UQ_NORMAL_REL] = "normal_rel",
};

static const char *const method_names[] = {
	[UQ_MONTE_CARLO] = "monte-carlo",
	[UQ_LATIN_HYPERCUBE] = "latin-hypercube",
	[UQ_SOBOL] = "sobol",
};

const char *uq_dist_name(enum uq_dist_kind k)
{
	return k >= 0 && k <= UQ_NORMAL_REL ? dist_names[k] : "";
}

int uq_dist_find(const char *name)
{
	for (int k = 0; k <= UQ_NORMAL_REL; k++)
		if (strcmp(dist_names[k], name) == 0)
			return k;
	return -1;
}

const char *uq_method_name(enum uq_method m)
{
	return m >= 0 && m <= UQ_SOBOL ? method_names[m] : "";
}

int uq_method_find(const char *name)
{
	for (int k = 0; k <= UQ_SOBOL; k++)
		if (strcmp(method_names[k], name) == 0)
			return k;
	return -1;
}

int uq_dist_check(const struct uq_dist *d, const char *field, struct err *e)
{
	if (d->kind != UQ_NORMAL_REL && !isfinite(d->a))
		return err_field(e, ERR_UNUSABLE, field, "'%s': the %s must be "
				 "finite", field, d->kind == UQ_UNIFORM ?
				 "lower bound" : "mean");
	if (!isfinite(d->b))
		return err_field(e, ERR_UNUSABLE, field, "'%s': the %s must be "
				 "finite", field, d->kind == UQ_UNIFORM ?
				 "upper bound" : "standard deviation");
	switch (d->kind) {
	case UQ_UNIFORM:
		if (!(d->a < d->b))
			return err_field(e, ERR_UNUSABLE, field, "'%s': the bounds "
					 "are crossed: the lower (%g) must be "
					 "below the upper (%g)", field, d->a, d->b);
		break;
	case UQ_LOGNORMAL:
		if (!(d->a > 0))
			return err_field(e, ERR_UNUSABLE, field, "'%s': a lognormal's "
					 "mean must be > 0, got %g", field, d->a);
		/* fall through */
	case UQ_NORMAL:
		if (!(d->b > 0))
			return err_field(e, ERR_UNUSABLE, field, "'%s': the standard "
					 "deviation must be > 0, got %g", field, d->b);
		break;
	case UQ_NORMAL_REL:
		if (!(d->b > 0))
			return err_field(e, ERR_UNUSABLE, field, "'%s': the relative "
					 "deviation must be > 0, got %g", field, d->b);
		break;
	}
	return 0;
}

int uq_dist_resolve(struct uq_dist *d, double nominal, const char *field,
		    struct err *e)
{
	if (d->kind != UQ_NORMAL_REL)
		return 0;
	if (!isfinite(nominal) || nominal == 0)
		return err_field(e, ERR_UNUSABLE, field, "'%s': a relative "
				 "deviation needs a non-zero nominal value, got %g",
				 field, nominal);
	d->a = nominal;
	return 0;
}

double uq_norm_cdf(double x)
{
	return 0.5 * erfc(-x / M_SQRT2);
}

double uq_norm_inv(double p)
{
	static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
		-2.759285104469687e+02, 1.383577518672690e+02,
		-3.066479806614716e+01, 2.506628277459239e+00};
	static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
		-1.556989798598866e+02, 6.680131188771972e+01,
		-1.328068155288572e+01};
	static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
		-2.400758277161838e+00, -2.549732539343734e+00,
		4.374664141464968e+00, 2.938163982698783e+00};
	static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
		2.445134137142996e+00, 3.754408661907416e+00};
	double q, r, x;

	if (!(p > 0))
		return -INFINITY;
	if (!(p < 1))
		return INFINITY;
	if (p < 0.02425 || p > 1 - 0.02425) {
		q = sqrt(-2 * log(p < 0.5 ? p : 1 - p));
		x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
		    ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
		if (p > 0.5)
			x = -x;
	} else {
		q = p - 0.5;
		r = q * q;
		x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
		    (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
	}
	/* one Halley step on Phi(x) - p, from the upper tail above 1/2 so
	 * that erfc keeps its digits there */
	{
		double err = p < 0.5 ? uq_norm_cdf(x) - p
				     : (1 - p) - 0.5 * erfc(x / M_SQRT2);
		double u = err * sqrt(2 * M_PI) * exp(x * x / 2);
		x -= u / (1 + x * u / 2);
	}
	return x;
}

static void lognormal_params(const struct uq_dist *d, double *mu, double *s)
{
	double s2 = log(1 + d->b * d->b / (d->a * d->a));
	*s = sqrt(s2);
	*mu = log(d->a) - s2 / 2;
}

double uq_dist_quantile(const struct uq_dist *d, double p)
{
	double mu, s;

	switch (d->kind) {
	case UQ_UNIFORM:
		return d->a + (d->b - d->a) * p;
	case UQ_LOGNORMAL:
		lognormal_params(d, &mu, &s);
		return exp(mu + s * uq_norm_inv(p));
	case UQ_NORMAL_REL:
		return d->a * (1 + d->b * uq_norm_inv(p));
	default:
		return d->a + d->b * uq_norm_inv(p);
	}
}

double uq_dist_mean(const struct uq_dist *d)
{
	return d->kind == UQ_UNIFORM ? (d->a + d->b) / 2 : d->a;
}

double uq_dist_sd(const struct uq_dist *d)
{
	switch (d->kind) {
	case UQ_UNIFORM:
		return (d->b - d->a) / sqrt(12);
	case UQ_NORMAL_REL:
		return fabs(d->a) * d->b;
	default:
		return d->b;
	}
}

/* Joe and Kuo (2008), new-joe-kuo-6.21201, dimensions 2..37: s, a, then
 * m_1..m_s. */
static const unsigned joe_kuo[][11] = {
	{1, 0, 1}, {2, 1, 1, 3}, {3, 1, 1, 3, 1}, {3, 2, 1, 1, 1},
	{4, 1, 1, 1, 3, 3}, {4, 4, 1, 3, 5, 13}, {5, 2, 1, 1, 5, 5, 17},
	{5, 4, 1, 1, 5, 5, 5}, {5, 7, 1, 1, 7, 11, 19}, {5, 11, 1, 1, 5, 1, 1},
	{5, 13, 1, 1, 1, 3, 11}, {5, 14, 1, 3, 5, 5, 31},
	{6, 1, 1, 3, 3, 9, 7, 49}, {6, 13, 1, 1, 1, 15, 21, 21},
	{6, 16, 1, 3, 1, 13, 27, 49}, {6, 19, 1, 1, 1, 15, 7, 5},
	{6, 22, 1, 3, 1, 15, 13, 25}, {6, 25, 1, 1, 5, 5, 19, 61},
	{7, 1, 1, 3, 7, 11, 23, 15, 103}, {7, 4, 1, 3, 7, 13, 13, 15, 69},
	{7, 7, 1, 1, 3, 13, 7, 35, 63}, {7, 8, 1, 3, 5, 9, 1, 25, 53},
	{7, 14, 1, 3, 1, 13, 9, 35, 107}, {7, 19, 1, 3, 1, 5, 27, 61, 31},
	{7, 21, 1, 1, 5, 11, 19, 41, 61}, {7, 28, 1, 3, 5, 3, 3, 13, 69},
	{7, 31, 1, 1, 7, 13, 1, 19, 1}, {7, 32, 1, 3, 7, 5, 13, 19, 59},
	{7, 37, 1, 1, 3, 9, 25, 29, 41}, {7, 41, 1, 3, 5, 13, 23, 1, 55},
	{7, 42, 1, 3, 7, 3, 13, 59, 17}, {7, 50, 1, 3, 1, 3, 5, 53, 69},
	{7, 55, 1, 1, 5, 5, 23, 33, 13}, {7, 56, 1, 1, 7, 7, 1, 61, 123},
	{7, 59, 1, 1, 7, 9, 13, 61, 49}, {7, 62, 1, 3, 3, 5, 3, 55, 33},
};

/* The 32 direction numbers of coordinate k (0-based) into v. */
static void sobol_directions(int k, uint32_t *v)
{
	if (k == 0) {
		for (int i = 0; i < 32; i++)
			v[i] = 1u << (31 - i);
		return;
	}
	const unsigned *t = joe_kuo[k - 1];
	int s = (int)t[0];
	unsigned a = t[1];
	for (int i = 0; i < s; i++)
		v[i] = (uint32_t)t[2 + i] << (31 - i);
	for (int i = s; i < 32; i++) {
		v[i] = v[i - s] ^ (v[i - s] >> s);
		for (int j = 1; j < s; j++)
			if ((a >> (s - 1 - j)) & 1)
				v[i] ^= v[i - j];
	}
}

static void sample_sobol(int d, int N, uint64_t seed, double *p)
{
	uint32_t (*v)[32] = xmalloc(sizeof(*v) * d), *x = xcalloc(d, sizeof(uint32_t));
	uint32_t *shift = xmalloc(sizeof(uint32_t) * d);
	struct rng r;

	assert(d <= UQ_SOBOL_MAX_DIM);
	rng_init(&r, seed, 0x736f626f, (uint64_t)d);
	for (int k = 0; k < d; k++) {
		sobol_directions(k, v[k]);
		shift[k] = (uint32_t)(rng_u64(&r) >> 32);
	}
	for (int i = 0; i < N; i++) {
		if (i > 0) {
			/* Gray code: flip the direction of the lowest zero bit
			 * of i - 1 */
			int c = 0;
			for (unsigned t = (unsigned)(i - 1); t & 1; t >>= 1)
				c++;
			for (int k = 0; k < d; k++)
				x[k] ^= v[k][c];
		}
		for (int k = 0; k < d; k++)
			p[(size_t)i * d + k] = ((double)(x[k] ^ shift[k]) + 0.5) * 0x1.0p-32;
	}
	free(v);
	free(x);
	free(shift);
}

void uq_sample(enum uq_method m, int d, int N, uint64_t seed, double *p)
{
	struct rng r;

	if (m == UQ_SOBOL) {
		sample_sobol(d, N, seed, p);
		return;
	}
	rng_init(&r, seed, 0x7571, (uint64_t)m);
	if (m == UQ_MONTE_CARLO) {
		for (size_t i = 0; i < (size_t)N * d; i++)
			p[i] = rng_uniform(&r) + 0x1.0p-54;
		return;
	}
	int *perm = xmalloc(sizeof(int) * (N > 0 ? N : 1));
	for (int k = 0; k < d; k++) {
		rng_permutation(&r, perm, N);
		for (int i = 0; i < N; i++)
			p[(size_t)i * d + k] = (perm[i] + rng_uniform(&r) + 0x1.0p-54) / N;
	}
	free(perm);
}

void uq_saltelli_design(int d, int N, const double *p2, double *x)
{
	for (int j = 0; j < N; j++) {
		const double *a = p2 + (size_t)j * 2 * d, *b = a + d;
		memcpy(x + (size_t)j * d, a, sizeof(double) * d);
		memcpy(x + ((size_t)N + j) * d, b, sizeof(double) * d);
		for (int i = 0; i < d; i++) {
			double *row = x + ((size_t)(2 + i) * N + j) * d;
			memcpy(row, a, sizeof(double) * d);
			row[i] = b[i];
		}
	}
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* Type 7 quantile of the sorted s[n]. */
static double quantile(const double *s, int n, double q)
{
	double h = (n - 1) * q;
	int lo = (int)floor(h);
	if (lo >= n - 1)
		return s[n - 1];
	return s[lo] + (h - lo) * (s[lo + 1] - s[lo]);
}

void uq_stats(const double *y, int N, struct uq_stats *st)
{
	double *s = xmalloc(sizeof(double) * (N > 0 ? N : 1)), mean = 0, ss = 0;
	int n = 0;

	for (int i = 0; i < N; i++)
		if (isfinite(y[i]))
			s[n++] = y[i];
	st->n = n;
	if (n == 0) {
		st->mean = st->std = st->p05 = st->p50 = st->p95 = NAN;
		free(s);
		return;
	}
	for (int i = 0; i < n; i++)
		mean += s[i];
	mean /= n;
	for (int i = 0; i < n; i++)
		ss += (s[i] - mean) * (s[i] - mean);
	st->mean = mean;
	st->std = n > 1 ? sqrt(ss / (n - 1)) : NAN;
	qsort(s, n, sizeof(double), cmp_double);
	st->p05 = quantile(s, n, 0.05);
	st->p50 = quantile(s, n, 0.50);
	st->p95 = quantile(s, n, 0.95);
	free(s);
}

void uq_wilson(int k, int n, double z, double *lo, double *hi)
{
	if (n <= 0) {
		*lo = 0;
		*hi = 1;
		return;
	}
	double p = (double)k / n, z2 = z * z, den = 1 + z2 / n;
	double mid = (p + z2 / (2.0 * n)) / den;
	double half = z * sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / den;
	*lo = fmax(0, mid - half);
	*hi = fmin(1, mid + half);
}

int uq_exceedance(const double *y, int N, double limit, double *p, double *ci)
{
	int n = 0, k = 0;

	for (int i = 0; i < N; i++)
		if (isfinite(y[i])) {
			n++;
			k += y[i] > limit;
		}
	*p = n ? (double)k / n : NAN;
	uq_wilson(k, n, 1.959963984540054, &ci[0], &ci[1]);
	return n;
}

/* The indices over the rows rows[m] (with repeats, for the bootstrap). */
static void sobol_estimate(int d, int N, const double *y, const int *rows,
			   int m, double *first, double *total)
{
	const double *fa = y, *fb = y + N;
	double mean = 0, var = 0;

	for (int j = 0; j < m; j++)
		mean += fa[rows[j]] + fb[rows[j]];
	mean /= 2.0 * m;
	for (int j = 0; j < m; j++)
		var += pow(fa[rows[j]] - mean, 2) + pow(fb[rows[j]] - mean, 2);
	var /= 2.0 * m - 1;
	for (int i = 0; i < d; i++) {
		const double *fab = y + (size_t)(2 + i) * N;
		double s = 0, t = 0;
		for (int j = 0; j < m; j++) {
			int r = rows[j];
			s += (fb[r] - mean) * (fab[r] - fa[r]);
			t += (fa[r] - fab[r]) * (fa[r] - fab[r]);
		}
		first[i] = var > 0 ? s / m / var : NAN;
		total[i] = var > 0 ? t / (2.0 * m) / var : NAN;
	}
}

int uq_sobol_indices(int d, int N, const double *y, int boot, uint64_t seed,
		     struct uq_sobol *out)
{
	int *rows = xmalloc(sizeof(int) * (N > 0 ? N : 1));
	int *rs = xmalloc(sizeof(int) * (N > 0 ? N : 1)), m = 0;
	double *first = xmalloc(sizeof(double) * d), *total = xmalloc(sizeof(double) * d);
	double *bf = NULL, *bt = NULL;
	struct rng r;

	for (int j = 0; j < N; j++) {
		int ok = isfinite(y[j]) && isfinite(y[N + j]);
		for (int i = 0; i < d && ok; i++)
			ok = isfinite(y[(size_t)(2 + i) * N + j]);
		if (ok)
			rows[m++] = j;
	}
	for (int i = 0; i < d; i++) {
		out[i].first = out[i].total = NAN;
		out[i].first_ci[0] = out[i].first_ci[1] = NAN;
		out[i].total_ci[0] = out[i].total_ci[1] = NAN;
	}
	if (m < 2)
		goto out;
	sobol_estimate(d, N, y, rows, m, first, total);
	for (int i = 0; i < d; i++) {
		out[i].first = first[i];
		out[i].total = total[i];
	}
	if (boot < 1 || !isfinite(first[0]))
		goto out;
	bf = xmalloc(sizeof(double) * boot * d);
	bt = xmalloc(sizeof(double) * boot * d);
	rng_init(&r, seed, 0x626f6f74, (uint64_t)N);
	for (int b = 0; b < boot; b++) {
		for (int j = 0; j < m; j++)
			rs[j] = rows[rng_int(&r, m)];
		sobol_estimate(d, N, y, rs, m, first, total);
		for (int i = 0; i < d; i++) {
			bf[(size_t)i * boot + b] = first[i];
			bt[(size_t)i * boot + b] = total[i];
		}
	}
	for (int i = 0; i < d; i++) {
		double *f = bf + (size_t)i * boot, *t = bt + (size_t)i * boot;
		qsort(f, boot, sizeof(double), cmp_double);
		qsort(t, boot, sizeof(double), cmp_double);
		out[i].first_ci[0] = quantile(f, boot, 0.025);
		out[i].first_ci[1] = quantile(f, boot, 0.975);
		out[i].total_ci[0] = quantile(t, boot, 0.025);
		out[i].total_ci[1] = quantile(t, boot, 0.975);
	}
out:
	free(rows);
	free(rs);
	free(first);
	free(total);
	free(bf);
	free(bt);
	return m;
}
