/*
 * This file contains the ISO/TS 18571 rating; the formulas and their
 * parameters are in iso18571.h.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "iso18571.h"

#define A0 0.05
#define B0 0.5
#define KZ 2.0
#define EPS_P 0.2
#define EPS_M 0.5
#define EPS_S 2.0

const char *iso18571_grade(double r)
{
	return r > 0.94 ? "excellent" : r > 0.80 ? "good" : r > 0.58 ? "fair" : "poor";
}

static double corridor(const double *c, const double *t, int n, double cmax)
{
	double di = A0 * cmax, dd = B0 * cmax, sum = 0;

	for (int i = 0; i < n; i++) {
		double d = fabs(c[i] - t[i]);
		sum += d <= di ? 1 : d >= dd ? 0 : pow((dd - d) / (dd - di), KZ);
	}
	return sum / n;
}

/* Pearson correlation of c[0..m) and t[0..m). */
static double correlation(const double *c, const double *t, int m)
{
	double mc = 0, mt = 0, sct = 0, scc = 0, stt = 0;

	for (int i = 0; i < m; i++) {
		mc += c[i];
		mt += t[i];
	}
	mc /= m;
	mt /= m;
	for (int i = 0; i < m; i++) {
		sct += (c[i] - mc) * (t[i] - mt);
		scc += (c[i] - mc) * (c[i] - mc);
		stt += (t[i] - mt) * (t[i] - mt);
	}
	return scc > 0 && stt > 0 ? sct / sqrt(scc * stt) : 0;
}

/* The shift m (|m| <= neps) of largest correlation of c[i] and t[i + m]. */
static int best_shift(const double *c, const double *t, int n, int neps)
{
	double best = -INFINITY;
	int bm = 0;

	for (int a = 0; a <= neps; a++)
		for (int s = 1; s >= -1; s -= 2) {
			int m = s * a, len = n - a;
			double r;
			if (a == 0 && s < 0)
				continue;
			if (len < 2)
				continue;
			r = m >= 0 ? correlation(c, t + m, len) : correlation(c - m, t, len);
			if (r > best + 1e-14) {
				best = r;
				bm = m;
			}
		}
	return bm;
}

/* The DTW magnitude error of c[0..m) and t[0..m). */
static double dtw_error(const double *c, const double *t, int m)
{
	uint8_t *dir = malloc((size_t)m * (size_t)m);
	double *prev = xmalloc(sizeof(double) * 2 * (size_t)m), *cur = prev + m;
	double num = 0, den = 0;
	int i, j;

	if (!dir)
		abort();
	for (i = 0; i < m; i++) {
		for (j = 0; j < m; j++) {
			double d = fabs(c[i] - t[j]), best;
			uint8_t k = 0;
			if (i == 0 && j == 0) {
				best = 0;
			} else if (i == 0) {
				best = cur[j - 1], k = 1;
			} else if (j == 0) {
				best = prev[j], k = 2;
			} else {
				best = prev[j - 1];
				if (prev[j] < best)
					best = prev[j], k = 2;
				if (cur[j - 1] < best)
					best = cur[j - 1], k = 1;
			}
			cur[j] = best + d;
			dir[(size_t)i * m + j] = k;
		}
		memcpy(prev, cur, sizeof(double) * (size_t)m);
	}
	i = j = m - 1;
	for (;;) {
		num += fabs(t[j] - c[i]);
		den += fabs(c[i]);
		if (i == 0 && j == 0)
			break;
		switch (dir[(size_t)i * m + j]) {
		case 0: i--, j--; break;
		case 1: j--; break;
		default: i--; break;
		}
	}
	free(dir);
	free(prev);
	return den > 0 ? num / den : INFINITY;
}

static double slope_error(const double *c, const double *t, int m)
{
	double num = 0, den = 0;

	for (int i = 0; i + 1 < m; i++) {
		double dc = c[i + 1] - c[i], dt = t[i + 1] - t[i];
		num += fabs(dt - dc);
		den += fabs(dc);
	}
	return den > 0 ? num / den : INFINITY;
}

static double score(double eps, double err)
{
	return err < eps ? (eps - err) / eps : 0;
}

int iso18571_rate_grid(const double *c, const double *t, int n, struct iso18571 *r,
		       struct err *e)
{
	double cmax = 0;
	int neps, m, len;
	const double *cs, *ts;

	memset(r, 0, sizeof(*r));
	if (n < 3)
		return err_set(e, ERR_BAD_INPUT, "iso18571: %d common samples, at least 3 needed", n);
	if (n > ISO18571_MAX_SAMPLES)
		return err_set(e, ERR_TOO_LARGE, "iso18571: %d common samples, at most %d (%g s at %g Hz)",
			       n, ISO18571_MAX_SAMPLES, ISO18571_MAX_SAMPLES * ISO18571_DT_S,
			       1 / ISO18571_DT_S);
	for (int i = 0; i < n; i++)
		cmax = fmax(cmax, fabs(c[i]));
	if (!(cmax > 0))
		return err_set(e, ERR_BAD_INPUT, "iso18571: the reference is zero throughout");
	r->n = n;
	r->corridor = corridor(c, t, n, cmax);
	neps = (int)floor(EPS_P * n);
	m = best_shift(c, t, n, neps);
	r->phase = neps > 0 ? (double)(neps - abs(m)) / neps : 1;
	len = n - abs(m);
	cs = m >= 0 ? c : c - m;
	ts = m >= 0 ? t + m : t;
	r->magnitude = score(EPS_M, dtw_error(cs, ts, len));
	r->slope = score(EPS_S, slope_error(cs, ts, len));
	r->overall = 0.4 * r->corridor + 0.2 * (r->phase + r->magnitude + r->slope);
	r->grade = iso18571_grade(r->overall);
	r->shift_s = m;  /* in samples here; iso18571_rate scales it */
	return 0;
}

/* s at time x, linear between samples (x within the signal's span). */
static double sample_at(const struct iso18571_signal *s, double x)
{
	double u = (x - s->t0_s) / s->dt_s;
	int i = (int)floor(u);

	if (i < 0)
		return s->y[0];
	if (i >= s->n - 1)
		return s->y[s->n - 1];
	return s->y[i] + (u - i) * (s->y[i + 1] - s->y[i]);
}

double *iso18571_common(const struct iso18571_signal *c, const struct iso18571_signal *t,
			double *t0_s, int *n_out, struct err *e)
{
	double lo = fmax(c->t0_s, t->t0_s);
	double hi = fmin(c->t0_s + (c->n - 1) * c->dt_s, t->t0_s + (t->n - 1) * t->dt_s);
	double *cy;
	long n;

	if (!(hi > lo)) {
		err_set(e, ERR_BAD_INPUT, "iso18571: the signals share no time (reference %g to %g s, evaluated %g to %g s)",
			c->t0_s, c->t0_s + (c->n - 1) * c->dt_s, t->t0_s,
			t->t0_s + (t->n - 1) * t->dt_s);
		return NULL;
	}
	n = (long)floor((hi - lo) / ISO18571_DT_S * (1 + 1e-12)) + 1;
	if (n > ISO18571_MAX_SAMPLES) {
		err_set(e, ERR_TOO_LARGE, "iso18571: the shared interval %g to %g s holds %ld samples at %g Hz, at most %d",
			lo, hi, n, 1 / ISO18571_DT_S, ISO18571_MAX_SAMPLES);
		return NULL;
	}
	cy = xmalloc(sizeof(double) * 2 * (size_t)n);
	for (long i = 0; i < n; i++) {
		double x = lo + i * ISO18571_DT_S;
		cy[i] = sample_at(c, x);
		cy[n + i] = sample_at(t, x);
	}
	*t0_s = lo;
	*n_out = (int)n;
	return cy;
}

int iso18571_rate(const struct iso18571_signal *c, const struct iso18571_signal *t,
		  struct iso18571 *r, struct err *e)
{
	double t0, *cy;
	int n, rc;

	memset(r, 0, sizeof(*r));
	if (!(cy = iso18571_common(c, t, &t0, &n, e)))
		return -1;
	rc = iso18571_rate_grid(cy, cy + n, n, r, e);
	r->shift_s *= ISO18571_DT_S;
	free(cy);
	return rc;
}
