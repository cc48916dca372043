/*
 * The one metric table (models/metrics.c) against what is derived from
 * it: metric_names (positions fixed: optimisation results order their
 * columns by them), metric_get, and the scalar part of a result's
 * metrics (api/result.c).  Adding a metric: add it to the expectations
 * below, nowhere else.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../models/metrics.h"
#include "../models/solve.h"
#include "../api/scenario.h"

/* metric_names as it has always been; new names go at the end. */
static const char *const want_names[] = {
	"hic15", "hic36", "peak_vehicle_decel_g", "peak_occupant_decel_g",
	"max_deformation_m", "max_occupant_excursion_m", "rebound_velocity_kmh",
	"addon_energy_ratio", "addon_energy_ratio_total", "delta_err_g",
	"ais3_risk", "energy_balance_error", "max_vehicle_travel_m", "olc_g",
	"occupant_a3ms_g", "vehicle_a3ms_g", "asi", "thiv_kmh", "phd_g", NULL,
};

static int n_table(void)
{
	int n = 0;
	while (metric_table[n].name)
		n++;
	return n;
}

static const struct metric_def *find(const char *name)
{
	for (const struct metric_def *d = metric_table; d->name; d++)
		if (strcmp(d->name, name) == 0)
			return d;
	return NULL;
}

static void test_names(void)
{
	int n = 0, named = 0;

	for (const struct metric_def *d = metric_table; d->name; d++)
		named += d->named;
	while (metric_names[n])
		n++;
	CHECK(n == named, "metric_names has %d names, the table %d named", n, named);
	for (int i = 0; want_names[i] || metric_names[i]; i++) {
		CHECK(want_names[i] && metric_names[i] &&
		      strcmp(want_names[i], metric_names[i]) == 0,
		      "metric_names[%d] is '%s', want '%s'", i,
		      metric_names[i] ? metric_names[i] : "(end)",
		      want_names[i] ? want_names[i] : "(end)");
		if (!want_names[i] || !metric_names[i])
			break;
	}
	for (int i = 0; metric_names[i]; i++) {
		const struct metric_def *d = find(metric_names[i]);
		CHECK(d && d->named, "'%s' is a named entry of the table", metric_names[i]);
	}
}

static void test_entries(void)
{
	int n = n_table();

	CHECK(n == 31, "the table has %d scalar metrics, want 31", n);
	for (int i = 0; i < n; i++) {
		const struct metric_def *d = &metric_table[i];
		CHECK(d->unit[0] && d->label[0] && d->doc[0], "'%s' has unit, label, doc",
		      d->name);
		CHECK(d->offset + sizeof(double) <= sizeof(struct metrics) &&
		      d->offset % sizeof(double) == 0, "'%s' offset %zu", d->name, d->offset);
		CHECK(find(d->name) == d, "'%s' appears once", d->name);
		CHECK(d->named || strstr(d->name, "_s"), "'%s' unnamed: a time", d->name);
	}
}

/* Every entry reads its own field: give each double of struct metrics a
 * distinct value and check a few by hand, and metric_get against them. */
static void test_values(void)
{
	struct metrics mx;
	double *v = (double *)&mx;

	memset(&mx, 0, sizeof(mx));
	for (size_t i = 0; i < offsetof(struct metrics, elem) / sizeof(double); i++)
		v[i] = 1.0 + (double)i;
	mx.ais3_risk = 0.25;
	mx.energy_balance_error = -1e-6;
	mx.delta_err_g = 31.5;
	CHECK(metric_value(&mx, find("hic15")) == mx.hic15.value, "hic15");
	CHECK(metric_value(&mx, find("hic36_t2_s")) == mx.hic36.t2_s, "hic36_t2_s");
	CHECK(metric_value(&mx, find("max_occupant_excursion_t_s")) ==
	      mx.max_occupant_excursion_t_s, "max_occupant_excursion_t_s");
	CHECK(metric_value(&mx, find("ais3_risk")) == 0.25, "ais3_risk");
	CHECK(metric_value(&mx, find("energy_balance_error")) == -1e-6,
	      "energy_balance_error");
	for (int i = 0; metric_names[i]; i++) {
		double x = -1;
		CHECK(metric_get(&mx, metric_names[i], &x) == 0 &&
		      x == metric_value(&mx, find(metric_names[i])), "metric_get '%s'",
		      metric_names[i]);
	}
	double x;
	CHECK(metric_get(&mx, "hic15_t1_s", &x) == -1, "a window bound is not named");
	CHECK(metric_get(&mx, "nope", &x) == -1, "unknown name");
}

/* The result's metrics object: every table entry with its value, then
 * the energy account and the end stops. */
static void test_encode(void)
{
	const struct model *m = model_find("eidv");
	struct model_inst mi;
	struct metrics mx;
	double *v = (double *)&mx;

	memset(&mx, 0, sizeof(mx));
	for (size_t i = 0; i < offsetof(struct metrics, elem) / sizeof(double); i++)
		v[i] = 0.5 + (double)i;
	memset(&mi, 0, sizeof(mi));
	mi.m = m;
	json_t *o = metrics_encode(&mi, &mx);
	CHECK(json_object_size(o) == (size_t)n_table() + 2, "%zu keys",
	      json_object_size(o));
	for (const struct metric_def *d = metric_table; d->name; d++)
		CHECK(json_real_value(json_object_get(o, d->name)) == metric_value(&mx, d),
		      "encoded '%s'", d->name);
	CHECK(json_object_get(o, "energy_j") && json_object_get(o, "stops_reached"),
	      "energy_j, stops_reached");
	json_decref(o);
}

/* max_vehicle_travel_m is the largest x_v: on bl (the structure against
 * the barrier) the same as the crush; behind a bumper (eidv) the crush
 * plus the extended element's stroke at that instant, so at least the
 * crush and at most crush + the largest bumper travel. */
static void test_travel(void)
{
	struct solver *sv = solver_new();
	struct solve_opts o;
	struct trace tr;
	struct metrics mx;
	struct model_inst mi;
	struct err e;

	solve_opts_default(&o);
	trace_init(&tr);
	const char *ids[] = {"bl", "eidv"};
	for (int k = 0; k < 2; k++) {
		const struct model *m = model_find(ids[k]);
		model_inst_prepare(&mi, m, 56, 0, NULL, NULL, NULL, NULL);
		CHECK(solve_run(sv, &mi, &o, &tr, &e) == 0, "%s runs", ids[k]);
		metrics_compute(&mi, &tr, NULL, &mx);
		double xmax = -1, xb = 0;
		for (int i = 0; i < tr.n; i++) {
			xmax = fmax(xmax, tr.x[i * tr.n_masses]);
			if (tr.n_masses > 2)
				xb = fmax(xb, tr.x[i * tr.n_masses + 2]);
		}
		CHECK(mx.max_vehicle_travel_m == xmax, "%s: travel %.6g is the largest "
		      "x_v %.6g", ids[k], mx.max_vehicle_travel_m, xmax);
		if (k == 0)
			CHECK_NEAR(mx.max_vehicle_travel_m, mx.max_deformation_m, 1e-12,
				   "bl: the vehicle's travel is the structure's crush");
		else
			CHECK(mx.max_vehicle_travel_m > mx.max_deformation_m + 0.05 &&
			      mx.max_vehicle_travel_m <= mx.max_deformation_m + xb + 1e-12,
			      "eidv: crush %.4g < travel %.4g <= crush + bumper %.4g",
			      mx.max_deformation_m, mx.max_vehicle_travel_m, xb);
	}
	trace_release(&tr);
	solver_free(sv);
}

/* The range column: the physical range a surface's prediction is
 * checked against (study/surrogate.c and study/robustness.c both read
 * it).  Known answers: injury values, decelerations, lengths and speeds
 * [0, inf), the risk [0, 1], the energy shares [0, 100] %, the energy
 * balance error of either sign; an unknown name unbounded. */
static void test_ranges(void)
{
	static const struct { const char *name; double lo, hi; } want[] = {
		{"hic15", 0, INFINITY}, {"max_deformation_m", 0, INFINITY},
		{"rebound_velocity_kmh", 0, INFINITY}, {"ais3_risk", 0, 1},
		{"addon_energy_ratio", 0, 100}, {"addon_energy_ratio_total", 0, 100},
		{"energy_balance_error", -INFINITY, INFINITY},
		{"no_such_metric", -INFINITY, INFINITY},
	};
	for (size_t i = 0; i < sizeof(want) / sizeof(want[0]); i++) {
		double lo, hi;
		metric_range(want[i].name, &lo, &hi);
		CHECK(lo == want[i].lo && hi == want[i].hi, "range of '%s' [%g, %g], want "
		      "[%g, %g]", want[i].name, lo, hi, want[i].lo, want[i].hi);
	}
	for (const struct metric_def *d = metric_table; d->name; d++)
		CHECK(d->range_lo < d->range_hi, "'%s': empty range", d->name);
}

int main(void)
{
	test_names();
	test_ranges();
	test_travel();
	test_entries();
	test_values();
	test_encode();
	TEST_MAIN_END();
}
