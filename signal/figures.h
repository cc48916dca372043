/*
 * figures.h - the figures of a measured test (SPEC 9).
 *
 * Sign convention: channels keep the ISO sign (vehicle X forward, so a
 * frontal impact records a negative X acceleration); figures report
 * deceleration positive, as the simulator does: decel = -a_x / UNITS_G.
 * v0 is along +X; v(t) = v0 + integral of a from time zero; x(t) is the
 * integral of v from time zero (x(0) = 0), which against a rigid barrier
 * is the dynamic crush.
 *
 * Vehicle: peak deceleration from the CFC 60 channel; velocity and
 * displacement from the CFC 180 channel (trapezoid rule):
 *   delta_v = v0 - min v(t),  rebound = max(0, -min v(t)),
 *   dynamic crush = max x(t) and its time,  all over t >= 0.
 * Head: the resultant of the three axes, each filtered CFC 1000, in g;
 * HIC15 and HIC36 by hic_compute (models/metrics.h, the project's one HIC),
 * the peak resultant and the AIS3+ risk of HIC15 (ais3_risk).
 */
#ifndef CRASHPULSE_FIGURES_H
#define CRASHPULSE_FIGURES_H

#include "sig.h"
#include "../models/metrics.h"

/* Cumulative trapezoid: out[0] = y0, out[i] = out[i-1] + dt (y[i-1] +
 * y[i]) / 2.  out may not be y. */
void figures_integrate(const double *y, int n, double dt, double y0, double *out);

/* Room for the one warning a figure may carry ("" when none). */
#define FIGURES_WARN_LEN 240

/* The time the k channels share (k <= 8): the same sampling interval and
 * first times a whole number of samples apart are required; off[j] is
 * the first sample of channel j in the shared span, *n its length.  A
 * channel shorter than the rest (a transducer that stopped) is no error:
 * warn (size wsz, may be NULL) then says which channel limits the span.
 * 0, or -1 with e (ERR_BAD_INPUT) naming the two that differ, or when
 * they share no sample. */
int figures_common_span(const struct sig_channel *const ch[], int k, int off[], int *n,
			char *warn, size_t wsz, struct err *e);

/* The resultant sqrt(sum of squares) of k channels (k <= 8; each
 * filtered with class cfc over its whole length first, 0 for none) on
 * their common span (figures_common_span; channels sampled at different
 * intervals, or first times not a whole number of samples apart, are
 * resampled linearly onto the finest interval over the time they share,
 * and warn says so): malloc'd, *n samples from *t0_s every *dt_s; NULL
 * with e when they share no time, or a bad class. */
double *figures_resultant(const struct sig_channel *const ch[], int k, int cfc, int *n,
			  double *t0_s, double *dt_s, char *warn, size_t wsz, struct err *e);

struct figures_vehicle {
	double peak_decel_g, peak_decel_t_s;
	double delta_v_kmh, rebound_velocity_kmh;
	double dynamic_crush_m, time_of_dynamic_crush_s;
	/* SPEC 13: OLC of the CFC 180 velocity from time zero
	 * (models/metrics.h, olc_compute; 0 when the 300 mm are not reached),
	 * the 3 ms clip of the CFC 60 deceleration */
	double olc_g, olc_t1_s, olc_t2_s;
	double a3ms_g, a3ms_t_s;
	int sign_reversed;  /* 1: the channel was read as a deceleration */
	char warning[FIGURES_WARN_LEN];
};

/* Vehicle figures of acceleration channel a with impact speed v0_kmh.
 * A vehicle moving at v0_kmh > 0 along +X must slow down: when the raw
 * samples integrate from time zero to a speed gain of more than a fifth
 * of v0 the channel holds a deceleration written positive (the
 * convention of a pulse.csv); its sign is reversed and warning says so.
 * 0, or -1 with e: a is not an acceleration, has fewer than 2 samples,
 * ends before time zero, or is sampled too coarsely for CFC 180. */
int figures_vehicle(const struct sig_channel *a, double v0_kmh,
		    struct figures_vehicle *f, struct err *e);

/* The vehicle's velocity v[0..a->n) in m/s (v0 at time zero, the CFC 180
 * acceleration integrated, its sign reversed when figures_vehicle found
 * it written positive: pass f->sign_reversed). */
int figures_velocity(const struct sig_channel *a, double v0_kmh, int sign_reversed,
		     double *v, struct err *e);

/* Lateral delta-v (SPEC 13) of the vehicle's Y acceleration channel ay
 * (ISO sign: +Y to the right): ay filtered CFC 180 and integrated
 * (trapezoid) from time zero, v_y(0) = 0; *dv_kmh the value of v_y at
 * the instant its magnitude is largest over t >= 0 (signed, km/h) and
 * *t_s that instant.  0, or -1 with e as figures_vehicle's checks. */
int figures_lateral(const struct sig_channel *ay, double *dv_kmh, double *t_s, struct err *e);

struct figures_head {
	struct hic hic15, hic36;
	double peak_resultant_g, peak_resultant_t_s;
	double a3ms_g, a3ms_t_s;   /* 3 ms clip of the resultant (SPEC 13) */
	double ais3_risk;
	char warning[FIGURES_WARN_LEN];
};

/* Head figures of the X, Y, Z acceleration channels ch[0..2] (CFC 1000),
 * on their common span.  0, or -1 with e as figures_resultant, or when a
 * channel is not an acceleration. */
int figures_head(const struct sig_channel *const ch[3], struct figures_head *f,
		 struct err *e);

/* The peak and the 3 ms clip (g) of the resultant of three acceleration
 * channels filtered with class cfc (the chest: CFC 180, SPEC 13). */
struct figures_triax {
	double peak_g, peak_t_s, a3ms_g, a3ms_t_s;
	char warning[FIGURES_WARN_LEN];
};
int figures_triax(const struct sig_channel *const ch[3], int cfc, struct figures_triax *f,
		  struct err *e);

#endif
