/*
 * The pulse-severity criteria of SPEC 13 (models/severity.c) against
 * closed forms on a square pulse and a half-sine pulse, then on a
 * simulated run (the metric table's values are the functions' values).
 *
 * Square pulse, level A from t = 0, v0 large enough that the vehicle
 * never stops within the pulse:
 *   3 ms clip = A;  OLC: t1 = sqrt(2 0.065 / A), t2 = 0.6 / (A t1),
 *   OLC = A 0.300 / 0.235;  ASI = A / 12 g;
 *   THIV: tf = sqrt(2 0.6 / A), THIV = A tf;  PHD = A.
 * Half-sine A sin(pi t / T) on [0, T]:
 *   3 ms clip = A cos(pi 0.003 / (2 T));
 *   ASI = (2 A T / (pi d)) sin(pi d / (2 T)) / 12 g, d = 50 ms;
 *   OLC, THIV: roots of the exact relative travel
 *   s(t) = (A T / pi) (t - (T / pi) sin(pi t / T)) found by bisection.
 */
#include <string.h>
#include "test.h"
#include "../models/metrics.h"
#include "../models/solve.h"

#define G 9.81

struct pulse {
	int n;
	double *t, *a, *v, *x;  /* a: deceleration, m/s^2 (positive) */
};

static void pulse_alloc(struct pulse *p, int n)
{
	p->n = n;
	p->t = calloc((size_t)n * 4, sizeof(double));
	p->a = p->t + n;
	p->v = p->a + n;
	p->x = p->v + n;
}

/* Square pulse of level A (m/s^2) for dur s, then zero; exact v, x. */
static void square(struct pulse *p, double A, double dur, double end, double dt, double v0)
{
	pulse_alloc(p, (int)lround(end / dt) + 1);
	for (int i = 0; i < p->n; i++) {
		double t = i * dt, tc = fmin(t, dur);
		p->t[i] = t;
		p->a[i] = t <= dur ? A : 0;
		p->v[i] = v0 - A * tc;
		p->x[i] = v0 * t - A * tc * tc / 2 - A * tc * (t - tc);
	}
}

/* Half-sine of amplitude A (m/s^2) and duration T; exact v, x. */
static double hs_dv(double A, double T, double t)
{
	t = fmin(t, T);
	return A * T / M_PI * (1 - cos(M_PI * t / T));
}

static double hs_rel(double A, double T, double t)  /* v0 t - x(t) */
{
	double tc = fmin(t, T);
	return A * T / M_PI * (tc - T / M_PI * sin(M_PI * tc / T)) + hs_dv(A, T, T) * (t - tc);
}

static void half_sine(struct pulse *p, double A, double T, double end, double dt, double v0)
{
	pulse_alloc(p, (int)lround(end / dt) + 1);
	for (int i = 0; i < p->n; i++) {
		double t = i * dt;
		p->t[i] = t;
		p->a[i] = t <= T ? A * sin(M_PI * t / T) : 0;
		p->v[i] = v0 - hs_dv(A, T, t);
		p->x[i] = v0 * t - hs_rel(A, T, t);
	}
}

/* The first root of f on (lo, hi) by a scan of 1e-6 s then bisection. */
static double first_root(double (*f)(double, const double *), const double *k, double lo,
			 double hi)
{
	double a = lo, fa = f(a, k);
	for (double b = lo + 1e-6; b <= hi; b += 1e-6) {
		double fb = f(b, k);
		if ((fa < 0) != (fb < 0)) {
			for (int it = 0; it < 100; it++) {
				double m = 0.5 * (a + b), fm = f(m, k);
				if ((fm < 0) == (fa < 0))
					a = m, fa = fm;
				else
					b = m;
			}
			return 0.5 * (a + b);
		}
		a = b, fa = fb;
	}
	return -1;
}

/* k = {A, T, v0, d, t1} */
static double f_rel(double t, const double *k)
{
	return hs_rel(k[0], k[1], t) - k[3];
}

static double f_olc(double t, const double *k)
{
	return hs_rel(k[0], k[1], t) - 0.5 * hs_dv(k[0], k[1], t) * (t - k[4]) - 0.3;
}

static void test_square(void)
{
	struct pulse p;
	double A = 20 * G, v0 = 35, t_s, ag[20001];
	struct olc o;
	struct en1317 en;

	square(&p, A, 0.15, 0.2, 1e-5, v0);
	for (int i = 0; i < p.n; i++)
		ag[i] = p.a[i] / G;
	CHECK_NEAR(clip_compute(p.t, ag, p.n, 1, 0.003, &t_s), 20, 1e-9,
		   "square: 3 ms clip is the level");
	CHECK(t_s == 0, "square: the clip level is reached at t = 0 (got %g)", t_s);

	double t1 = sqrt(2 * 0.065 / A), t2 = 0.6 / (A * t1);
	olc_compute(p.t, p.v, p.x, p.n, 1, &o);
	/* tolerance: t1 and t2 are interpolated linearly between samples 10 us
	 * apart on a quadratic travel: relative error ~ (dt / t)^2 < 1e-6 */
	CHECK_NEAR(o.value_g, 20 * 0.300 / 0.235, 1e-6, "square: OLC = A 0.3 / 0.235");
	CHECK_NEAR(o.t1_s, t1, 1e-6, "square: OLC t1");
	CHECK_NEAR(o.t2_s, t2, 1e-6, "square: OLC t2");
	olc_compute(p.t, p.v, NULL, p.n, 1, &o);
	CHECK_NEAR(o.value_g, 20 * 0.300 / 0.235, 1e-6,
		   "square: OLC with the travel integrated from v");

	/* accelerations negative (a vehicle's X channel): same figures */
	for (int i = 0; i < p.n; i++)
		p.a[i] = -p.a[i];
	en1317_compute(p.t, p.a, p.v, p.x, p.n, 1, &en);
	double tf = sqrt(2 * 0.6 / A);
	CHECK_NEAR(en.asi, 20.0 / 12, 1e-9, "square: ASI = A / 12 g");
	CHECK_NEAR(en.thiv_t_s, tf, 1e-6, "square: THIV time");
	CHECK_NEAR(en.thiv_kmh, A * tf * 3.6, 1e-6, "square: THIV = A tf");
	CHECK_NEAR(en.phd_g, 20, 1e-9, "square: PHD = A");
	free(p.t);

	/* a pulse too gentle for the free flight: no OLC, no THIV */
	square(&p, 0.5 * G, 0.05, 0.06, 1e-4, 1);
	olc_compute(p.t, p.v, p.x, p.n, 1, &o);
	en1317_compute(p.t, p.a, p.v, p.x, p.n, 1, &en);
	CHECK(o.value_g == 0 && o.t2_s == 0, "slow: OLC 0 (got %g)", o.value_g);
	CHECK(en.thiv_kmh == 0 && en.phd_g == 0, "slow: THIV, PHD 0");
	free(p.t);
}

static void test_half_sine(void)
{
	struct pulse p;
	double A = 30 * G, T = 0.08, v0 = 15.6, t_s;
	struct olc o;
	struct en1317 en;

	/* 3 ms clip at two sampling rates and a sample phase not on the peak:
	 * the linear interpolant's error is O(dt^2) at the crossings */
	double want = 30 * cos(M_PI * 0.003 / (2 * T));
	for (int k = 0; k < 2; k++) {
		double dt = k ? 1e-4 : 1e-5;
		half_sine(&p, A, T, 0.12, dt, v0);
		for (int i = 0; i < p.n; i++)
			p.a[i] /= G;
		double c = clip_compute(p.t, p.a, p.n, 1, 0.003, &t_s);
		CHECK_NEAR(c, want, k ? 2e-4 : 2e-6, "half-sine: 3 ms clip");
		CHECK_NEAR(t_s, T / 2 - 0.0015, k ? 1e-3 : 1e-5, "half-sine: clip level first reached");
		free(p.t);
	}

	half_sine(&p, A, T, 0.15, 1e-5, v0);
	double k[5] = {A, T, v0, 0.065, 0};
	double t1 = first_root(f_rel, k, 0, 0.15);
	k[4] = t1;
	double t2 = first_root(f_olc, k, t1 + 1e-6, 0.15);
	double olc = hs_dv(A, T, t2) / (t2 - t1) / G;
	olc_compute(p.t, p.v, p.x, p.n, 1, &o);
	CHECK(t1 > 0 && t2 > t1, "half-sine: reference roots %g %g", t1, t2);
	CHECK_NEAR(o.t1_s, t1, 1e-5, "half-sine: OLC t1");
	CHECK_NEAR(o.t2_s, t2, 1e-5, "half-sine: OLC t2");
	CHECK_NEAR(o.value_g, olc, 1e-5, "half-sine: OLC");

	double d = 0.05, asi = 2 * A * T / (M_PI * d) * sin(M_PI * d / (2 * T)) / (12 * G);
	en1317_compute(p.t, p.a, p.v, p.x, p.n, 1, &en);
	CHECK_NEAR(en.asi, asi, 1e-6, "half-sine: ASI");
	free(p.t);

	/* THIV and PHD on a longer pulse, where the head's contact falls
	 * inside it (at 97 ms of 100): PHD's best window starts at the contact
	 * (interpolated between samples, O(dt^2) on a smooth pulse) */
	A = 20 * G, T = 0.1;
	half_sine(&p, A, T, 0.15, 1e-5, v0);
	en1317_compute(p.t, p.a, p.v, p.x, p.n, 1, &en);
	k[0] = A, k[1] = T, k[3] = 0.6;
	double tf = first_root(f_rel, k, 0, 0.15);
	CHECK(tf > T / 2 && tf < T, "half-sine: contact %g inside the pulse", tf);
	CHECK_NEAR(en.thiv_t_s, tf, 1e-5, "half-sine: THIV time");
	CHECK_NEAR(en.thiv_kmh, hs_dv(A, T, tf) * 3.6, 1e-5, "half-sine: THIV");
	double w = 0.01, u = fmax(tf, T / 2 - w / 2);
	double phd = A * T / (M_PI * w) * (cos(M_PI * u / T) - cos(M_PI * fmin(u + w, T) / T)) / G;
	CHECK_NEAR(en.phd_g, phd, 1e-3, "half-sine: PHD");
	free(p.t);
}

/* The metric table's values on a run are the functions' values on its
 * vehicle and occupant columns. */
static void test_run(void)
{
	struct solver *sv = solver_new();
	struct solve_opts so;
	struct trace tr;
	struct metrics mx;
	struct model_inst mi;
	struct err e;
	double v;

	solve_opts_default(&so);
	trace_init(&tr);
	model_inst_prepare(&mi, model_find("eidv"), 56, 0, NULL, NULL, NULL, NULL);
	CHECK(solve_run(sv, &mi, &so, &tr, &e) == 0, "eidv runs");
	metrics_compute(&mi, &tr, NULL, &mx);
	struct olc o;
	olc_compute(tr.t, tr.v, tr.x, tr.n, tr.n_masses, &o);
	CHECK(metric_get(&mx, "olc_g", &v) == 0 && v == o.value_g && v > 10 && v < 60,
	      "eidv 56 km/h: olc_g %g", v);
	CHECK(metric_get(&mx, "vehicle_a3ms_g", &v) == 0 && v > 0 &&
	      v <= mx.peak_vehicle_decel_g, "vehicle_a3ms_g %g <= peak %g", v,
	      mx.peak_vehicle_decel_g);
	CHECK(metric_get(&mx, "occupant_a3ms_g", &v) == 0 && v > 0 &&
	      v <= mx.peak_occupant_decel_g, "occupant_a3ms_g %g <= peak %g", v,
	      mx.peak_occupant_decel_g);
	CHECK(mx.asi > 0 && mx.thiv_kmh > 0 && mx.thiv_kmh <= 56 * 1.2 && mx.phd_g >= 0,
	      "asi %g thiv %g phd %g", mx.asi, mx.thiv_kmh, mx.phd_g);
	printf("eidv 56 km/h: olc %.4g g, a3ms vehicle %.4g occupant %.4g g, asi %.4g, "
	       "thiv %.4g km/h, phd %.4g g\n", mx.olc_g, mx.vehicle_a3ms_g,
	       mx.occupant_a3ms_g, mx.asi, mx.thiv_kmh, mx.phd_g);
	trace_release(&tr);
	solver_free(sv);
}

int main(void)
{
	test_square();
	test_half_sine();
	test_run();
	TEST_MAIN_END();
}
