/*
 * test_optim_reliability.c - reliability constraints in the direct
 * strategy (SPEC 14, docs/optim.md), against known answers.
 *
 * The problem: the baseline model bl with a linear structure (k_NL 0) at
 * 56 km/h, minimise the peak vehicle deceleration (rising with k_L)
 * subject to P(max_deformation_m <= 0.6) >= 0.95.  The deformation falls
 * with k_L, so the deterministic optimum k* sits on the constraint, and
 * with k_L scattered 5 % (k_L (1 + 0.05 Z)) the event is
 * k_L (1 + 0.05 Z) >= k*: P = Phi((1 - k* / k_L) / 0.05) whatever the
 * model, the reliable optimum k* / (1 - 0.05 z_0.95) = 1.08961 k*.
 * One scattered input and a Latin hypercube: each of the N draws in its
 * own 1/N of probability, so the common draws' quantile is P's to about
 * 1/N (100 draws: P within 0.01; 200: well within).
 *  - design-variable scatter: the ratio within 1 % (the common draws'
 *    5 % quantile of Z is z_0.05 to about 1 % of 0.05 z); the verified P
 *    at the answer and Phi there within the verification's interval
 *  - hybrid: both phases' best verified, the answer within 2 % (20 draws)
 *  - a "min" bound (P(deformation >= 0.4) >= 0.95, the deformation
 *    minimised): k*_min / (1 + 0.05 z_0.95) within 1 %
 *  - the speed scattered, N(56, 2) km/h, without the restraint's slack:
 *    the deformation is c(k_L) v, linear in the normal speed, so the
 *    reliable optimum is the deterministic one at 56 + 2 z_0.95 =
 *    59.290 km/h (within 1 %), and P there Phi((0.6 / c - 56) / 2)
 *    (within 0.01 of 0.95, inside the verified interval)
 *  - nsga2 (min deceleration, min deformation): every front point at
 *    k_L >= 0.99 x the reliable bound, one within 3 % of it (the
 *    deterministic front reaches down to k*), every point verified
 *  - load cases A 56 and B 40 km/h: the constraint and objective read in
 *    case B give the problem without cases at 40 km/h (to 1e-9), and on
 *    the worst case the problem at 56 km/h
 *  - speeds_kmh: each speed's answer the problem's alone at that speed;
 *    adaptive: each case's own design verified too, and each design of
 *    a smooth schedule
 *  - bad input: a 422 (or 400, 413) naming the field; "reliability" is
 *    the direct strategy's (422 in a surrogate study)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "test.h"
#include "test_optim_job.h"

#define Z95 1.6448536269514722

static const char *base_fmt =
	"{\"model\": \"bl\", \"speed_kmh\": %g, \"params\": {\"k_NL\": 0},"
	" \"algorithm\": \"sqp\", \"starts\": 2,"
	" \"variables\": {\"params.k_L\": [200000, 2000000]},"
	" \"objectives\": [\"peak_vehicle_decel_g\"],"
	" \"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.6%s}]%s}";

static double phi(double x)
{
	return 0.5 * erfc(-x / sqrt(2));
}

/* The best k_L of a problem at speed v with constraint extra and fields
 * extra2; the result (new reference) in *out if not NULL. */
static double best_k(double v, const char *con, const char *rest, json_t **out)
{
	char text[2048];
	struct err e;
	json_t *r, *b;
	double k = NAN;

	snprintf(text, sizeof(text), base_fmt, v, con, rest);
	r = solve(text, &e);
	CHECK(r != NULL, "solve %s: %s", text, e.msg);
	b = json_object_get(r, "best");
	if (b)
		k = json_number_value(json_object_get(json_object_get(b, "design"), "k_L"));
	if (out)
		*out = r;
	else
		json_decref(r);
	return k;
}

static json_t *rel0(json_t *r)
{
	return json_array_get(json_object_get(json_object_get(r, "best"), "reliability"), 0);
}

static void test_design_scatter(double k_det)
{
	json_t *r = NULL, *rel;
	double k = best_k(56, ", \"probability\": 0.95",
			  ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}", &r);
	double want = k_det / (1 - 0.05 * Z95), truth, p, lo, hi;

	rel = rel0(r);
	CHECK(rel != NULL, "best.reliability missing");
	truth = phi((1 - k_det / k) / 0.05);
	p = json_number_value(json_object_get(rel, "p"));
	lo = json_number_value(json_array_get(json_object_get(rel, "ci95"), 0));
	hi = json_number_value(json_array_get(json_object_get(rel, "ci95"), 1));
	printf("design scatter: k %.1f, known %.1f (%.3f %%); P %.3f [%.3f, %.3f] over %lld "
	       "runs, Phi there %.4f, over the samples %.3f\n", k, want,
	       100 * (k / want - 1), p, lo, hi,
	       (long long)json_integer_value(json_object_get(rel, "runs")), truth,
	       json_number_value(json_object_get(rel, "p_samples")));
	CHECK(fabs(k / want - 1) < 0.01, "reliable k_L %g, known %g (1 %%)", k, want);
	CHECK(fabs(truth - 0.95) < 0.01, "P at the answer by Phi %g, asked 0.95", truth);
	CHECK(lo <= truth && truth <= hi, "Phi %g outside the verified [%g, %g]", truth, lo, hi);
	CHECK(json_integer_value(json_object_get(rel, "runs")) == 200, "200 verification runs");
	CHECK(json_integer_value(json_object_get(r, "model_runs")) ==
	      json_integer_value(json_object_get(r, "simulations")) * 101 + 200,
	      "model_runs: each candidate once and at 100 draws, then 200 verifying");
	CHECK(fabs(json_number_value(json_object_get(rel, "quantile")) - 0.6) < 1e-4,
	      "the 95 %% quantile of the deformation on the bound");
	CHECK(json_number_value(json_object_get(rel, "p_samples")) >= 0.94,
	      "P over the common samples");
	{
		/* the row ends with P, lo, hi */
		char *csv = optimization_result_csv(r), *row = csv ? strchr(csv, '\n') : NULL;
		int commas = 0;
		char *c = row ? row + strlen(row) - 1 : NULL;
		while (c && c > row && commas < 3)
			commas += *--c == ',';
		CHECK(csv && strstr(csv, ",p@constraints[0],p_lo@constraints[0],"
				     "p_hi@constraints[0]\n"), "the CSV's reliability columns");
		CHECK(c && commas == 3 && strtod(c + 1, NULL) == p, "the CSV carries P (%s)",
		      c ? c : "");
		free(csv);
	}
	json_decref(r);
}

/* hybrid: the GA phase's best and the polished best both verified; the
 * answer the reliable bound (20 draws: within 2 %). */
static void test_hybrid(double k_det)
{
	static const char *fmt =
		"{\"model\": \"bl\", \"speed_kmh\": 56, \"params\": {\"k_NL\": 0},"
		" \"algorithm\": \"hybrid\", \"population\": 8, \"generations\": 3,"
		" \"max_iterations\": 20, \"variables\": {\"params.k_L\": [200000, 2000000]},"
		" \"objectives\": [\"peak_vehicle_decel_g\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.6,"
		" \"probability\": 0.95}], \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		" \"reliability\": {\"samples\": 20, \"verify\": 20}}";
	struct err e;
	json_t *r = solve(fmt, &e), *ga, *b;
	double k, want = k_det / (1 - 0.05 * Z95);

	CHECK(r != NULL, "hybrid: %s", e.msg);
	ga = json_object_get(json_object_get(r, "ga"), "best");
	b = json_object_get(r, "best");
	k = json_number_value(json_object_get(json_object_get(b, "design"), "k_L"));
	printf("hybrid: k %.1f, known %.1f (%.3f %%)\n", k, want, 100 * (k / want - 1));
	CHECK(json_integer_value(json_object_get(json_array_get(json_object_get(ga,
	      "reliability"), 0), "runs")) == 20, "hybrid: the GA phase's best verified");
	CHECK(json_integer_value(json_object_get(rel0(r), "runs")) == 20,
	      "hybrid: the best verified");
	CHECK(fabs(k / want - 1) < 0.02, "hybrid: k_L %g, known %g", k, want);
	json_decref(r);
}

/* A "min" bound: minimise the deformation subject to P(deformation >=
 * 0.4) >= 0.95: k_L (1 + 0.05 Z) <= k*_min, the reliable optimum
 * k*_min / (1 + 0.05 z_0.95) (the draws' 5 % quantile read). */
static void test_min_bound(void)
{
	static const char *fmt =
		"{\"model\": \"bl\", \"speed_kmh\": 56, \"params\": {\"k_NL\": 0},"
		" \"algorithm\": \"sqp\", \"starts\": 2,"
		" \"variables\": {\"params.k_L\": [200000, 4000000]},"
		" \"objectives\": [\"max_deformation_m\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m\", \"min\": 0.4%s}]%s}";
	char text[2048];
	struct err e;
	json_t *r;
	double k[2];

	for (int i = 0; i < 2; i++) {
		snprintf(text, sizeof(text), fmt, i ? ", \"probability\": 0.95" : "",
			 i ? ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}" : "");
		r = solve(text, &e);
		CHECK(r != NULL, "min bound %d: %s", i, e.msg);
		k[i] = json_number_value(json_object_get(json_object_get(json_object_get(r,
				"best"), "design"), "k_L"));
		if (i)
			CHECK(json_number_value(json_object_get(rel0(r), "min")) == 0.4,
			      "the reliability entry names its min");
		json_decref(r);
	}
	printf("min bound: k %.1f, known %.1f (%.3f %%)\n", k[1], k[0] / (1 + 0.05 * Z95),
	       100 * (k[1] * (1 + 0.05 * Z95) / k[0] - 1));
	CHECK(fabs(k[1] * (1 + 0.05 * Z95) / k[0] - 1) < 0.01, "min bound: k_L %g, known %g",
	      k[1], k[0] / (1 + 0.05 * Z95));
}

/* Without the restraint's slack the model is linear in its initial
 * state, so the deformation is c(k_L) v: a linear response of the normal
 * speed, P(c v <= 0.6) = Phi((0.6 / c - 56) / 2) with c the nominal
 * deformation / 56 at the answer. */
static void test_speed_scatter(void)
{
	static const char *fmt =
		"{\"model\": \"bl\", \"speed_kmh\": %g, \"params\": {\"k_NL\": 0, \"delta_oc\": 0},"
		" \"algorithm\": \"sqp\", \"starts\": 2,"
		" \"variables\": {\"params.k_L\": [200000, 2000000]},"
		" \"objectives\": [\"peak_vehicle_decel_g\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.6%s}]%s}";
	double v95 = 56 + 2 * Z95, k_det, k, d, truth, p, lo, hi;
	char text[2048];
	struct err e;
	json_t *r, *rel;

	snprintf(text, sizeof(text), fmt, v95, "", "");
	r = solve(text, &e);
	CHECK(r != NULL, "deterministic at %g km/h: %s", v95, e.msg);
	k_det = json_number_value(json_object_get(json_object_get(json_object_get(r, "best"),
								  "design"), "k_L"));
	json_decref(r);
	snprintf(text, sizeof(text), fmt, 56.0, ", \"probability\": 0.95",
		 ", \"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 2]}},"
		 " \"reliability\": {\"samples\": 200}");
	r = solve(text, &e);
	CHECK(r != NULL, "speed scatter: %s", e.msg);
	k = json_number_value(json_object_get(json_object_get(json_object_get(r, "best"),
							      "design"), "k_L"));
	d = json_number_value(json_object_get(json_object_get(json_object_get(r, "best"),
							      "metrics"), "max_deformation_m"));
	rel = rel0(r);
	truth = phi((0.6 * 56 / d - 56) / 2);
	p = json_number_value(json_object_get(rel, "p"));
	lo = json_number_value(json_array_get(json_object_get(rel, "ci95"), 0));
	hi = json_number_value(json_array_get(json_object_get(rel, "ci95"), 1));
	printf("speed scatter: k %.1f, deterministic at %.3f km/h %.1f (%.3f %%); nominal "
	       "deformation %.5f m, Phi %.4f, verified P %.3f [%.3f, %.3f]\n", k, v95, k_det,
	       100 * (k / k_det - 1), d, truth, p, lo, hi);
	CHECK(fabs(k / k_det - 1) < 0.01, "k_L %g under the speed's scatter, known %g", k,
	      k_det);
	CHECK(fabs(truth - 0.95) < 0.01, "Phi at the answer %g, asked 0.95", truth);
	CHECK(lo <= truth && truth <= hi, "Phi %g outside the verified [%g, %g]", truth, lo, hi);
	json_decref(r);
}

/* The front's smallest k_L and whether every point is verified. */
static double front_min_k(json_t *r, int *verified, int *n)
{
	json_t *f = json_object_get(r, "front");
	double m = INFINITY;

	*verified = 1;
	*n = (int)json_array_size(f);
	for (size_t i = 0; i < json_array_size(f); i++) {
		json_t *pt = json_array_get(f, i);
		json_t *rel = json_array_get(json_object_get(pt, "reliability"), 0);
		m = fmin(m, json_number_value(json_object_get(json_object_get(pt, "design"), "k_L")));
		*verified &= rel && json_integer_value(json_object_get(rel, "runs")) == 100;
	}
	return m;
}

static void test_front(double k_det)
{
	static const char *fmt =
		"{\"model\": \"bl\", \"speed_kmh\": 56, \"params\": {\"k_NL\": 0},"
		" \"algorithm\": \"nsga2\", \"population\": 20, \"generations\": 15,"
		" \"variables\": {\"params.k_L\": [200000, 2000000]},"
		" \"objectives\": [\"peak_vehicle_decel_g\", \"max_deformation_m\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.6%s}]%s}";
	char text[2048];
	struct err e;
	json_t *r;
	double want = k_det / (1 - 0.05 * Z95), m_rel, m_det;
	int ver, n, ver_d, n_d;

	snprintf(text, sizeof(text), fmt, ", \"probability\": 0.95",
		 ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"reliability\": {\"samples\": 50, \"verify\": 100}");
	r = solve(text, &e);
	CHECK(r != NULL, "nsga2 reliability: %s", e.msg);
	m_rel = front_min_k(r, &ver, &n);
	json_decref(r);
	snprintf(text, sizeof(text), fmt, "", "");
	r = solve(text, &e);
	CHECK(r != NULL, "nsga2: %s", e.msg);
	m_det = front_min_k(r, &ver_d, &n_d);
	json_decref(r);
	printf("nsga2: %d front points from k_L %.1f (reliable bound %.1f, %.2f %%), "
	       "deterministic front from %.1f (k* %.1f)\n", n, m_rel, want,
	       100 * (m_rel / want - 1), m_det, k_det);
	CHECK(n >= 2 && ver, "every front point verified (%d points)", n);
	CHECK(m_rel >= 0.99 * want && m_rel <= 1.03 * want, "front from %g, bound %g",
	      m_rel, want);
	CHECK(m_det < 0.97 * want, "the deterministic front reaches below the bound (%g)",
	      m_det);
}

static void test_load_cases(void)
{
	static const char *fmt =
		"{\"model\": \"bl\", \"speed_kmh\": 56, \"params\": {\"k_NL\": 0},"
		" \"algorithm\": \"sqp\", \"starts\": 2,"
		" \"variables\": {\"params.k_L\": [200000, 2000000]},"
		" \"objectives\": [\"peak_vehicle_decel_g%s\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m%s\", \"max\": 0.6,"
		" \"probability\": 0.95}], \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		" \"reliability\": {\"samples\": 50, \"verify\": 50},"
		" \"load_cases\": [{\"name\": \"A\", \"speed_kmh\": 56},"
		" {\"name\": \"B\", \"speed_kmh\": 40}]}";
	const char *rest = ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
			   " \"reliability\": {\"samples\": 50, \"verify\": 50}";
	char text[2048];
	struct err e;
	json_t *r;
	double kb, kw, k40 = best_k(40, ", \"probability\": 0.95", rest, NULL);
	double k56 = best_k(56, ", \"probability\": 0.95", rest, NULL);

	snprintf(text, sizeof(text), fmt, "@B", "@B");
	r = solve(text, &e);
	CHECK(r != NULL, "load cases @B: %s", e.msg);
	kb = json_number_value(json_object_get(json_object_get(json_object_get(r, "best"),
							       "design"), "k_L"));
	CHECK(rel0(r) && json_integer_value(json_object_get(rel0(r), "runs")) == 50,
	      "load cases: the best point verified");
	json_decref(r);
	snprintf(text, sizeof(text), fmt, "", "");
	r = solve(text, &e);
	CHECK(r != NULL, "load cases, worst case: %s", e.msg);
	kw = json_number_value(json_object_get(json_object_get(json_object_get(r, "best"),
							       "design"), "k_L"));
	json_decref(r);
	printf("load cases: in case B k_L %.3f (alone at 40 km/h %.3f), worst case %.3f "
	       "(alone at 56 km/h %.3f)\n", kb, k40, kw, k56);
	CHECK(fabs(kb / k40 - 1) < 1e-9, "case B %g, at 40 km/h alone %g", kb, k40);
	CHECK(fabs(kw / k56 - 1) < 1e-9, "worst case %g, at 56 km/h alone %g", kw, k56);
}

/* adaptive: with the constraint on the worst case (case A binding) the
 * passive design and each case's own are the reliable design at 56 km/h
 * (each case's objective, the deceleration, rises with k_L), each
 * verified. */
static void test_adaptive(double k56)
{
	static const char *text =
		"{\"model\": \"bl\", \"speed_kmh\": 56, \"params\": {\"k_NL\": 0},"
		" \"algorithm\": \"sqp\", \"starts\": 2, \"adaptive\": true,"
		" \"variables\": {\"params.k_L\": [200000, 2000000]},"
		" \"objectives\": [\"peak_vehicle_decel_g\"],"
		" \"constraints\": [{\"metric\": \"max_deformation_m\", \"max\": 0.6,"
		" \"probability\": 0.95}], \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		" \"reliability\": {\"samples\": 50, \"verify\": 50},"
		" \"load_cases\": [{\"name\": \"A\", \"speed_kmh\": 56},"
		" {\"name\": \"B\", \"speed_kmh\": 40}]}";
	struct err e;
	json_t *r = solve(text, &e), *cs;

	CHECK(r != NULL, "adaptive: %s", e.msg);
	cs = json_object_get(json_object_get(r, "adaptive"), "cases");
	CHECK(json_array_size(cs) == 2, "adaptive: two cases");
	for (size_t c = 0; c < json_array_size(cs); c++) {
		json_t *x = json_array_get(cs, c);
		json_t *rel = json_array_get(json_object_get(x, "reliability"), 0);
		double k = json_number_value(json_object_get(json_object_get(x, "design"), "k_L"));
		printf("adaptive: case %s own k_L %.1f (the reliable design at 56 km/h %.1f), "
		       "P %.3f over %lld runs\n", c ? "B" : "A", k, k56,
		       json_number_value(json_object_get(rel, "p")),
		       (long long)json_integer_value(json_object_get(rel, "runs")));
		CHECK(fabs(k / k56 - 1) < 1e-3, "adaptive case %zu: k_L %g, want %g", c, k, k56);
		CHECK(json_integer_value(json_object_get(rel, "runs")) == 50,
		      "adaptive case %zu verified", c);
	}
	json_decref(r);
}

/* speeds_kmh: each speed solved as the problem at that speed alone (the
 * same draws; the starts differ by speed, so to 1e-3), each verified. */
static void test_speeds(void)
{
	static const char *rest = ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
				  " \"reliability\": {\"samples\": 50, \"verify\": 50}";
	char text[2048], r2[512];
	struct err e;
	json_t *r, *sp;
	double k40 = best_k(40, ", \"probability\": 0.95", rest, NULL);
	double k56 = best_k(56, ", \"probability\": 0.95", rest, NULL);

	test_adaptive(k56);
	snprintf(r2, sizeof(r2), "%s, \"speeds_kmh\": [40, 56]", rest);
	snprintf(text, sizeof(text), base_fmt, 56.0, ", \"probability\": 0.95", r2);
	r = solve(text, &e);
	CHECK(r != NULL, "speeds: %s", e.msg);
	sp = json_object_get(r, "speeds");
	CHECK(json_array_size(sp) == 2, "two speeds");
	for (size_t i = 0; i < json_array_size(sp) && i < 2; i++) {
		json_t *b = json_object_get(json_array_get(sp, i), "best");
		json_t *rel = json_array_get(json_object_get(b, "reliability"), 0);
		double k = json_number_value(json_object_get(json_object_get(b, "design"), "k_L"));
		double want = i ? k56 : k40;
		printf("speeds: %s km/h k_L %.1f, alone %.1f; P %.3f over %lld runs\n",
		       i ? "56" : "40", k, want, json_number_value(json_object_get(rel, "p")),
		       (long long)json_integer_value(json_object_get(rel, "runs")));
		CHECK(fabs(k / want - 1) < 1e-3, "speed %zu: k_L %g, alone %g", i, k, want);
		CHECK(json_integer_value(json_object_get(rel, "runs")) == 50, "speed %zu verified", i);
	}
	json_decref(r);
	/* a smooth schedule with a vanishing weight: each smooth design is
	 * the speed's optimum (to 1e-3), verified */
	snprintf(r2, sizeof(r2), "%s, \"speeds_kmh\": [40, 56], \"schedule_smoothing\": 1e-9",
		 rest);
	snprintf(text, sizeof(text), base_fmt, 56.0, ", \"probability\": 0.95", r2);
	r = solve(text, &e);
	CHECK(r != NULL, "smooth schedule: %s", e.msg);
	sp = json_object_get(json_object_get(r, "smooth_schedule"), "speeds");
	CHECK(json_array_size(sp) == 2, "smooth schedule: two speeds");
	for (size_t i = 0; i < json_array_size(sp) && i < 2; i++) {
		json_t *b = json_object_get(json_array_get(sp, i), "best");
		json_t *rel = json_array_get(json_object_get(b, "reliability"), 0);
		double k = json_number_value(json_object_get(json_object_get(b, "design"), "k_L"));
		double want = i ? k56 : k40;
		printf("smooth schedule: %s km/h k_L %.1f, alone %.1f; P %.3f over %lld runs\n",
		       i ? "56" : "40", k, want, json_number_value(json_object_get(rel, "p")),
		       (long long)json_integer_value(json_object_get(rel, "runs")));
		CHECK(fabs(k / want - 1) < 1e-3, "smooth %zu: k_L %g, alone %g", i, k, want);
		CHECK(json_integer_value(json_object_get(rel, "runs")) == 50, "smooth %zu verified",
		      i);
	}
	json_decref(r);
}

static void test_canonical(void)
{
	char text[2048];
	struct err e;
	json_t *b, *c, *c2;

	snprintf(text, sizeof(text), base_fmt, 56.0, ", \"probability\": 0.9",
		 ", \"uncertainty\": {\"vehicle_mass_kg\": {\"uniform\": [1400, 1600]},"
		 " \"k_L\": {\"normal_rel\": 0.05}}, \"reliability\": {\"samples\": 64,"
		 " \"method\": \"monte-carlo\"}");
	b = json_loads(text, 0, NULL);
	c = job_kind_optimization.validate(b, &e);
	CHECK(c != NULL, "canonical: %s", e.msg);
	c2 = c ? job_kind_optimization.validate(c, &e) : NULL;
	CHECK(c2 && json_equal(c, c2), "the canonical problem parses to itself");
	CHECK(c && json_integer_value(json_object_get(json_object_get(c, "reliability"),
						      "verify")) == 200, "verify defaults to 200");
	json_decref(c2);
	json_decref(c);
	json_decref(b);
	/* with load cases: the constraint's "over" beside its probability */
	snprintf(text, sizeof(text), base_fmt, 56.0, ", \"probability\": 0.9",
		 ", \"uncertainty\": {\"params.k_L\": {\"normal_rel\": 0.05}},"
		 " \"load_cases\": [{\"name\": \"A\", \"speed_kmh\": 56},"
		 " {\"name\": \"B\", \"speed_kmh\": 40}]");
	b = json_loads(text, 0, NULL);
	c = job_kind_optimization.validate(b, &e);
	CHECK(c != NULL, "canonical with load cases: %s", e.msg);
	c2 = c ? job_kind_optimization.validate(c, &e) : NULL;
	CHECK(c2 && json_equal(c, c2), "the canonical problem with load cases parses to itself");
	json_decref(c2);
	json_decref(c);
	json_decref(b);
}

static void test_errors(void)
{
	static const struct { const char *con, *rest, *field; int status; } bad[] = {
		{", \"probability\": 1.5", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}",
		 "constraints[0].probability", 422},
		{", \"probability\": 0", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}",
		 "constraints[0].probability", 422},
		{", \"probability\": 0.9", "", "uncertainty", 422},
		{"", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}", "uncertainty", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal\": [1e6, 1e4]}}",
		 "uncertainty.k_L", 400},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 0]}}",
		 "uncertainty.speed_kmh", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"bogus\": {\"normal\": [1, 0.1]}}",
		 "uncertainty.bogus", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"reliability\": {\"samples\": 1}", "reliability.samples", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"reliability\": {\"samples\": 100000}", "reliability.samples", 413},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"reliability\": {\"draws\": 10}", "reliability", 400},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"reliability\": {\"method\": \"sobol\"}", "reliability.method", 400},
		{", \"min\": 0.1, \"probability\": 0.9",
		 ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}}",
		 "constraints[0].probability", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"speed_kmh\": {\"normal\": [56, 2]}},"
		 " \"speeds_kmh\": [40, 56]", "uncertainty.speed_kmh", 422},
		{", \"probability\": 0.9", ", \"uncertainty\": {\"k_L\": {\"normal_rel\": 0.05}},"
		 " \"strategy\": \"surrogate\", \"reliability\": {\"samples\": 10}",
		 "reliability", 422},
		{"", ", \"reliability\": {\"samples\": 10}", "reliability", 422},
	};
	char text[2048];

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(text, sizeof(text), base_fmt, 56.0, bad[i].con, bad[i].rest);
		check_bad(text, bad[i].status, bad[i].field);
	}
}

int main(void)
{
	double k_det = best_k(56, "", "", NULL);

	printf("deterministic: k* %.1f\n", k_det);
	test_errors();
	test_canonical();
	test_design_scatter(k_det);
	test_speed_scatter();
	test_min_bound();
	test_hybrid(k_det);
	test_load_cases();
	test_speeds();
	test_front(k_det);
	TEST_MAIN_END();
}
