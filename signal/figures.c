/*
 * This file contains integration, resultants and the vehicle and head
 * figures of a measured test; the definitions are in figures.h.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "figures.h"
#include "j211.h"
#include "units.h"

void figures_integrate(const double *y, int n, double dt, double y0, double *out)
{
	if (n <= 0)
		return;
	out[0] = y0;
	for (int i = 1; i < n; i++)
		out[i] = out[i - 1] + 0.5 * dt * (y[i - 1] + y[i]);
}

int figures_common_span(const struct sig_channel *const ch[], int k, int off[], int *n,
			char *warn, size_t wsz, struct err *e)
{
	const struct sig_channel *a = ch[0];
	double lo = -INFINITY, hi = INFINITY;

	if (warn && wsz)
		warn[0] = 0;
	for (int i = 1; i < k; i++) {
		const struct sig_channel *b = ch[i];
		double u = (b->t0_s - a->t0_s) / a->dt_s;
		if (fabs(a->dt_s - b->dt_s) > 1e-9 * a->dt_s)
			return err_set(e, ERR_BAD_INPUT, "mixed sampling intervals in a resultant: %s %g s, %s %g s",
				       a->code, a->dt_s, b->code, b->dt_s);
		if (fabs(u - floor(u + 0.5)) > 1e-6)
			return err_set(e, ERR_BAD_INPUT, "mixed first sample times in a resultant: %s %g s, %s %g s (not a whole number of samples apart)",
				       a->code, a->t0_s, b->code, b->t0_s);
	}
	int first = 0, last = 0;  /* the channels that start last, end first */
	for (int i = 0; i < k; i++) {
		if (ch[i]->t0_s > lo + 1e-6 * a->dt_s) {
			lo = ch[i]->t0_s;
			first = i;
		}
		if (sig_time(ch[i], ch[i]->n - 1) < hi - 1e-6 * a->dt_s) {
			hi = sig_time(ch[i], ch[i]->n - 1);
			last = i;
		}
	}
	*n = (int)floor((hi - lo) / a->dt_s + 0.5) + 1;
	if (!(hi >= lo - 1e-6 * a->dt_s) || *n < 1)
		return err_set(e, ERR_BAD_INPUT, "%s (%g to %g s) and %s (%g to %g s) share no sample time",
			       ch[first]->code, ch[first]->t0_s, sig_time(ch[first], ch[first]->n - 1),
			       ch[last]->code, ch[last]->t0_s, sig_time(ch[last], ch[last]->n - 1));
	int trimmed = 0;
	for (int i = 0; i < k; i++) {
		off[i] = (int)floor((lo - ch[i]->t0_s) / a->dt_s + 0.5);
		trimmed |= off[i] != 0 || ch[i]->n != *n;
	}
	if (trimmed && warn) {
		const struct sig_channel *c = ch[last];
		snprintf(warn, wsz, "channels of different spans in a resultant (%s %g to %g s, %s %g to %g s): figured on the time all share, %g to %g s",
			 ch[first]->code, ch[first]->t0_s, sig_time(ch[first], ch[first]->n - 1),
			 c->code, c->t0_s, sig_time(c, c->n - 1), lo, hi);
	}
	return 0;
}

/* Channel j of ch filtered cfc (0: as it is): malloc'd, or NULL with e. */
static double *filtered_copy(const struct sig_channel *c, int cfc, struct err *e)
{
	double *g = xmalloc(sizeof(double) * (size_t)c->n);

	if (!cfc) {
		memcpy(g, c->values, sizeof(double) * (size_t)c->n);
	} else if (j211_filter(cfc, c->dt_s, c->values, c->n, g, e)) {
		free(g);
		return NULL;
	}
	return g;
}

/* y of channel c at time x (linear between samples, within its span). */
static double value_at(const struct sig_channel *c, const double *y, double x)
{
	double u = (x - c->t0_s) / c->dt_s;
	int i = (int)floor(u);

	if (i < 0)
		return y[0];
	if (i >= c->n - 1)
		return y[c->n - 1];
	return y[i] + (u - i) * (y[i + 1] - y[i]);
}

/* Channels of different sampling intervals (or first times not a whole
 * number of samples apart): each filtered at its own rate, then
 * interpolated linearly onto the finest interval over the time all
 * share. */
static double *resampled_resultant(const struct sig_channel *const ch[], int k, int cfc,
				   int *n, double *t0_s, double *dt_s, char *warn, size_t wsz,
				   struct err *e)
{
	double lo = -INFINITY, hi = INFINITY, dt = INFINITY, *out;
	int fine = 0;

	for (int j = 0; j < k; j++) {
		lo = fmax(lo, ch[j]->t0_s);
		hi = fmin(hi, sig_time(ch[j], ch[j]->n - 1));
		if (ch[j]->dt_s < dt) {
			dt = ch[j]->dt_s;
			fine = j;
		}
	}
	if (!(hi > lo))
		return err_set(e, ERR_BAD_INPUT, "%s and %s share no sample time", ch[0]->code,
			       ch[k - 1]->code), NULL;
	*n = (int)floor((hi - lo) / dt * (1 + 1e-12)) + 1;
	if (*n > SIG_MAX_SAMPLES)
		return err_set(e, ERR_TOO_LARGE, "a resultant of %s resampled to %g s: %d samples, more than %d",
			       ch[0]->code, dt, *n, SIG_MAX_SAMPLES), NULL;
	out = xcalloc((size_t)*n, sizeof(double));
	for (int j = 0; j < k; j++) {
		double *g = filtered_copy(ch[j], cfc, e);
		if (!g) {
			free(out);
			return NULL;
		}
		for (int i = 0; i < *n; i++) {
			double v = value_at(ch[j], g, lo + i * dt);
			out[i] += v * v;
		}
		free(g);
	}
	for (int i = 0; i < *n; i++)
		out[i] = sqrt(out[i]);
	*t0_s = lo;
	*dt_s = dt;
	if (warn)
		snprintf(warn, wsz, "channels sampled differently in a resultant (%s %g s from %g s, %s %g s from %g s): each filtered at its own rate, then resampled linearly onto %g s over the time all share, %g to %g s",
			 ch[0]->code, ch[0]->dt_s, ch[0]->t0_s, ch[fine == 0 ? k - 1 : fine]->code,
			 ch[fine == 0 ? k - 1 : fine]->dt_s, ch[fine == 0 ? k - 1 : fine]->t0_s, dt,
			 lo, hi);
	return out;
}

double *figures_resultant(const struct sig_channel *const ch[], int k, int cfc, int *n,
			  double *t0_s, double *dt_s, char *warn, size_t wsz, struct err *e)
{
	int off[8];
	double *out;
	struct err e2;

	if (k > 8)
		return err_set(e, ERR_INTERNAL, "a resultant of %d channels", k), NULL;
	if (figures_common_span(ch, k, off, n, warn, wsz, &e2)) {
		if (!strstr(e2.msg, "share no sample"))
			return resampled_resultant(ch, k, cfc, n, t0_s, dt_s, warn, wsz, e);
		*e = e2;
		return NULL;
	}
	*t0_s = sig_time(ch[0], off[0]);
	*dt_s = ch[0]->dt_s;
	out = xcalloc((size_t)*n, sizeof(double));
	for (int j = 0; j < k; j++) {
		double *g = filtered_copy(ch[j], cfc, e);
		if (!g) {
			free(out);
			return NULL;
		}
		for (int i = 0; i < *n; i++)
			out[i] += g[off[j] + i] * g[off[j] + i];
		free(g);
	}
	for (int i = 0; i < *n; i++)
		out[i] = sqrt(out[i]);
	return out;
}

static int check_accel(const struct sig_channel *c, struct err *e)
{
	if (strcmp(c->unit, "m/s^2"))
		return err_set(e, ERR_BAD_INPUT, "%s is in '%s', not an acceleration", c->code,
			       c->raw_unit[0] ? c->raw_unit : "(no unit)");
	if (c->n < 2)
		return err_set(e, ERR_BAD_INPUT, "%s: %d samples, at least 2 needed", c->code, c->n);
	return 0;
}

/* y linearly interpolated at time zero (y[0] before the first sample). */
static double at_zero(const struct sig_channel *c, const double *y)
{
	double u = -c->t0_s / c->dt_s;
	int i = (int)floor(u);

	if (u <= 0)
		return y[0];
	return y[i] + (u - i) * (y[i + 1] - y[i]);
}

static void vehicle_peak(const struct sig_channel *a, const double *a60,
			 struct figures_vehicle *f)
{
	f->peak_decel_g = -INFINITY;
	for (int i = 0; i < a->n; i++)
		if (-a60[i] / UNITS_G > f->peak_decel_g) {
			f->peak_decel_g = -a60[i] / UNITS_G;
			f->peak_decel_t_s = sig_time(a, i);
		}
}

/* Velocity and displacement from the CFC 180 acceleration, both from
 * time zero; the extremes over t >= 0. */
static void vehicle_motion(const struct sig_channel *a, const double *a180,
			   double v0, double *v, double *x, struct figures_vehicle *f)
{
	double c0, x0, vmin = INFINITY, xmax = -INFINITY;

	figures_integrate(a180, a->n, a->dt_s, 0, v);
	c0 = at_zero(a, v);
	for (int i = 0; i < a->n; i++)
		v[i] += v0 - c0;
	figures_integrate(v, a->n, a->dt_s, 0, x);
	x0 = at_zero(a, x);
	for (int i = 0; i < a->n; i++) {
		if (sig_time(a, i) < 0)
			continue;
		vmin = fmin(vmin, v[i]);
		if (x[i] - x0 > xmax) {
			xmax = x[i] - x0;
			f->time_of_dynamic_crush_s = sig_time(a, i);
		}
	}
	f->delta_v_kmh = (v0 - vmin) * 3.6;
	f->rebound_velocity_kmh = vmin < 0 ? -vmin * 3.6 : 0;
	f->dynamic_crush_m = xmax;
}

/* The first sample at or after time zero. */
static int first_after_zero(const struct sig_channel *a)
{
	int i = a->t0_s >= 0 ? 0 : (int)ceil(-a->t0_s / a->dt_s - 1e-9);
	return i < a->n ? i : a->n - 1;
}

/* Whether the raw samples gain more than a fifth of v0 from time zero:
 * a deceleration written positive. */
static int written_positive(const struct sig_channel *a, double v0)
{
	double gain = 0;
	int i0 = first_after_zero(a);

	for (int i = i0 + 1; i < a->n; i++)
		gain += 0.5 * a->dt_s * (a->values[i - 1] + a->values[i]);
	return v0 > 0 && gain > 0.2 * v0;
}

/* The CFC 60 and CFC 180 accelerations of a (its sign reversed when
 * rev) into a60, a180. */
static int vehicle_filtered(const struct sig_channel *a, int rev, double *a60, double *a180,
			    struct err *e)
{
	const double *src = a->values;
	double *w = NULL;
	int rc;

	if (rev) {
		w = xmalloc(sizeof(double) * (size_t)a->n);
		for (int i = 0; i < a->n; i++)
			w[i] = -a->values[i];
		src = w;
	}
	rc = j211_filter(60, a->dt_s, src, a->n, a60, e);
	if (!rc)
		rc = j211_filter(180, a->dt_s, src, a->n, a180, e);
	free(w);
	return rc;
}

static int vehicle_check(const struct sig_channel *a, struct err *e)
{
	if (check_accel(a, e))
		return -1;
	if (sig_time(a, a->n - 1) < 0)
		return err_set(e, ERR_BAD_INPUT, "%s ends at %g s, before time zero", a->code,
			       sig_time(a, a->n - 1));
	return 0;
}

/* OLC and the 3 ms clip from time zero on. */
static void vehicle_severity(const struct sig_channel *a, const double *a60, const double *v,
			     struct figures_vehicle *f)
{
	int i0 = first_after_zero(a), m = a->n - i0;
	double *t = xmalloc(sizeof(double) * 2 * (size_t)m), *d = t + m;
	struct olc o;

	for (int i = 0; i < m; i++) {
		t[i] = sig_time(a, i0 + i);
		d[i] = -a60[i0 + i] / UNITS_G;
	}
	olc_compute(t, v + i0, NULL, m, 1, &o);
	f->olc_g = o.value_g;
	f->olc_t1_s = o.t1_s;
	f->olc_t2_s = o.t2_s;
	f->a3ms_g = clip_compute(t, d, m, 1, CLIP_DURATION_S, &f->a3ms_t_s);
	free(t);
}

int figures_vehicle(const struct sig_channel *a, double v0_kmh,
		    struct figures_vehicle *f, struct err *e)
{
	double *a60, *a180, *v, *x;
	int rc;

	memset(f, 0, sizeof(*f));
	if (vehicle_check(a, e))
		return -1;
	f->sign_reversed = written_positive(a, v0_kmh / 3.6);
	if (f->sign_reversed)
		snprintf(f->warning, sizeof(f->warning),
			 "%s gains speed from time zero on (a deceleration written positive?): "
			 "its sign is reversed, the vehicle moving at %g km/h into the impact",
			 a->code, v0_kmh);
	a60 = xmalloc(sizeof(double) * 4 * (size_t)a->n);
	a180 = a60 + a->n;
	v = a180 + a->n;
	x = v + a->n;
	rc = vehicle_filtered(a, f->sign_reversed, a60, a180, e);
	if (!rc) {
		vehicle_peak(a, a60, f);
		vehicle_motion(a, a180, v0_kmh / 3.6, v, x, f);
		vehicle_severity(a, a60, v, f);
	}
	free(a60);
	return rc;
}

int figures_velocity(const struct sig_channel *a, double v0_kmh, int sign_reversed,
		     double *v, struct err *e)
{
	struct figures_vehicle f;
	double *a60, *a180, *x;
	int rc;

	if (vehicle_check(a, e))
		return -1;
	a60 = xmalloc(sizeof(double) * 3 * (size_t)a->n);
	a180 = a60 + a->n;
	x = a180 + a->n;
	rc = vehicle_filtered(a, sign_reversed, a60, a180, e);
	if (!rc)
		vehicle_motion(a, a180, v0_kmh / 3.6, v, x, &f);
	free(a60);
	return rc;
}

int figures_lateral(const struct sig_channel *ay, double *dv_kmh, double *t_s, struct err *e)
{
	double *a180, *v, best = -1;
	int rc;

	*dv_kmh = *t_s = 0;
	if (vehicle_check(ay, e))
		return -1;
	a180 = xmalloc(sizeof(double) * 2 * (size_t)ay->n);
	v = a180 + ay->n;
	rc = j211_filter(180, ay->dt_s, ay->values, ay->n, a180, e);
	if (!rc) {
		figures_integrate(a180, ay->n, ay->dt_s, 0, v);
		double c0 = at_zero(ay, v);
		for (int i = 0; i < ay->n; i++)
			if (sig_time(ay, i) >= 0 && fabs(v[i] - c0) > best) {
				best = fabs(v[i] - c0);
				*dv_kmh = (v[i] - c0) * 3.6;
				*t_s = sig_time(ay, i);
			}
	}
	free(a180);
	return rc;
}

/* The resultant of ch[0..2] filtered cfc, in g, on the common span: r
 * and t malloc'd (free both), n samples; -1 with e. */
static int triax_g(const struct sig_channel *const ch[3], int cfc, double **r, double **t,
		   char *warn, size_t wsz, struct err *e)
{
	double t0, dt;
	int n;

	*r = *t = NULL;
	for (int k = 0; k < 3; k++)
		if (check_accel(ch[k], e))
			return -1;
	if (!(*r = figures_resultant(ch, 3, cfc, &n, &t0, &dt, warn, wsz, e)))
		return -1;
	*t = xmalloc(sizeof(double) * (size_t)n);
	for (int i = 0; i < n; i++) {
		(*r)[i] /= UNITS_G;
		(*t)[i] = t0 + i * dt;
	}
	return n;
}

static void peak_of(const double *t, const double *r, int n, double *peak, double *at)
{
	*peak = 0;
	*at = 0;
	for (int i = 0; i < n; i++)
		if (r[i] > *peak) {
			*peak = r[i];
			*at = t[i];
		}
}

int figures_head(const struct sig_channel *const ch[3], struct figures_head *f,
		 struct err *e)
{
	double *r, *t;
	int n;

	memset(f, 0, sizeof(*f));
	n = triax_g(ch, 1000, &r, &t, f->warning, sizeof(f->warning), e);
	if (n < 0)
		return -1;
	peak_of(t, r, n, &f->peak_resultant_g, &f->peak_resultant_t_s);
	hic_compute(t, r, n, 0.015, &f->hic15);
	hic_compute(t, r, n, 0.036, &f->hic36);
	f->ais3_risk = ais3_risk(f->hic15.value);
	f->a3ms_g = clip_compute(t, r, n, 1, CLIP_DURATION_S, &f->a3ms_t_s);
	free(r);
	free(t);
	return 0;
}

int figures_triax(const struct sig_channel *const ch[3], int cfc, struct figures_triax *f,
		  struct err *e)
{
	double *r, *t;
	int n;

	memset(f, 0, sizeof(*f));
	n = triax_g(ch, cfc, &r, &t, f->warning, sizeof(f->warning), e);
	if (n < 0)
		return -1;
	peak_of(t, r, n, &f->peak_g, &f->peak_t_s);
	f->a3ms_g = clip_compute(t, r, n, 1, CLIP_DURATION_S, &f->a3ms_t_s);
	free(r);
	free(t);
	return 0;
}
