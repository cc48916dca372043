/*
 * Only the work that is asked (issue 24): a run that leaves metric parts
 * out (struct sim's metrics_skip, models/metrics.h's enum metrics_part)
 * carries every metric it computes with the same bits as a full run, for
 * every model of the registry and for a load case against a partner
 * (moving barrier, vehicle); a part left out leaves its fields 0.  And the
 * "metrics" list: a sweep's canonical form, what it skips, its 400s.
 * A lean trace (struct sim's lean, a sweep's runs: the element energies
 * only at the samples the metrics read, DP5 interpolating them only
 * there) gives the same metrics and the same validity, message for
 * message, over every model, both integrators and several speeds, and
 * every column it keeps has a full run's bits.
 * Tolerance: none -- the comparisons are of the bits (memcmp).
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../api/sweep.h"

static int same_bits(double a, double b)
{
	return memcmp(&a, &b, sizeof a) == 0;
}

/* The metrics of a run with parts skip left out against a full run's;
 * 1 when they differ (each difference reported). */
static int metrics_differ(const struct metrics *part, const struct metrics *full,
			  int n_elems, unsigned skip, const char *what)
{
	int bad = 0;

	for (const struct metric_def *d = metric_table; d->name; d++) {
		double a = metric_value(part, d), b = metric_value(full, d);
		if (metric_part(d) & skip ? a != 0 : !same_bits(a, b)) {
			CHECK(0, "%s skip %u: %s %.17g, full run %.17g", what, skip,
			      d->name, a, b);
			bad = 1;
		}
	}
	for (int k = 0; k < n_elems; k++)
		bad |= !same_bits(part->elem[k].stored_j, full->elem[k].stored_j) ||
		       !same_bits(part->elem[k].dissipated_j, full->elem[k].dissipated_j);
	return bad | (part->stops_reached != full->stops_reached);
}

/* sc with parts skip left out against the full run: every metric of a
 * part computed bit for bit, the validity the same. */
static void compare_parts(const struct scenario *sc, const char *what)
{
	struct solver *s = solver_new();
	struct sim full, part;
	struct err e;

	sim_init(&full);
	sim_init(&part);
	err_clear(&e);
	int rc = sim_run(sc, s, &full, &e);
	CHECK(rc == 0, "%s: full run: %s", what, e.msg);
	for (unsigned skip = 0; rc == 0 && skip <= METRICS_ALL; skip++) {
		part.metrics_skip = skip;
		part.lean = (int)(skip & 1) && sc->load_case.spec.type == COLLISION_RIGID_BARRIER;
		if (sim_run(sc, s, &part, &e)) {
			CHECK(0, "%s skip %u: %s", what, skip, e.msg);
			continue;
		}
		int bad = metrics_differ(&part.mx, &full.mx, sc->model->n_elems, skip, what);
		if (sc->load_case.spec.type == COLLISION_VEHICLE && full.coll && part.coll)
			bad |= metrics_differ(&part.coll->pmx, &full.coll->pmx,
					      full.coll->pmi.m->n_elems, skip, what);
		bad |= part.val.valid != full.val.valid || part.val.n != full.val.n;
		CHECK(!bad, "%s skip %u: energy account, stops and validity as a full run",
		      what, skip);
	}
	sim_release(&full);
	sim_release(&part);
	solver_free(s);
}

static int same_array(const double *a, const double *b, size_t n)
{
	return memcmp(a, b, n * sizeof(double)) == 0;
}

/* The columns a lean trace keeps against a full run's: every sample's
 * states and outputs, the energies at sample 0, the peak crush's and the
 * last; the others untouched (poisoned before the run). */
static int lean_trace_differs(const struct trace *l, const struct trace *f, int ipk)
{
	size_t n = (size_t)f->n, nm = (size_t)f->n_masses, ne = (size_t)f->n_elems;
	int bad = l->n != f->n || !same_array(l->t, f->t, n) ||
		  !same_array(l->x, f->x, n * nm) || !same_array(l->v, f->v, n * nm) ||
		  !same_array(l->a, f->a, n * nm) ||
		  !same_array(l->deformation, f->deformation, n) ||
		  !same_array(l->excursion, f->excursion, n) ||
		  !same_array(l->force, f->force, n * ne) ||
		  !same_array(l->stroke, f->stroke, n * ne) ||
		  !same_array(l->stored, f->stored, n * ne) ||
		  memcmp(l->flags, f->flags, n * sizeof(unsigned)) || l->flags_any != f->flags_any;
	int kept[3] = {0, ipk, f->n - 1}, skipped = 0;
	for (int k = 0; k < 3; k++)
		bad |= !same_array(l->diss + kept[k] * ne, f->diss + kept[k] * ne, ne) ||
		       !same_array(l->visc + kept[k] * ne, f->visc + kept[k] * ne, ne);
	for (size_t i = 0; i < n * ne; i++)
		skipped += isnan(l->diss[i]);
	/* a pulse that crushes at every sample keeps every sample */
	return bad || (skipped == 0 && ipk < f->n / 2);
}

/* sc run lean against the full run: metrics (every part), validity item
 * for item, the kept columns. */
static void compare_lean(const struct scenario *sc, const char *what)
{
	struct solver *s = solver_new();
	struct sim full, lean;
	struct err e;

	sim_init(&full);
	sim_init(&lean);
	err_clear(&e);
	int rc = sim_run(sc, s, &full, &e) | sim_run(sc, s, &lean, &e);
	CHECK(rc == 0, "%s: runs: %s", what, e.msg);
	if (rc == 0) {
		size_t ne = (size_t)lean.tr.n * (size_t)lean.tr.n_elems;
		for (size_t i = 0; i < ne; i++)
			lean.tr.diss[i] = lean.tr.visc[i] = NAN;
		lean.lean = 1;
		rc = sim_run(sc, s, &lean, &e);
	}
	if (rc == 0) {
		int ipk = 0;
		for (int i = 0; i < full.tr.n; i++)
			ipk = full.tr.deformation[i] > full.tr.deformation[ipk] ? i : ipk;
		int bad = metrics_differ(&lean.mx, &full.mx, sc->model->n_elems, 0, what);
		bad |= lean.val.valid != full.val.valid || lean.val.n != full.val.n;
		for (int k = 0; !bad && k < full.val.n; k++)
			bad |= strcmp(lean.val.items[k].message, full.val.items[k].message) != 0;
		CHECK(!bad, "%s lean: every metric and the validity as a full run", what);
		CHECK(!lean_trace_differs(&lean.tr, &full.tr, ipk),
		      "%s lean: the kept columns a full run's bits, energies kept at 3 samples "
		      "of %d at least", what, full.tr.n);
	}
	sim_release(&full);
	sim_release(&lean);
	solver_free(s);
}

static void every_model_lean(void)
{
	static const double speeds[] = {30, 56, 80};
	for (int i = 0; model_table[i]; i++)
		for (int g = 0; g < SOLVE_N_INTEGRATORS; g++)
			for (int v = 0; v < 3; v++) {
				struct scenario sc;
				char what[96];
				scenario_init(&sc);
				sc.model = model_table[i];
				sc.integrator = g;
				scenario_set(&sc, "speed_kmh", speeds[v], NULL);
				snprintf(what, sizeof what, "%s %s %g km/h", sc.model->id,
					 solve_integrator_names[g], speeds[v]);
				compare_lean(&sc, what);
				scenario_release(&sc);
			}
}

static void every_model(void)
{
	for (int i = 0; model_table[i]; i++) {
		struct scenario sc;
		scenario_init(&sc);
		sc.model = model_table[i];
		scenario_set(&sc, "speed_kmh", 50, NULL);
		compare_parts(&sc, sc.model->id);
		scenario_release(&sc);
	}
}

/* A scenario from JSON (the load cases' fields are parsed there). */
static void load_case(const char *text, const char *what)
{
	struct scenario sc;
	struct err e;
	json_t *j = json_loads(text, 0, NULL);

	err_clear(&e);
	int rc = scenario_from_json(j, NULL, &sc, &e);
	CHECK(rc == 0, "%s parses: %s", what, e.msg);
	if (rc == 0)
		compare_parts(&sc, what);
	scenario_release(&sc);
	json_decref(j);
}

static void metric_list(void)
{
	struct sweep sw;
	struct err e;
	json_t *j = json_loads("{\"model\": \"bl\", \"speed_kmh\": 50, \"grid\": "
			       "{\"speed_kmh\": [40, 50]}, \"metrics\": [\"olc_g\", \"hic15\"]}",
			       0, NULL);

	err_clear(&e);
	CHECK(sweep_from_json(j, 100, &sw, &e) == 0, "metrics list parses: %s", e.msg);
	CHECK(sw.metrics.n == 2 && !strcmp(metric_table[sw.metrics.idx[0]].name, "hic15"),
	      "kept in the table's order");
	CHECK(sw.metrics_skip == (METRICS_ALL & ~(METRICS_HIC | METRICS_OLC)),
	      "hic15 and olc_g need HIC and OLC only (skip %u)", sw.metrics_skip);
	json_t *c = sweep_canonical(&sw);
	char *t = json_dump_exact(json_object_get(c, "metrics"), JSON_ENCODE_ANY);
	CHECK(!strcmp(t, "[\"hic15\",\"olc_g\"]"), "canonical list: %s", t);
	free(t);
	json_decref(c);
	sweep_release(&sw);

	static const char *const bad[][2] = {
		{"[\"hic15\", \"hic_99\"]", "metrics[1]"},
		{"[\"hic15\", \"hic15\"]", "metrics[1]"},
		{"[]", "metrics"},
		{"\"hic15\"", "metrics"},
		{"[3]", "metrics[0]"},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		json_object_set_new(j, "metrics", json_loads(bad[i][0], JSON_DECODE_ANY, NULL));
		err_clear(&e);
		int rc = sweep_from_json(j, 100, &sw, &e);
		CHECK(rc < 0 && e.status == ERR_BAD_INPUT && !strcmp(e.field, bad[i][1]),
		      "metrics %s: 400 naming %s (got %d, field '%s': %s)", bad[i][0],
		      bad[i][1], e.status, e.field, e.msg);
		sweep_release(&sw);
	}
	/* the default: no list, nothing skipped, no key in the canonical form */
	json_object_del(j, "metrics");
	sweep_from_json(j, 100, &sw, &e);
	c = sweep_canonical(&sw);
	CHECK(sw.metrics.n == 0 && sw.metrics_skip == 0 && !json_object_get(c, "metrics"),
	      "default: every metric, canonical form unchanged");
	json_decref(c);
	sweep_release(&sw);
	json_decref(j);
}

int main(void)
{
	every_model();
	every_model_lean();
	load_case("{\"model\": \"eidv\", \"speed_kmh\": 50, \"load_case\": {\"type\": "
		  "\"moving_barrier\", \"mass_kg\": 1400, \"speed_kmh\": 50, \"face\": \"mpdb\", "
		  "\"overlap\": 0.5}}", "eidv against an MPDB trolley");
	load_case("{\"model\": \"bl\", \"speed_kmh\": 56, \"load_case\": {\"type\": "
		  "\"vehicle\", \"speed_kmh\": 56, \"partner\": {\"model\": \"bl\", "
		  "\"vehicle_mass_kg\": 2400}}}", "bl head-on against a 2400 kg bl");
	metric_list();
	TEST_MAIN_END();
}
