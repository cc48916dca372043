/*
 * iso18571.h - objective rating of a signal against a reference by
 * ISO/TS 18571:2014 (corridor, phase, magnitude, slope; SPEC 13).
 *
 * Both signals are resampled (linearly) onto one grid of ISO18571_DT_S
 * over the interval they share; N samples.  C is the reference, T the
 * evaluated signal.
 *
 *   corridor  Z = mean over the samples of
 *             1 when |C - T| <= d_i, 0 when >= d_o, else
 *             ((d_o - |C - T|) / (d_o - d_i))^kz,
 *             d_i = a0 max|C|, d_o = b0 max|C|, a0 0.05, b0 0.5, kz 2.
 *   phase     T shifted by m samples, |m| <= n_eps = floor(eps_p N),
 *             eps_p 0.2; the shift of largest cross-correlation of the
 *             overlapping parts (ties: the smallest |m|);
 *             E_P = ((n_eps - |m|) / n_eps)^kp, kp 1.
 *   magnitude on the overlapping parts after the shift, warped by dynamic
 *             time warping (|C_i - T_j| point cost, steps (1,0) (0,1)
 *             (1,1)): e = sum|T_w - C_w| / sum|C_w| along the path;
 *             E_M = ((eps_m - e) / eps_m)^km when e < eps_m, else 0;
 *             eps_m 0.5, km 1.
 *   slope     on the overlapping parts after the shift, the derivatives
 *             by forward differences (not smoothed): e = sum|T' - C'| /
 *             sum|C'|; E_S = ((eps_s - e) / eps_s)^ks, else 0; eps_s 2,
 *             ks 1.
 *   overall   R = 0.4 Z + 0.2 (E_P + E_M + E_S);
 *   grade     excellent R > 0.94, good > 0.80, fair > 0.58, else poor.
 */
#ifndef CRASHPULSE_ISO18571_H
#define CRASHPULSE_ISO18571_H

#include "../common/err.h"

#define ISO18571_DT_S 1e-4          /* the common grid: 10 kHz */
#define ISO18571_MAX_SAMPLES 10000  /* the DTW keeps N x N directions: 100 MB */

/* A uniformly sampled signal (borrowed). */
struct iso18571_signal {
	const double *y;
	int n;
	double t0_s, dt_s;
};

struct iso18571 {
	double corridor, phase, magnitude, slope, overall;
	int n;            /* samples on the common grid */
	double shift_s;   /* the phase shift found (T later than C: > 0) */
	const char *grade;
};

/* The grade of an overall rating. */
const char *iso18571_grade(double overall);

/* Rate the samples t[0..n) against c[0..n) on one grid (the step is
 * irrelevant to the scores).  0, or -1 with e (ERR_BAD_INPUT): fewer than
 * 3 samples or a reference that is zero throughout (a reference without
 * slope scores slope 0). */
int iso18571_rate_grid(const double *c, const double *t, int n, struct iso18571 *r,
		       struct err *e);

/* c and t resampled (linearly) onto the ISO18571_DT_S grid over the
 * interval they share: malloc'd, c's n samples then t's (*n_out each),
 * the first at *t0_s; NULL with e as iso18571_rate. */
double *iso18571_common(const struct iso18571_signal *c, const struct iso18571_signal *t,
			double *t0_s, int *n_out, struct err *e);

/* Rate t against the reference c over the interval they share, on the
 * ISO18571_DT_S grid.  0, or -1 with e: the signals do not overlap, the
 * interval holds more than ISO18571_MAX_SAMPLES, or as above. */
int iso18571_rate(const struct iso18571_signal *c, const struct iso18571_signal *t,
		  struct iso18571 *r, struct err *e);

#endif
