/*
 * This file contains the pulse-severity criteria of SPEC 13 over plain
 * sampled arrays (declared in metrics.h): the 3 ms clip, the occupant
 * load criterion (OLC), and the EN 1317-1 acceleration severity index
 * (ASI), theoretical head impact velocity (THIV) and post-impact head
 * deceleration (PHD) in their longitudinal reading.
 *
 * 3 ms clip: the highest level L such that the deceleration is at or
 * above L for a cumulative (not necessarily continuous) duration of at
 * least 3 ms.  The samples are joined by straight lines and the time
 * above L is measured exactly on each segment, so the answer does not
 * depend on the sample phase; L is found by bisection on the measure,
 * which is non-increasing in L, finished exactly on the linear piece
 * between two sample values (clip_compute).
 *
 * OLC (Euro NCAP, "Assessment protocol - adult occupant protection",
 * the OLC definition after Kübler et al.): a virtual occupant moves on
 * at the impact speed v0 until it has moved 65 mm relative to the
 * vehicle (t1); it then decelerates at the constant level OLC and comes
 * to the vehicle's velocity at the instant t2 at which it has moved a
 * further 235 mm relative to the vehicle (300 mm in all).  Both
 * conditions fix t2 from the vehicle's motion alone:
 *   s(t2) = v0 t2 - (v0 - v(t2)) (t2 - t1) / 2 - x(t2) = 0.300 m,
 *   OLC = (v0 - v(t2)) / (t2 - t1).
 * For a square pulse of level A from time zero this gives
 * OLC = A 0.300 / 0.235 (tests/test_severity.c).
 *
 * ASI (EN 1317-1:2010, 6.2): the largest 50 ms moving average of the
 * vehicle's acceleration over the limit 12 g (longitudinal: only the X
 * component, the lateral 9 g and vertical 10 g terms are absent).
 * THIV: the head flies on at v0 until it has moved Dx = 0.6 m relative
 * to the vehicle (longitudinal: the 0.3 m lateral distance does not
 * apply); THIV is the relative velocity then, km/h.  PHD: the largest
 * 10 ms moving average of the deceleration after that instant, g.
 * Simulated pulses are smooth, so no filter is applied here; a measured
 * channel is filtered by its caller (signal/).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "metrics.h"

/* A segment of the interpolant: its lower and upper end values and its
 * duration. */
struct seg {
	double lo, hi, dt;
};

/* Time the segments spend at or above L. */
static double above(const struct seg *sg, int m, double full, double L)
{
	double sum = full;

	for (int k = 0; k < m; k++) {
		const struct seg *q = &sg[k];
		if (q->lo >= L)
			sum += q->dt;
		else if (q->hi >= L)
			sum += q->dt * (q->hi - L) / (q->hi - q->lo);
	}
	return sum;
}

/* The clip level: the measure m(L) of {a >= L} is non-increasing, and
 * linear in L between consecutive sample values (each segment's share
 * is); bisection narrows [lo, hi] until no sample value lies strictly
 * inside, then the linear piece is solved.  Segments wholly at or above
 * hi count in full (full), those wholly below lo are dropped, so the
 * passes shrink to the few segments that cross the bracket. */
double clip_compute(const double *t, const double *a, int n, int stride,
		    double dur_s, double *t_s)
{
	static const double frac[] = {0.125, 0.5, 1};
	double lo = INFINITY, hi = -INFINITY, full = 0, L, amin, amax;
	struct seg *sg;
	int m = 0;

	*t_s = 0;
	if (n < 2)
		return n == 1 ? a[0] : 0;
	/* ternaries, not fmin/fmax: these loops run on every simulation and
	 * the library calls cost more than the rest (no NaN reaches here) */
	for (int i = 0; i < n; i++) {
		double u = a[i * stride];
		lo = u < lo ? u : lo;
		hi = u > hi ? u : hi;
	}
	amin = lo;
	amax = hi;
	sg = xmalloc(sizeof(*sg) * (size_t)(n - 1));
	/* a clip lies near the top of a pulse: try the segments reaching the
	 * top eighth of the range first (one pass), the top half, then all */
	for (int f = 0; f < 3; f++) {
		lo = amax - (amax - amin) * frac[f];
		m = 0;
		for (int i = 0; i + 1 < n; i++) {
			double u = a[i * stride], v = a[(i + 1) * stride];
			double smin = u < v ? u : v, smax = u < v ? v : u;
			if (smax < lo && f < 2)
				continue;
			sg[m].lo = smin;
			sg[m].hi = smax;
			sg[m].dt = t[i + 1] - t[i];
			m++;
		}
		if (above(sg, m, 0, lo) >= dur_s)
			break;
	}
	if (t[n - 1] - t[0] <= dur_s || above(sg, m, 0, hi) >= dur_s) {
		L = t[n - 1] - t[0] <= dur_s ? amin : hi;
		goto out;
	}
	/* m(lo) >= dur > m(hi) */
	for (int it = 0; it < 200; it++) {
		double mid = 0.5 * (lo + hi);
		int keep = 0, inside = 0;
		if (above(sg, m, full, mid) >= dur_s)
			lo = mid;
		else
			hi = mid;
		for (int k = 0; k < m; k++) {
			if (sg[k].hi < lo)
				continue;
			if (sg[k].lo >= hi) {
				full += sg[k].dt;
				continue;
			}
			inside |= (sg[k].lo > lo && sg[k].lo < hi) || (sg[k].hi > lo && sg[k].hi < hi);
			sg[keep++] = sg[k];
		}
		m = keep;
		if (!inside || !(mid > lo || mid < hi) || hi - lo <= 1e-13 * fmax(1, fabs(hi)))
			break;
	}
	/* m is linear on [lo, hi]: solve m(L) = dur there */
	double mlo = above(sg, m, full, lo), mhi = above(sg, m, full, hi);
	L = mlo > mhi ? lo + (hi - lo) * (mlo - dur_s) / (mlo - mhi) : lo;
	L = fmin(fmax(L, lo), hi);
out:
	free(sg);
	/* the time the clip level is first reached */
	for (int i = 0; i < n; i++)
		if (a[i * stride] >= L) {
			*t_s = t[i];
			if (i > 0 && a[(i - 1) * stride] < L)
				*t_s = t[i - 1] + (t[i] - t[i - 1]) * (L - a[(i - 1) * stride]) /
					(a[i * stride] - a[(i - 1) * stride]);
			break;
		}
	return L;
}

/* The vehicle's travel since t[0] (x given with the stride, or the
 * trapezoid integral of v). */
static void travel(const double *t, const double *v, const double *x, int n, int stride,
		   double *out)
{
	out[0] = 0;
	for (int i = 1; i < n; i++)
		out[i] = x ? x[i * stride] - x[0]
			   : out[i - 1] + 0.5 * (t[i] - t[i - 1]) * (v[(i - 1) * stride] + v[i * stride]);
}

/* The first time the relative travel v0 (t - t0) - x(t) reaches d, linear
 * between samples; -1 when it never does. */
static double free_flight(const double *t, const double *xv, int n, double v0, double d,
			  int *at)
{
	double prev = 0;

	for (int i = 0; i < n; i++) {
		double s = v0 * (t[i] - t[0]) - xv[i];
		if (s >= d) {
			*at = i;
			if (i == 0)
				return t[0];
			return t[i - 1] + (t[i] - t[i - 1]) * (d - prev) / (s - prev);
		}
		prev = s;
	}
	return -1;
}

void olc_compute(const double *t, const double *v, const double *x, int n, int stride,
		 struct olc *r)
{
	double *xv, v0, t1, gprev = 0;
	int i1 = 0;

	memset(r, 0, sizeof(*r));
	if (n < 2)
		return;
	xv = xmalloc(sizeof(double) * (size_t)n);
	travel(t, v, x, n, stride, xv);
	v0 = v[0];
	t1 = free_flight(t, xv, n, v0, OLC_FREE_M, &i1);
	for (int i = i1; t1 >= 0 && i < n; i++) {
		double vi = v[i * stride];
		double g = v0 * (t[i] - t[0]) - 0.5 * (v0 - vi) * (t[i] - t1) - xv[i] - OLC_TOTAL_M;
		if (t[i] > t1 && g >= 0) {
			double w = i > i1 && g > gprev ? -gprev / (g - gprev) : 1;
			double t2 = i > i1 ? t[i - 1] + w * (t[i] - t[i - 1]) : t[i];
			double v2 = i > i1 ? v[(i - 1) * stride] + w * (vi - v[(i - 1) * stride]) : vi;
			if (t2 > t1) {
				r->value_g = (v0 - v2) / (t2 - t1) / G_ACCEL;
				r->t1_s = t1;
				r->t2_s = t2;
			}
			break;
		}
		gprev = g;
	}
	free(xv);
}

/* The cumulative integral c at time te (linear between samples; j a
 * cursor at or before te's segment, moved on). */
static double c_at(const double *t, const double *c, int n, double te, int *j)
{
	while (*j + 1 < n && t[*j + 1] < te)
		(*j)++;
	if (*j + 1 >= n || te <= t[*j])
		return *j + 1 >= n ? c[n - 1] : c[*j];
	return c[*j] + (te - t[*j]) / (t[*j + 1] - t[*j]) * (c[*j + 1] - c[*j]);
}

/* The largest |mean| of a over windows of width w (s) starting at t_start
 * and at every sample after it (windows within the data; the whole span
 * from t_start when it is shorter than w), from the cumulative integral
 * c. */
static double max_window_mean(const double *t, const double *c, int n, double t_start,
			      double w)
{
	double best = 0, end = t[n - 1] * (1 + 1e-12), c0;
	int j = 0, js = 0, i = 0;

	c0 = c_at(t, c, n, t_start, &js);
	if (t[n - 1] - t_start <= w)
		return t[n - 1] > t_start ? fabs(c[n - 1] - c0) / (t[n - 1] - t_start) : 0;
	best = fabs(c_at(t, c, n, t_start + w, &j) - c0) / w;
	while (i < n && t[i] <= t_start)
		i++;
	for (; i < n && t[i] + w <= end; i++) {
		double v = fabs(c_at(t, c, n, t[i] + w, &j) - c[i]) / w;
		best = v > best ? v : best;
	}
	return best;
}

void en1317_compute(const double *t, const double *a, const double *v, const double *x,
		    int n, int stride, struct en1317 *r)
{
	double *c, *xv;
	int at = 0;

	memset(r, 0, sizeof(*r));
	if (n < 2)
		return;
	c = xmalloc(sizeof(double) * 2 * (size_t)n);
	xv = c + n;
	c[0] = 0;
	for (int i = 1; i < n; i++)
		c[i] = c[i - 1] + 0.5 * (t[i] - t[i - 1]) * (a[(i - 1) * stride] + a[i * stride]);
	r->asi = max_window_mean(t, c, n, t[0], ASI_WINDOW_S) / (ASI_LIMIT_X_G * G_ACCEL);
	travel(t, v, x, n, stride, xv);
	double tf = free_flight(t, xv, n, v[0], THIV_DX_M, &at);
	if (tf >= 0) {
		double vt = v[at * stride];
		if (at > 0) {
			double u = (tf - t[at - 1]) / (t[at] - t[at - 1]);
			vt = v[(at - 1) * stride] + u * (v[at * stride] - v[(at - 1) * stride]);
		}
		r->thiv_kmh = fabs(v[0] - vt) * 3.6;
		r->thiv_t_s = tf;
		r->phd_g = max_window_mean(t, c, n, tf, PHD_WINDOW_S) / G_ACCEL;
	}
	free(c);
}
