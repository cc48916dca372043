/*
 * Test figures (signal/figures.c) and channel selection (signal/select.c)
 * on generated channels with answers in closed form.
 *
 * Vehicle: a half-sine acceleration a(t) = -A sin(pi t / T) on [0, T],
 * zero elsewhere, 10 ms of pre-trigger, sampled at 10 kHz, v0 = 50 km/h:
 *   v(t) = v0 - (A T / pi)(1 - cos(pi t / T)),  delta_v = 2 A T / pi,
 *   rebound = max(0, delta_v - v0),  v = 0 at cos(pi t* / T) = 1 - pi v0 / (A T),
 *   crush = x(t*) = v0 t* - (A T / pi)(t* - (T / pi) sin(pi t* / T)).
 * The CFC 180 / CFC 60 filters barely touch a 100 ms pulse: delta_v within
 * 0.1 %, crush and its time within 0.5 %, peak deceleration A / g within
 * 0.5 % (the filters round the pulse's corners, not its crest).
 * Head: a 10 ms, 60 g half-sine split over X and Z (0.6, 0.8): the
 * resultant is the half-sine; HIC from the closed form of tests/test_hic.c
 * (window centred, tan u = 5u/3) within 1 % after CFC 1000, peak 60 g
 * within 0.5 %, AIS3+ as ais3_risk of that HIC.
 */
#include <string.h>
#include "test.h"
#include "../signal/figures.h"
#include "../signal/select.h"
#include "../signal/units.h"

static struct sig_channel *add(struct sig_test *t, const char *code, const char *unit,
			       double t0, double dt, int n)
{
	struct sig_channel *c = sig_test_add(t);
	snprintf(c->code, sizeof(c->code), "%s", code);
	sig_channel_set_unit(c, unit, strlen(unit));
	c->t0_s = t0;
	c->dt_s = dt;
	c->n = n;
	c->values = calloc((size_t)n, sizeof(double));
	return c;
}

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

/* OLC of the exact half-sine motion (SPEC 13: 65 mm free, then the
 * constant deceleration that meets the vehicle's velocity after 235 mm
 * more), by bisection on the relative travel s(t) = v0 t - x(t). */
static double hs_dv(double A, double T, double t)
{
	t = fmin(t, T);
	return A * T / M_PI * (1 - cos(M_PI * t / T));
}

static double hs_rel(double A, double T, double t)
{
	double tc = fmin(t, T);
	return A * T / M_PI * (tc - T / M_PI * sin(M_PI * tc / T)) + hs_dv(A, T, T) * (t - tc);
}

static double bisect(double A, double T, double t1, double lo, double hi)
{
	/* t1 < 0: the root of s = 0.065; else of s - dv (t - t1) / 2 = 0.3 */
	for (int i = 0; i < 200; i++) {
		double m = 0.5 * (lo + hi);
		double g = t1 < 0 ? hs_rel(A, T, m) - 0.065
				  : hs_rel(A, T, m) - 0.5 * hs_dv(A, T, m) * (m - t1) - 0.3;
		if (g < 0)
			lo = m;
		else
			hi = m;
	}
	return 0.5 * (lo + hi);
}

static double olc_closed(double A, double T, double *t1, double *t2)
{
	*t1 = bisect(A, T, -1, 0, 0.2);
	*t2 = bisect(A, T, *t1, *t1 + 1e-9, 0.2);
	return hs_dv(A, T, *t2) / (*t2 - *t1) / UNITS_G;
}

static void check_vehicle(double A_g, double v0_kmh)
{
	struct sig_test t;
	struct figures_vehicle f;
	struct err e;
	double T = 0.1, A = A_g * UNITS_G, v0 = v0_kmh / 3.6;

	sig_test_init(&t);
	struct sig_channel *c = add(&t, "10VEHC000000ACXP", "m/s^2", -0.01, 1e-4, 2101);
	for (int i = 0; i < c->n; i++) {
		double ti = sig_time(c, i);
		c->values[i] = ti >= 0 && ti <= T ? -A * sin(M_PI * ti / T) : 0;
	}
	CHECK(figures_vehicle(c, v0_kmh, &f, &e) == 0, "vehicle: %s", e.msg);
	double dv = 2 * A * T / M_PI;
	CHECK_NEAR(f.delta_v_kmh, dv * 3.6, 1e-3, "delta_v_kmh");
	CHECK_NEAR(f.peak_decel_g, A_g, 5e-3, "peak_decel_g");
	CHECK_NEAR(f.peak_decel_t_s, T / 2, 1e-2, "peak time");
	/* SPEC 13: the 3 ms clip A cos(pi 3 ms / 2T) of the CFC 60 pulse and
	 * the OLC of the CFC 180 velocity, each within 0.5 % (the filters) */
	CHECK_NEAR(f.a3ms_g, A_g * cos(M_PI * 0.003 / (2 * T)), 5e-3, "vehicle a3ms_g");
	double t1, t2, olc = olc_closed(A, T, &t1, &t2);
	if (t2 < 0.19) {
		CHECK_NEAR(f.olc_g, olc, 5e-3, "vehicle olc_g");
		CHECK_NEAR(f.olc_t2_s, t2, 5e-3, "olc t2");
	}
	CHECK(!f.sign_reversed && !f.warning[0], "a negative X acceleration is read as it is");
	/* the same pulse written positive (a deceleration): the same figures,
	 * with the sign reversed and a warning */
	struct figures_vehicle g;
	for (int i = 0; i < c->n; i++)
		c->values[i] = -c->values[i];
	CHECK(figures_vehicle(c, v0_kmh, &g, &e) == 0 && g.sign_reversed &&
	      strstr(g.warning, "10VEHC000000ACXP gains speed"), "written positive: %s", g.warning);
	CHECK(g.delta_v_kmh == f.delta_v_kmh && g.peak_decel_g == f.peak_decel_g &&
	      g.dynamic_crush_m == f.dynamic_crush_m && g.olc_g == f.olc_g,
	      "written positive: the same figures (delta-v %g vs %g)", g.delta_v_kmh, f.delta_v_kmh);
	for (int i = 0; i < c->n; i++)
		c->values[i] = -c->values[i];
	if (dv < v0) {
		/* the vehicle never stops: no rebound, the crush grows to the end */
		CHECK(f.rebound_velocity_kmh == 0, "rebound %g without one", f.rebound_velocity_kmh);
		CHECK(f.time_of_dynamic_crush_s == sig_time(c, c->n - 1), "crush time %g",
		      f.time_of_dynamic_crush_s);
		sig_test_release(&t);
		return;
	}
	double ts = T / M_PI * acos(1 - M_PI * v0 / (A * T));
	double crush = v0 * ts - A * T / M_PI * (ts - T / M_PI * sin(M_PI * ts / T));
	CHECK_NEAR(f.rebound_velocity_kmh, (dv - v0) * 3.6, 5e-3, "rebound_velocity_kmh");
	CHECK_NEAR(f.dynamic_crush_m, crush, 5e-3, "dynamic_crush_m");
	CHECK_NEAR(f.time_of_dynamic_crush_s, ts, 5e-3, "time_of_dynamic_crush_s");
	sig_test_release(&t);
}

static void check_head(void)
{
	struct sig_test t;
	struct figures_head f;
	struct err e;
	double D = 0.010, A = 60;

	sig_test_init(&t);
	const struct sig_channel *ch[3] = {
		add(&t, "11HEAD0000H3ACXP", "g", -0.01, 1e-4, 1001), NULL, NULL};
	ch[1] = add(&t, "11HEAD0000H3ACYP", "g", -0.01, 1e-4, 1001);
	ch[2] = add(&t, "11HEAD0000H3ACZP", "g", -0.01, 1e-4, 1001);
	ch[0] = &t.ch[0];
	for (int i = 0; i < 1001; i++) {
		double ti = sig_time(ch[0], i), a = ti >= 0 && ti <= D ? A * UNITS_G * sin(M_PI * ti / D) : 0;
		t.ch[0].values[i] = 0.6 * a;
		t.ch[2].values[i] = -0.8 * a;
	}
	CHECK(figures_head(ch, &f, &e) == 0, "head: %s", e.msg);
	double u = u_star(), Tw = 2 * D * u / M_PI, hic = Tw * pow(A * sin(u) / u, 2.5);
	CHECK_NEAR(f.hic15.value, hic, 1e-2, "hic15 of a 10 ms 60 g half-sine");
	CHECK_NEAR(f.hic36.value, hic, 1e-2, "hic36 (the same window)");
	CHECK_NEAR(f.hic15.t2_s - f.hic15.t1_s, Tw, 0.03, "hic15 window length");
	CHECK(fabs(0.5 * (f.hic15.t1_s + f.hic15.t2_s) - D / 2) <= 1.5e-4, "hic15 window centred: %g %g",
	      f.hic15.t1_s, f.hic15.t2_s);
	CHECK_NEAR(f.peak_resultant_g, A, 5e-3, "peak_resultant_g");
	CHECK_NEAR(f.ais3_risk, ais3_risk(f.hic15.value), 1e-12, "ais3_risk");

	/* SPEC 13, channels that disagree in time base: X at 20 kHz, Y at
	 * 10 kHz, Z at 5 kHz, each filtered at its own rate and resampled onto
	 * 20 kHz over the time all share: the closed-form HIC within 1 % */
	{
		struct sig_test m;
		struct figures_head fm;
		double dts[3] = {5e-5, 1e-4, 2e-4}, w[3] = {0.6, 0, -0.8};
		const struct sig_channel *mc[3];
		sig_test_init(&m);
		for (int k = 0; k < 3; k++) {
			static const char *const code[3] = {"11HEAD0000H3ACXP", "11HEAD0000H3ACYP",
							    "11HEAD0000H3ACZP"};
			int nk = (int)lround(0.1 / dts[k]) + 1;
			struct sig_channel *c = add(&m, code[k], "g", -0.01, dts[k], nk);
			for (int i = 0; i < nk; i++) {
				double ti = sig_time(c, i);
				c->values[i] = ti >= 0 && ti <= D ? w[k] * A * UNITS_G * sin(M_PI * ti / D) : 0;
			}
		}
		for (int k = 0; k < 3; k++)
			mc[k] = &m.ch[k];
		CHECK(figures_head(mc, &fm, &e) == 0 && strstr(fm.warning, "resampled linearly onto 5e-05 s"),
		      "mixed dt: %s %s", e.msg, fm.warning);
		CHECK_NEAR(fm.hic15.value, hic, 1e-2, "mixed dt: hic15");
		CHECK_NEAR(fm.peak_resultant_g, A, 1e-2, "mixed dt: peak");
		sig_test_release(&m);
	}
	/* SPEC 13: a channel shorter than the rest is figured on the span all
	 * share, with a warning; the zero Y channel cut at 80 ms changes
	 * nothing of a 10 ms pulse */
	struct figures_head g;
	CHECK(figures_head(ch, &f, &e) == 0, "head again: %s", e.msg);
	t.ch[1].n = 900;
	CHECK(figures_head(ch, &g, &e) == 0 && strstr(g.warning, "11HEAD0000H3ACYP") &&
	      strstr(g.warning, "figured on the time all share"), "short Y: %s", g.warning);
	CHECK_NEAR(g.hic15.value, f.hic15.value, 1e-9, "short Y: the same HIC15");
	CHECK(!f.warning[0], "equal spans: no warning (%s)", f.warning);
	CHECK_NEAR(f.a3ms_g, A * cos(M_PI * 0.003 / (2 * D)), 1e-2, "head a3ms of the resultant");
	t.ch[1].n = 1001;
	t.ch[1].t0_s = 0;  /* 100 samples later: the common span is 0 to 90 ms */
	CHECK(figures_head(ch, &g, &e) == 0 && strstr(g.warning, "0 to 0.09 s"), "late Y: %s",
	      g.warning);
	CHECK_NEAR(g.hic15.value, f.hic15.value, 1e-6, "late Y: the same HIC15");
	/* half a sample: resampled onto a grid half a sample later, X and Z
	 * interpolated between their samples: HIC within 1e-3 */
	t.ch[1].t0_s = -0.00995;
	CHECK(figures_head(ch, &g, &e) == 0 && strstr(g.warning, "resampled linearly"), "mixed t0: %s",
	      g.warning);
	CHECK_NEAR(g.hic15.value, f.hic15.value, 1e-3, "mixed t0: HIC15");
	t.ch[1].t0_s = -0.01;
	sig_channel_set_unit(&t.ch[2], "kN", 2);
	CHECK(figures_head(ch, &f, &e) == -1 && strstr(e.msg, "11HEAD0000H3ACZP is in 'kN', not an acceleration"),
	      "force as head: %s", e.msg);
	sig_test_release(&t);
}

static void check_integrate_and_errors(void)
{
	double y[101], out[101];
	struct sig_test t;
	struct figures_vehicle f;
	struct err e;

	/* the trapezoid rule is exact on a straight line: integral of 3 + 2t */
	for (int i = 0; i <= 100; i++)
		y[i] = 3 + 2 * (i * 0.01);
	figures_integrate(y, 101, 0.01, 5, out);
	CHECK_NEAR(out[100], 5 + 3 + 1, 1e-13, "trapezoid on a line");
	sig_test_init(&t);
	struct sig_channel *c = add(&t, "10VEHC000000ACXP", "g", -0.2, 1e-4, 100);
	CHECK(figures_vehicle(c, 50, &f, &e) == -1 && strstr(e.msg, "before time zero"), "ends early: %s", e.msg);
	c->t0_s = 0;
	c->dt_s = 2e-3;  /* 500 Hz: too coarse for CFC 180 (design 374 Hz > Nyquist 250 Hz) */
	CHECK(figures_vehicle(c, 50, &f, &e) == -1 && strstr(e.msg, "CFC 180 needs a sampling interval below"),
	      "coarse: %s", e.msg);
	sig_test_release(&t);
}

static void check_select(void)
{
	struct sig_test t;
	struct err e;
	int idx[3];

	sig_test_init(&t);
	add(&t, "10SILL0000LEACXP", "g", 0, 1e-4, 2);
	add(&t, "20VEHC000000ACXP", "g", 0, 1e-4, 2);
	add(&t, "10VEHC000000ACXP", "g", 0, 1e-4, 2);
	add(&t, "10VEHC000000ACYP", "g", 0, 1e-4, 2);
	add(&t, "11HEAD0000H3ACXP", "g", 0, 1e-4, 2);
	add(&t, "11HEAD0000H3ACZP", "g", 0, 1e-4, 2);
	add(&t, "13HEAD0000H3ACXP", "g", 0, 1e-4, 2);
	add(&t, "13HEAD0000H3ACYP", "g", 0, 1e-4, 2);
	add(&t, "13HEAD0000H3ACZP", "g", 0, 1e-4, 2);
	CHECK(select_match("10VEHC??????ACXP", "10VEHC000000ACXP") && select_match("10vehc000000acxp", "10VEHC000000ACXP") &&
		      !select_match("10VEHC??????ACYP", "10VEHC000000ACXP"),
	      "select_match");
	CHECK(select_vehicle(&t) == 2, "vehicle: VEHC of test object 1 before SILL and object 2, got %d",
	      select_vehicle(&t));
	CHECK(select_head(&t, NULL, idx, &e) == 0 && idx[0] == 6 && idx[1] == 7 && idx[2] == 8,
	      "head: the first complete X/Y/Z set");
	CHECK(select_head(&t, "11HEAD0000H3AC?P", idx, &e) == -1 && strstr(e.msg, "one X, one Y and one Z"),
	      "incomplete head set: %s", e.msg);
	CHECK(select_one(&t, "1?HEAD0000H3ACXP", "--channel", &e) == -1 && strstr(e.msg, "matches 2 channels"),
	      "ambiguous: %s", e.msg);
	CHECK(select_one(&t, "10VEHC000000ACZP", "--channel", &e) == -1 && strstr(e.msg, "matches no channel"),
	      "none: %s", e.msg);
	CHECK(select_one(&t, "10VEHC", "--vehicle", &e) == -1 && strstr(e.msg, "'--vehicle' must be a 16-character"),
	      "short: %s", e.msg);
	CHECK(select_one(&t, "10VEHC00000*ACXP", "--vehicle", &e) == -1, "'*' taken as a wildcard");
	sig_test_release(&t);
	sig_test_init(&t);
	add(&t, "11HEAD0000H3ACXP", "g", 0, 1e-4, 2);
	CHECK(select_vehicle(&t) == -1 && select_head(&t, NULL, idx, &e) == 1, "nothing to find");
	sig_test_release(&t);
}

/* Lateral delta-v (SPEC 13): a Y acceleration A sin(pi t / T) on [0, 2T]
 * (one whole period: the vehicle gains v_y = (A T / pi)(1 - cos(pi t / T))
 * and loses it again), 10 ms of pre-trigger: the largest |v_y| is
 * 2 A T / pi at t = T; with its sign reversed -2 A T / pi.  CFC 180 on an
 * 80 ms half-period: within 0.2 % and 1 ms. */
static void check_lateral(double A_g, double T)
{
	struct sig_test t;
	struct err e;
	double A = A_g * UNITS_G, dv, ts, want = 2 * A * T / M_PI * 3.6;

	sig_test_init(&t);
	struct sig_channel *c = add(&t, "10VEHC000000ACYP", "m/s^2", -0.01, 1e-4, 2501);
	for (int s = 1; s >= -1; s -= 2) {
		for (int i = 0; i < c->n; i++) {
			double ti = sig_time(c, i);
			c->values[i] = ti >= 0 && ti <= 2 * T ? s * A * sin(M_PI * ti / T) : 0;
		}
		CHECK(figures_lateral(c, &dv, &ts, &e) == 0, "lateral: %s", e.msg);
		CHECK_NEAR(dv, s * want, 2e-3, "lateral delta-v of a whole-period sine");
		CHECK(fabs(ts - T) <= 1e-3, "lateral delta-v at %g s, want %g", ts, T);
	}
	sig_channel_set_unit(c, "N", 1);
	CHECK(figures_lateral(c, &dv, &ts, &e) < 0 && strstr(e.msg, "not an acceleration"),
	      "a force is not a lateral acceleration: %s", e.msg);
	sig_test_release(&t);
}

int main(void)
{
	check_lateral(8, 0.08);  /* 8 g over 80 ms: 2 A T / pi = 14.4 km/h */
	check_vehicle(30, 50);   /* delta_v 67.4 km/h: rebound 17.4 km/h */
	check_vehicle(35, 64);   /* delta_v 78.7 km/h: rebound 14.7 km/h */
	check_vehicle(20, 56);   /* delta_v 45.0 km/h < v0: no stop, no rebound */
	check_head();
	check_integrate_and_errors();
	check_select();
	TEST_MAIN_END();
}
