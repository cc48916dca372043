/*
 * This file contains the fast non-stiff integrator (dopri.h): the
 * Dormand-Prince 5(4) pair with Hairer's 4th-order continuous extension,
 * written after DOPRI5 (E. Hairer, S. P. Norsett, G. Wanner, Solving
 * Ordinary Differential Equations I, 2nd ed., Springer 1993, II.4-II.6 and
 * the code dopri5.f: the PI step control, the initial step guess and the
 * stiffness test are theirs).
 *
 * Why not CVODE here: on these 4-11 state systems CVODE's cost is its
 * generic N_Vector machinery (a few microseconds per step), not the model.
 * Here a step is 6 calls of the model's rhs on plain arrays.
 *
 * Events follow the CVODE driver (solve.c) exactly in meaning: after each
 * accepted step the model's switching functions are evaluated at its end;
 * a sign change (or an exact zero reached from a non-zero value) is
 * located on the dense output by the Illinois-modified secant method that
 * CVODE's root finder uses, to a tolerance of 100 eps (|t| + |h|), and the
 * step is cut at the right-hand end of the final bracket, past the switch.
 * The mode is updated there (on_root) and the integration restarts, so no
 * step straddles a switch.  A function exactly zero at a step start takes
 * no part in that step (as CVODE's inactive components).
 *
 * Energies: y = [state | dissipated | viscous] of every element; the
 * energies ride on the same stages (a 5th-order quadrature) but take no
 * part in the error norm or the stiffness test.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include "dopri.h"
#include "../common/clock.h"

/* Dormand & Prince (1980), HNW I table 5.2: nodes and coefficients. */
static const double dp_c[7] = {0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1, 1};
static const double dp_a[7][6] = {
	{0},
	{0.2},
	{3.0 / 40, 9.0 / 40},
	{44.0 / 45, -56.0 / 15, 32.0 / 9},
	{19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
	{9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176,
	 -5103.0 / 18656},
	{35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84},
};
/* 5th- minus 4th-order weights: the local error estimate. */
static const double dp_e[7] = {
	71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200,
	22.0 / 525, -1.0 / 40,
};
/* Dense output weights (dopri5.f, CONTD5). */
static const double dp_d[7] = {
	-12715105075.0 / 11282082432.0, 0, 87487479700.0 / 32700410799.0,
	-10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
	-1453857185.0 / 822651844.0, 69997945.0 / 29380423.0,
};

/* The PI controller of dopri5.f: beta 0.04, safety 0.9, the step may
 * shrink by at most 10x and grow by at most 5x... */
#define DP_BETA 0.04
#define DP_SAFE 0.9
#define DP_FAC_MIN 0.2
#define DP_FAC_MAX 10.0
/* ...and h |lambda| above 3.25 (DP5's real stability limit is ~3.3) on
 * 15 accepted steps without 6 in a row below it means stiffness. */
#define DP_STIFF_HLAMBDA 3.25
#define DP_STIFF_HITS 15
#define DP_STIFF_CLEAR 6

/* The model's derivative, extended by the element powers (the energies'
 * derivatives) unless power is 0.  The model's rhs convention: 0, > 0
 * retry, < 0 fatal. */
static int dp_f(struct dopri *d, double t, const double *y, double *f,
		int power)
{
	const struct model_inst *mi = d->mi;
	const struct model *m = mi->m;
	struct model_out o;
	int ne = m->n_elems, n = d->n;

	d->nfe++;
	if (power && m->rhs_power)
		return m->rhs_power(mi, &d->md, t, y, f, f + n, f + n + ne);
	int rc = m->rhs(mi, &d->md, t, y, f);
	if (rc || !power)
		return rc;
	m->outputs(mi, &d->md, t, y, &o);
	for (int k = 0; k < ne; k++) {
		f[n + k] = o.pdiss[k];
		f[n + ne + k] = o.pvisc[k];
	}
	return 0;
}

/* Two components at a time (GCC/Clang vector extension, SSE2 on any
 * x86-64): the stages, the continuous extension and its evaluation at
 * every one of the 10 kHz samples; the compiler does not vectorise these
 * loops by itself at -O2.  dp_interp runs over an even count (dp_dense
 * zeroes the pad); the others take the last odd component alone. */
typedef double dp_v2 __attribute__((vector_size(16)));

static inline dp_v2 dp_load2(const double *p)
{
	dp_v2 v;
	memcpy(&v, p, sizeof(v));
	return v;
}

/* Stage s's argument y + h sum_j a_sj k_j over the n model states only:
 * no rhs reads the energies, so their stage values are never needed.
 * Inlined with a constant s, the sum unrolls. */
static inline void dp_stage_y(struct dopri *d, int s, double h, double *ys)
{
	const double *a = dp_a[s];
	dp_v2 hv = {h, h};
	int i = 0;

	for (; i + 1 < d->n; i += 2) {
		dp_v2 acc = {0, 0};
#pragma GCC unroll 7
		for (int j = 0; j < s; j++)
			acc += a[j] * dp_load2(&d->k[j][i]);
		dp_v2 v = dp_load2(&d->y[i]) + hv * acc;
		memcpy(&ys[i], &v, sizeof(v));
	}
	for (; i < d->n; i++) {
		double acc = 0;
#pragma GCC unroll 7
		for (int j = 0; j < s; j++)
			acc += a[j] * d->k[j][i];
		ys[i] = d->y[i] + h * acc;
	}
}

/* The weighted RMS norm of the local error estimate (states only). */
static double dp_error(const struct dopri *d, double h, double rtol,
		       double atol)
{
	double sum = 0;

	for (int i = 0; i < d->n; i++) {
		double ei = 0;
#pragma GCC unroll 7
		for (int j = 0; j < 7; j++)
			ei += dp_e[j] * d->k[j][i];
		/* finite states (the rhs rejects others): a plain max, not
		 * libm's fmax call */
		double ya = fabs(d->y[i]), yb = fabs(d->y1[i]);
		double sk = atol + rtol * (ya > yb ? ya : yb);
		sum += (h * ei / sk) * (h * ei / sk);
	}
	return sqrt(sum / d->n);
}

/* One trial step of size h to t1 from (t, y, k[0]): stages 2-7 (the 7th
 * at the 5th-order solution y1, FSAL), the energies at t1 by the same
 * weights, the error norm in *err. */
static int dp_attempt(struct dopri *d, double h, double t1, double rtol,
		      double atol, double *err)
{
	int rc;

	/* Stage 2 has weight 0 in the solution, the error estimate and the
	 * dense output (b2 = e2 = d2 = 0): only the states need its slope. */
#define DP_STAGE(s, ys, ts)                                             \
	do {                                                            \
		dp_stage_y(d, s, h, ys);                                \
		if ((rc = dp_f(d, ts, ys, d->k[s], s != 1)))            \
			return rc;                                      \
	} while (0)
	DP_STAGE(1, d->yt, d->t + dp_c[1] * h);
	DP_STAGE(2, d->yt, d->t + dp_c[2] * h);
	DP_STAGE(3, d->yt, d->t + dp_c[3] * h);
	DP_STAGE(4, d->yt, d->t + dp_c[4] * h);
	DP_STAGE(5, d->ys, d->t + h);
	for (int i = d->n; i < d->N; i++) {
		double acc = 0;
#pragma GCC unroll 7
		for (int j = 0; j < 6; j++)
			acc += dp_a[6][j] * d->k[j][i];
		d->y1[i] = d->y[i] + h * acc;
	}
	DP_STAGE(6, d->y1, t1);
#undef DP_STAGE
	*err = dp_error(d, h, rtol, atol);
	return 0;
}

/* The next step size from this one's error; *reject carries whether the
 * previous trial was rejected (then an accepted step may not grow). */
static double dp_next_h(struct dopri *d, double h, double err, int *reject)
{
	double fac11 = pow(err, 0.2 - DP_BETA * 0.75);

	if (err > 1) {
		*reject = 1;
		return h / fmin(1 / DP_FAC_MIN, fac11 / DP_SAFE);
	}
	double fac = fac11 / pow(d->facold, DP_BETA);
	fac = fmax(1 / DP_FAC_MAX, fmin(1 / DP_FAC_MIN, fac / DP_SAFE));
	double hnew = h / fac;
	d->facold = fmax(err, 1e-4);
	if (*reject)
		hnew = fmin(hnew, h);
	*reject = 0;
	return hnew;
}

/* Hairer's test on an accepted step: 1 when it says stiff. */
static int dp_stiff(struct dopri *d, double h)
{
	double num = 0, den = 0;

	for (int i = 0; i < d->n; i++) {
		double a = d->k[6][i] - d->k[5][i], b = d->y1[i] - d->ys[i];
		num += a * a;
		den += b * b;
	}
	if (den > 0 && h * sqrt(num / den) > DP_STIFF_HLAMBDA) {
		d->stiff_misses = 0;
		return ++d->stiff_hits >= DP_STIFF_HITS;
	}
	if (++d->stiff_misses >= DP_STIFF_CLEAR)
		d->stiff_hits = 0;
	return 0;
}

/* The first step (dopri5.f, HINIT): from the sizes of y and y' and a
 * finite-difference estimate of y''. */
static double dp_hinit(struct dopri *d, double hmax)
{
	double dnf = 0, dny = 0, der2 = 0, h;

	for (int i = 0; i < d->n; i++) {
		double sk = d->atol + d->rtol * fabs(d->y[i]);
		dnf += (d->k[0][i] / sk) * (d->k[0][i] / sk);
		dny += (d->y[i] / sk) * (d->y[i] / sk);
	}
	h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * sqrt(dny / dnf);
	h = fmin(h, hmax);
	for (int i = 0; i < d->N; i++)
		d->yt[i] = d->y[i] + h * d->k[0][i];
	if (dp_f(d, d->t + h, d->yt, d->k[1], 0))
		return fmin(1e-6, hmax);
	for (int i = 0; i < d->n; i++) {
		double sk = d->atol + d->rtol * fabs(d->y[i]);
		double q = (d->k[1][i] - d->k[0][i]) / sk;
		der2 += q * q;
	}
	double der12 = fmax(sqrt(der2) / h, sqrt(dnf));
	double h1 = der12 <= 1e-15 ? fmax(1e-6, h * 1e-3)
				   : pow(0.01 / der12, 0.2);
	return fmin(fmin(100 * h, h1), hmax);
}

/* Coefficients of the continuous extension of the accepted step. */
static void dp_dense(struct dopri *d, double h)
{
	dp_v2 hv = {h, h};
	int i = 0;

	for (; i + 1 < d->N; i += 2) {
		dp_v2 y0 = dp_load2(&d->y[i]), dy = dp_load2(&d->y1[i]) - y0;
		dp_v2 bsp = hv * dp_load2(&d->k[0][i]) - dy, acc = {0, 0};
#pragma GCC unroll 7
		for (int j = 0; j < 7; j++)
			acc += dp_d[j] * dp_load2(&d->k[j][i]);
		dp_v2 r3 = dy - hv * dp_load2(&d->k[6][i]) - bsp, r4 = hv * acc;
		memcpy(&d->r[0][i], &y0, sizeof(y0));
		memcpy(&d->r[1][i], &dy, sizeof(dy));
		memcpy(&d->r[2][i], &bsp, sizeof(bsp));
		memcpy(&d->r[3][i], &r3, sizeof(r3));
		memcpy(&d->r[4][i], &r4, sizeof(r4));
	}
	for (; i < d->N; i++) {
		double dy = d->y1[i] - d->y[i], bsp = h * d->k[0][i] - dy, acc = 0;
#pragma GCC unroll 7
		for (int j = 0; j < 7; j++)
			acc += dp_d[j] * d->k[j][i];
		d->r[0][i] = d->y[i];
		d->r[1][i] = dy;
		d->r[2][i] = bsp;
		d->r[3][i] = dy - h * d->k[6][i] - bsp;
		d->r[4][i] = h * acc;
	}
	if (d->N & 1)           /* the pad dp_interp reads */
		for (int k = 0; k < 5; k++)
			d->r[k][d->N] = 0;
}

/* The continuous extension at t, components from (even) up to to (the
 * pair holding to - 1 included): each component the same bits whatever
 * the range (a lean trace interpolates its energies apart). */
static void dp_interp_range(const struct dopri *d, double t, double *y,
			    int from, int to)
{
	double th = (t - d->t) / d->h, th1 = 1 - th;
	dp_v2 a = {th, th}, b = {th1, th1};

	for (int i = from; i < to; i += 2) {
		dp_v2 v = dp_load2(&d->r[0][i]) + a * (dp_load2(&d->r[1][i]) +
			  b * (dp_load2(&d->r[2][i]) + a * (dp_load2(&d->r[3][i]) +
			  b * dp_load2(&d->r[4][i]))));
		memcpy(&y[i], &v, sizeof(v));
	}
}

static void dp_interp(const struct dopri *d, double t, double *y)
{
	dp_interp_range(d, t, y, 0, d->N);
}

/* Does g cross zero from glo to ghi?  Zero at the left end: inactive. */
static int dp_crossed(double glo, double ghi)
{
	return glo != 0 && (ghi == 0 || (glo < 0) != (ghi < 0));
}

/* Which bracket holds a crossing: 2 a sign change (and *imax the
 * component nearest its far end), 1 only exact zeros at the right end,
 * 0 none. */
static int dp_bracket(const double *glo, const double *ghi, int nr, int *imax)
{
	double best = -1;
	int zero = 0;

	for (int i = 0; i < nr; i++) {
		if (!dp_crossed(glo[i], ghi[i]))
			continue;
		if (ghi[i] == 0) {
			zero = 1;
			continue;
		}
		double frac = fabs(ghi[i] / (ghi[i] - glo[i]));
		if (frac > best) {
			best = frac;
			*imax = i;
		}
	}
	return best >= 0 ? 2 : zero;
}

/* A trial point of the secant step kept 0.1-0.5 of the bracket inside
 * it when the secant lands within ttol / 2 of an end (CVODE's rule). */
static double dp_secant(double tlo, double thi, double glo, double ghi,
			double alph, double ttol)
{
	double tmid = thi - (thi - tlo) * ghi / (ghi - alph * glo);
	double fracint = fabs(thi - tlo) / ttol;
	double fracsub = fracint > 5 ? 0.1 : 0.5 / fracint;

	if (fabs(tmid - tlo) < 0.5 * ttol)
		tmid = tlo + fracsub * (thi - tlo);
	if (fabs(thi - tmid) < 0.5 * ttol)
		tmid = thi - fracsub * (thi - tlo);
	return tmid;
}

/* Locate the first switch in (d->t, t1] (g0 at d->t, g1 at t1) on the
 * dense output; fill d->found; return the switch time, past the root. */
static double dp_locate(struct dopri *d, double t1)
{
	const struct model *m = d->mi->m;
	int nr = m->n_roots, imax = 0, side = 0, sideprev = -1;
	double glo[MODEL_MAX_ROOTS], ghi[MODEL_MAX_ROOTS];
	double tlo = d->t, thi = t1, alph = 1;
	double ttol = 100 * DBL_EPSILON * (fabs(d->t) + fabs(d->h));
	size_t sz = sizeof(double) * (size_t)nr;

	memcpy(glo, d->g0, sz);
	memcpy(ghi, d->g1, sz);
	int kind = dp_bracket(glo, ghi, nr, &imax);
	while (kind == 2 && fabs(thi - tlo) > ttol) {
		alph = sideprev == side ? (side == 2 ? 2 * alph : 0.5 * alph) : 1;
		double tm = dp_secant(tlo, thi, glo[imax], ghi[imax], alph, ttol);
		dp_interp(d, tm, d->yt);
		m->roots(d->mi, &d->md, tm, d->yt, d->gm);
		sideprev = side;
		int k = dp_bracket(glo, d->gm, nr, &imax);
		if (k) {
			thi = tm;
			memcpy(ghi, d->gm, sz);
			side = 1;
			if (k == 1)
				break;
		} else {
			tlo = tm;
			memcpy(glo, d->gm, sz);
			side = 2;
			dp_bracket(glo, ghi, nr, &imax);
		}
	}
	for (int i = 0; i < nr; i++)
		d->found[i] = dp_crossed(glo[i], ghi[i]) ? (glo[i] < 0 ? 1 : -1) : 0;
	return thi;
}

/* A lean trace's energies of sample i at ti from the dense output. */
static void dp_energies_at(struct dopri *d, struct trace *tr, int i, double ti)
{
	dp_interp_range(d, ti, d->yt, d->n & ~1, d->N);
	trace_energies(tr, d->mi, i, d->yt);
}

/* Samples i with i / rate <= tend from the dense output. */
static void dp_emit(struct dopri *d, struct trace *tr, int *i,
		    double rate, double tend)
{
	int cand = -1;

	for (; *i < tr->n; (*i)++) {
		double ti = *i / rate;
		if (ti > tend)
			break;
		if (!tr->lean) {
			dp_interp(d, ti, d->yt);
			trace_record(tr, d->mi, &d->md, *i, ti, d->yt);
			continue;
		}
		/* the states; the energies where the trace keeps them: the
		 * first and last samples, and of this step's new crush
		 * maxima the last (an earlier one cannot be the peak) */
		dp_interp_range(d, ti, d->yt, 0, d->n);
		int need = trace_record_lean(tr, d->mi, &d->md, *i, ti, d->yt);
		if (need == 2)
			dp_energies_at(d, tr, *i, ti);
		else if (need)
			cand = *i;
	}
	if (cand >= 0)
		dp_energies_at(d, tr, cand, cand / rate);
}

/* The slope k[0] at a (re)start (d->t, d->y). */
static int dp_slope(struct dopri *d, struct err *e)
{
	if (dp_f(d, d->t, d->y, d->k[0], 1))
		return err_set(e, ERR_INTERNAL, "solver: model rhs failed at t = %.6g s",
			       d->t);
	return 0;
}

/* The switching functions g0 at a (re)start, before the step d->hnext.
 * One exactly zero there (a history reset by the switch: d - d_max at an
 * unload) takes its sign from a tenth of that step on, at an Euler
 * predictor, as CVODE's root finder does (cvRcheck1), so a member that
 * reloads within the first step is not missed. */
static void dp_roots_start(struct dopri *d)
{
	const struct model *m = d->mi->m;
	int nr = m->n_roots, zero = 0;

	if (!nr)
		return;
	m->roots(d->mi, &d->md, d->t, d->y, d->g0);
	for (int i = 0; i < nr; i++)
		zero |= d->g0[i] == 0;
	if (!zero)
		return;
	double ttol = 100 * DBL_EPSILON * (fabs(d->t) + fabs(d->hnext));
	double dt = fmax(ttol, 0.1 * d->hnext);
	for (int i = 0; i < d->n; i++)
		d->yt[i] = d->y[i] + dt * d->k[0][i];
	m->roots(d->mi, &d->md, d->t + dt, d->yt, d->gm);
	for (int i = 0; i < nr; i++)
		if (d->g0[i] == 0)
			d->g0[i] = d->gm[i];
}

/* A switch at ts (d->found): samples before it, the mode update, the
 * restart.  0, or -1 with e set. */
static int dp_switch(struct dopri *d, struct trace *tr,
		     const struct solve_opts *o, int *i, double ts,
		     struct err *e)
{
	const struct model *m = d->mi->m;
	struct model_out mo;

	dp_emit(d, tr, i, o->sample_rate_hz, ts);
	if (ts - d->t_switch <= 100 * DBL_EPSILON * (fabs(ts) + fabs(d->h)))
		d->stalled++;
	else
		d->stalled = 0;
	d->t_switch = ts;
	if (d->stalled >= DOPRI_STALL_SWITCHES || ++tr->switches > o->max_switches)
		return DOPRI_STALLED;
	dp_interp(d, ts, d->y);
	m->on_root(d->mi, &d->md, ts, d->y, d->found);
	m->outputs(d->mi, &d->md, ts, d->y, &mo);
	tr->flags_any |= mo.flags;
	d->t = ts;
	if (dp_slope(d, e))
		return -1;
	dp_roots_start(d);
	return 0;
}

/* After an accepted step to t1: switches, samples, the next start. */
static int dp_accept(struct dopri *d, struct trace *tr,
		     const struct solve_opts *o, int *i, double t1,
		     struct err *e)
{
	const struct model *m = d->mi->m;
	int nr = m->n_roots, imax;

	dp_dense(d, d->h);
	if (nr) {
		m->roots(d->mi, &d->md, t1, d->y1, d->g1);
		if (dp_bracket(d->g0, d->g1, nr, &imax))
			return dp_switch(d, tr, o, i, dp_locate(d, t1), e);
	}
	dp_emit(d, tr, i, o->sample_rate_hz, t1);
	d->t = t1;
	memcpy(d->y, d->y1, sizeof(double) * (size_t)d->N);
	memcpy(d->k[0], d->k[6], sizeof(double) * (size_t)d->N);
	memcpy(d->g0, d->g1, sizeof(double) * (size_t)nr);
	return 0;
}

/* One trial step from d->t with *h (updated for the next trial).
 * 0 rejected or accepted, DOPRI_STIFF, or -1 with e set. */
static int dp_trial(struct dopri *d, struct trace *tr,
		    const struct solve_opts *o, int *i, double *h,
		    int *reject, struct err *e)
{
	double T = o->end_time_s, err, t1;
	double hmin = 16 * DBL_EPSILON * fmax(fabs(d->t), 1e-3);

	if (T - d->t <= hmin) {
		/* a switch a rounding error before the end: nothing left */
		d->t = T;
		return 0;
	}
	if (++d->steps > o->max_steps || d->steps > o->stiff_steps || *h <= hmin)
		return DOPRI_STIFF;
	/* the last step ends at T exactly, none a sliver before it */
	int last = d->t + 1.01 * *h >= T;
	if (last)
		*h = T - d->t;
	t1 = last ? T : d->t + *h;
	d->h = *h;
	int rc = dp_attempt(d, *h, t1, d->rtol, d->atol, &err);
	if (rc < 0)
		return err_set(e, ERR_INTERNAL, "solver: model rhs failed at t = %.6g s",
			       d->t);
	if (rc > 0) {
		d->rejected++;
		*h *= 0.25;
		*reject = 1;
		return 0;
	}
	double hnew = dp_next_h(d, *h, err, reject);
	if (d->hmax > 0)
		hnew = fmin(hnew, d->hmax);
	double hold = *h;
	*h = hnew;
	if (*reject) {
		d->rejected++;
		return 0;
	}
	if (dp_stiff(d, hold))
		return DOPRI_STIFF;
	d->hnext = hnew;
	return dp_accept(d, tr, o, i, t1, e);
}

int dopri_run(struct dopri *d, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e)
{
	const struct model *m = mi->m;
	double t0 = clock_mono_s(), T = o->end_time_s;
	int i = 0, reject = 0, rc = 0;

	d->mi = mi;
	d->n = m->n_state;
	d->N = m->n_state + 2 * m->n_elems;
	if (trace_begin(tr, mi, o, d->y, &d->md, e))
		return -1;
	tr->method = "dopri5";
	double f = m->dopri_tol_factor > 0 ? m->dopri_tol_factor : 1;
	d->rtol = tr->rtol = f * o->rtol;
	d->atol = tr->atol = f * o->atol;
	d->t = 0;
	d->steps = d->rejected = d->nfe = 0;
	d->facold = 1e-4;
	d->stiff_hits = d->stiff_misses = 0;
	d->t_switch = -1;
	d->stalled = 0;
	trace_record(tr, mi, &d->md, i++, 0, d->y);
	if (dp_slope(d, e))
		return -1;
	d->hmax = o->max_step_s;
	if (m->dopri_max_step_s > 0 && (!(d->hmax > 0) || m->dopri_max_step_s < d->hmax))
		d->hmax = m->dopri_max_step_s;
	double hmax = d->hmax > 0 ? fmin(d->hmax, T) : T;
	double h = dp_hinit(d, hmax);
	d->hnext = h;
	dp_roots_start(d);
	while (d->t < T && rc == 0)
		rc = dp_trial(d, tr, o, &i, &h, &reject, e);
	if (rc == 0 && i < tr->n)
		/* rounding of the last sample time */
		trace_record(tr, mi, &d->md, i++, T, d->y);
	tr->steps = d->steps - d->rejected;
	tr->rhs_evals = d->nfe;
	tr->wall_s = clock_mono_s() - t0;
	return rc;
}
