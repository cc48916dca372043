/*
 * HIC against closed forms (SPEC 4).
 *
 * Half-sine a(t) = A sin(pi t / D): the best window is centred on the peak;
 * with u = pi T / (2 D) its mean is A sin(u) / u, so
 *   HIC(T) = (2 D u / pi) A^2.5 (sin u / u)^2.5,
 * maximal where tan u = 5u/3 (u* = 1.1655...), i.e. T* = 2 D u* / pi, or at
 * the window limit W when T* > W.  Sampled at 10 kHz the exact window
 * integral (cumulative trapezoid) is within 0.1 % of the closed form.
 * A 1 ms, 100 g spike: HIC15 = 0.001 * 100^2.5 = 100 on the 1 ms window; a
 * solver that always takes the full 15 ms would report 1.7.
 */
#include <string.h>
#include "test.h"
#include "../models/metrics.h"

static double u_star(void)
{
	double lo = 0.5, hi = 1.5;
	for (int i = 0; i < 200; i++) {
		double u = 0.5 * (lo + hi);
		if (tan(u) - 5.0 * u / 3.0 < 0)
			lo = u;
		else
			hi = u;
	}
	return 0.5 * (lo + hi);
}

static double halfsine_hic(double A, double D, double W)
{
	double T = 2 * D * u_star() / M_PI;
	if (T > W)
		T = W;
	double u = M_PI * T / (2 * D);
	return T * pow(A * sin(u) / u, 2.5);
}

static int sample(double A, double D, double len, double *t, double *a)
{
	int n = (int)(len * 10000 + 0.5) + 1;
	for (int i = 0; i < n; i++) {
		t[i] = i / 10000.0;
		a[i] = t[i] <= D ? A * sin(M_PI * t[i] / D) : 0;
	}
	return n;
}

int main(void)
{
	static double t[4001], a[4001];
	struct hic h;

	/* short pulse: unconstrained optimum inside 15 ms */
	int n = sample(60, 0.010, 0.2, t, a);
	hic_compute(t, a, n, 0.015, &h);
	CHECK_NEAR(h.value, halfsine_hic(60, 0.010, 0.015), 1e-3, "half-sine 10 ms HIC15");
	CHECK_NEAR(h.t2_s - h.t1_s, 2 * 0.010 * u_star() / M_PI, 0.02,
		   "half-sine 10 ms window length");
	CHECK(fabs(0.5 * (h.t1_s + h.t2_s) - 0.005) <= 1.01e-4,
	      "half-sine window centred on the peak (%g, %g)", h.t1_s, h.t2_s);

	/* long pulse: the 15 / 36 ms limit binds */
	n = sample(40, 0.100, 0.2, t, a);
	hic_compute(t, a, n, 0.015, &h);
	CHECK_NEAR(h.value, halfsine_hic(40, 0.100, 0.015), 1e-3, "half-sine 100 ms HIC15");
	CHECK_NEAR(h.t2_s - h.t1_s, 0.015, 1e-6, "HIC15 window at its 15 ms limit");
	hic_compute(t, a, n, 0.036, &h);
	CHECK_NEAR(h.value, halfsine_hic(40, 0.100, 0.036), 1e-3, "half-sine 100 ms HIC36");
	CHECK_NEAR(h.t2_s - h.t1_s, 0.036, 1e-6, "HIC36 window at its 36 ms limit");

	/* a 1 ms spike of 100 g: the window is the spike, not 15 ms */
	n = 2001;
	for (int i = 0; i < n; i++) {
		t[i] = i / 10000.0;
		a[i] = (i >= 500 && i <= 510) ? 100 : 0;
	}
	hic_compute(t, a, n, 0.015, &h);
	CHECK_NEAR(h.value, 100.0, 1e-9, "1 ms 100 g spike HIC15");
	CHECK_NEAR(h.t2_s - h.t1_s, 0.001, 1e-9, "spike window is 1 ms");
	CHECK(fabs(h.t1_s - 0.05) < 1e-12, "spike window starts at the spike (%g)", h.t1_s);

	/* brute force agreement on a pulse with two humps, where pruning
	 * must not skip the winning start */
	n = 2001;
	for (int i = 0; i < n; i++) {
		t[i] = i / 10000.0;
		a[i] = 80 * exp(-pow((t[i] - 0.03) / 0.002, 2)) +
		       50 * exp(-pow((t[i] - 0.09) / 0.012, 2)) - 5;
	}
	hic_compute(t, a, n, 0.036, &h);
	double best = 0, c[2001];
	c[0] = 0;
	for (int i = 1; i < n; i++)
		c[i] = c[i - 1] + 0.5 * (a[i] + a[i - 1]) * 1e-4;
	for (int i = 0; i < n; i++)
		for (int j = i + 1; j < n && t[j] - t[i] <= 0.036 + 1e-12; j++) {
			double m = (c[j] - c[i]) / (t[j] - t[i]);
			if (m > 0)
				best = fmax(best, (t[j] - t[i]) * pow(m, 2.5));
		}
	CHECK_NEAR(h.value, best, 1e-12, "pruned HIC36 equals brute force");

	/* random pulses (seeded): bumps, spikes, negative stretches */
	unsigned seed = 7;
	for (int trial = 0; trial < 30; trial++) {
		n = 1201;
		for (int i = 0; i < n; i++) {
			t[i] = i / 10000.0;
			a[i] = -3;
		}
		for (int b = 0; b < 4; b++) {
			seed = seed * 1103515245u + 12345u;
			double c0 = 0.12 * (seed % 1000) / 1000.0;
			seed = seed * 1103515245u + 12345u;
			double w = 0.0005 + 0.02 * (seed % 1000) / 1000.0;
			seed = seed * 1103515245u + 12345u;
			double amp = 10 + 120 * (seed % 1000) / 1000.0;
			for (int i = 0; i < n; i++)
				a[i] += amp * exp(-pow((t[i] - c0) / w, 2));
		}
		for (int w = 0; w < 2; w++) {
			double win = w ? 0.036 : 0.015, bf = 0;
			hic_compute(t, a, n, win, &h);
			c[0] = 0;
			for (int i = 1; i < n; i++)
				c[i] = c[i - 1] + 0.5 * (a[i] + a[i - 1]) * 1e-4;
			for (int i = 0; i < n; i++)
				for (int j = i + 1; j < n && t[j] - t[i] <= win + 1e-12; j++) {
					double m = (c[j] - c[i]) / (t[j] - t[i]);
					if (m > 0)
						bf = fmax(bf, (t[j] - t[i]) * pow(m, 2.5));
				}
			CHECK(fabs(h.value - bf) <= 1e-12 * bf,
			      "random pulse %d, window %g: pruned %.12g, brute force %.12g",
			      trial, win, h.value, bf);
		}
	}

	/* unevenly spaced samples (a measured channel with jitter): the search
	 * without the uniform-grid shortcuts, against brute force */
	for (int trial = 0; trial < 5; trial++) {
		n = 1201;
		double tt = 0;
		for (int i = 0; i < n; i++) {
			seed = seed * 1103515245u + 12345u;
			t[i] = tt;
			tt += 1e-4 * (0.5 + (seed % 1000) / 1000.0);
			a[i] = 60 * exp(-pow((t[i] - 0.03 - 0.01 * trial) / 0.008, 2)) +
			       25 * exp(-pow((t[i] - 0.07) / 0.003, 2)) - 2;
		}
		for (int w = 0; w < 2; w++) {
			double win = w ? 0.036 : 0.015, bf = 0;
			hic_compute(t, a, n, win, &h);
			c[0] = 0;
			for (int i = 1; i < n; i++)
				c[i] = c[i - 1] + 0.5 * (a[i] + a[i - 1]) * (t[i] - t[i - 1]);
			for (int i = 0; i < n; i++)
				for (int j = i + 1; j < n && t[j] - t[i] <= win * (1 + 1e-9); j++) {
					double m = (c[j] - c[i]) / (t[j] - t[i]);
					if (m > 0)
						bf = fmax(bf, (t[j] - t[i]) * pow(m, 2.5));
				}
			CHECK(fabs(h.value - bf) <= 1e-12 * bf,
			      "uneven samples %d, window %g: %.12g, brute force %.12g",
			      trial, win, h.value, bf);
		}
	}

	/* never decelerating: zero */
	for (int i = 0; i < n; i++)
		a[i] = -10;
	hic_compute(t, a, n, 0.015, &h);
	CHECK(h.value == 0, "no positive window gives HIC 0 (%g)", h.value);

	/* AIS3+ risk: HIC15 700 -> 0.112 (SPEC 4) */
	CHECK_NEAR(ais3_risk(700), 0.112, 0.005, "AIS3+ risk at HIC15 700");
	CHECK(ais3_risk(0) == 0, "AIS3+ risk at HIC 0");
	TEST_MAIN_END();
}
