/*
 * ISO/TS 18571 (signal/iso18571.c) on signals whose scores follow from
 * the standard's formulas by hand: identical, scaled and shifted
 * half-sine pulses on a 10 kHz grid, and the grades at their bounds.
 */
#include <string.h>
#include "test.h"
#include "../signal/iso18571.h"

#define N 2001  /* 0 to 200 ms at 10 kHz */

/* A half-sine of amplitude A from t_on for 80 ms, zero elsewhere. */
static void pulse(double *y, int n, double dt, double A, double t_on)
{
	for (int i = 0; i < n; i++) {
		double t = i * dt - t_on;
		y[i] = t >= 0 && t <= 0.08 ? A * sin(M_PI * t / 0.08) : 0;
	}
}

/* The corridor score by its formula, sample by sample. */
static double corridor_by_hand(const double *c, const double *t, int n)
{
	double cmax = 0, sum = 0;
	for (int i = 0; i < n; i++)
		cmax = fmax(cmax, fabs(c[i]));
	for (int i = 0; i < n; i++) {
		double d = fabs(c[i] - t[i]), di = 0.05 * cmax, dd = 0.5 * cmax;
		sum += d <= di ? 1 : d >= dd ? 0 : ((dd - d) / (dd - di)) * ((dd - d) / (dd - di));
	}
	return sum / n;
}

static void test_identical(void)
{
	static double c[N];
	struct iso18571 r;
	struct err e;

	pulse(c, N, 1e-4, 30, 0.02);
	CHECK(iso18571_rate_grid(c, c, N, &r, &e) == 0, "identical rates");
	CHECK(r.corridor == 1 && r.phase == 1 && r.magnitude == 1 && r.slope == 1 &&
	      r.overall == 1 && !strcmp(r.grade, "excellent"),
	      "identical: %g %g %g %g", r.corridor, r.phase, r.magnitude, r.slope);
}

static void test_scaled(void)
{
	static double c[N], t[N];
	struct iso18571 r;
	struct err e;

	pulse(c, N, 1e-4, 30, 0.02);
	pulse(t, N, 1e-4, 30 * 1.02, 0.02);
	CHECK(iso18571_rate_grid(c, t, N, &r, &e) == 0, "scaled rates");
	/* |C - T| = 0.02 |C| < 0.05 max|C| everywhere: corridor 1; the
	 * correlation ignores scale: no shift; slopes scale too: e = 0.02,
	 * E_S = (2 - 0.02) / 2 */
	CHECK(r.corridor == 1, "scaled 1.02: corridor %g", r.corridor);
	CHECK(r.phase == 1 && r.shift_s == 0, "scaled: phase %g", r.phase);
	CHECK_NEAR(r.slope, 0.99, 1e-12, "scaled 1.02: slope");
	/* the diagonal path has e = 0.02 (score 0.96); warping may pair the
	 * rising and falling flanks slightly closer, never worse */
	CHECK(r.magnitude >= 0.96 - 1e-12 && r.magnitude <= 1, "scaled: magnitude %.6g",
	      r.magnitude);
	CHECK_NEAR(r.overall, 0.4 + 0.2 * (1 + r.magnitude + 0.99), 1e-12, "overall's weights");

	pulse(t, N, 1e-4, 30 * 1.3, 0.02);
	CHECK(iso18571_rate_grid(c, t, N, &r, &e) == 0, "scaled 1.3 rates");
	CHECK_NEAR(r.corridor, corridor_by_hand(c, t, N), 1e-12, "scaled 1.3: corridor");
	CHECK(r.corridor < 0.9, "scaled 1.3: the corridor sees it (%g)", r.corridor);
	CHECK_NEAR(r.slope, (2 - 0.3) / 2, 1e-12, "scaled 1.3: slope");
}

static void test_shifted(void)
{
	static double c[N], t[N];
	struct iso18571 r;
	struct err e;

	pulse(c, N, 1e-4, 30, 0.02);
	pulse(t, N, 1e-4, 30, 0.025);  /* 5 ms = 50 samples later */
	CHECK(iso18571_rate_grid(c, t, N, &r, &e) == 0, "shifted rates");
	/* n_eps = floor(0.2 2001) = 400: E_P = (400 - 50) / 400; after the
	 * shift the overlapping parts are equal: magnitude and slope 1 */
	CHECK(r.shift_s == 50, "shift found: %g samples", r.shift_s);
	CHECK_NEAR(r.phase, 350.0 / 400, 1e-12, "shifted: phase");
	/* equal up to the rounding of the sine's argument */
	CHECK(r.magnitude > 1 - 1e-9 && r.slope > 1 - 1e-9, "shifted: magnitude %.12g slope %.12g",
	      r.magnitude, r.slope);
	CHECK_NEAR(r.corridor, corridor_by_hand(c, t, N), 1e-12, "shifted: corridor");
	CHECK_NEAR(r.overall, 0.4 * r.corridor + 0.2 * (0.875 + 2), 1e-9, "shifted: overall");
	CHECK(iso18571_rate_grid(t, c, N, &r, &e) == 0 && r.shift_s == -50,
	      "earlier: shift -50 (got %g)", r.shift_s);

	/* the same through the resampling: the evaluated signal at 20 kHz,
	 * 5 ms late, the reference at 10 kHz */
	static double t2[2 * N - 1];
	pulse(t2, 2 * N - 1, 5e-5, 30, 0.025);
	struct iso18571_signal sc = {c, N, 0, 1e-4}, st = {t2, 2 * N - 1, 0, 5e-5};
	CHECK(iso18571_rate(&sc, &st, &r, &e) == 0, "resampled rates");
	CHECK(r.n == N && fabs(r.shift_s - 0.005) < 1e-12, "resampled: %d samples, shift %g s",
	      r.n, r.shift_s);
	CHECK_NEAR(r.phase, 350.0 / 400, 1e-12, "resampled: phase");
	CHECK(r.magnitude > 0.999 && r.slope > 0.999, "resampled: %g %g", r.magnitude, r.slope);
}

static void test_bad(void)
{
	static double z[10], c[N];
	struct iso18571_signal sz = {z, 10, 0, 1e-4}, sc = {c, N, 1, 1e-4};
	struct iso18571 r;
	struct err e;

	CHECK(iso18571_rate_grid(z, z, 10, &r, &e) == -1 && e.status == ERR_BAD_INPUT,
	      "a zero reference is refused");
	CHECK(iso18571_rate(&sz, &sc, &r, &e) == -1 && strstr(e.msg, "share no time"),
	      "disjoint signals: %s", e.msg);
	struct iso18571_signal big = {c, N, 0, 1e-3};
	CHECK(iso18571_rate(&big, &big, &r, &e) == -1 && e.status == ERR_TOO_LARGE,
	      "2 s at 10 kHz is too long for the DTW");
}

static void test_grades(void)
{
	CHECK(!strcmp(iso18571_grade(0.9401), "excellent") && !strcmp(iso18571_grade(0.94), "good") &&
	      !strcmp(iso18571_grade(0.8), "fair") && !strcmp(iso18571_grade(0.58), "poor") &&
	      !strcmp(iso18571_grade(0.5801), "fair"), "grade bounds are strict");
}

int main(void)
{
	test_identical();
	test_scaled();
	test_shifted();
	test_bad();
	test_grades();
	TEST_MAIN_END();
}
