/*
 * The report renderer (report/report.h, api/report.h): a page is drawn
 * from the run itself, so two runs of one scenario -- also a copy of it,
 * its kamal vehicle copied as bytes -- give the same bytes; the other
 * masses are plotted in the model's mass order; the page names the id
 * and prints the metrics; every colour of its plots comes from the one
 * palette table.  A load case's page (SPEC 12) prints the run's own
 * collision figures and the partner's metrics, and plots both vehicles
 * on one time axis; the rigid wall's page has none of it.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "test_sim.h"
#include "../api/report.h"
#include "../api/kamal_data.h"

static char *page_of(const struct scenario *sc, struct solver *s, size_t *len)
{
	struct sim r;
	struct err e;
	char *html = NULL;

	sim_init(&r);
	if (sim_run(sc, s, &r, &e) == 0)
		html = report_page(sc, &r, len);
	else
		CHECK(0, "runs: %s", e.msg);
	sim_release(&r);
	return html;
}

/* 1 if every stroke="#..." and fill="#..." of html is a palette colour
 * (or the page's fixed swatch white). */
static int colours_from_palette(const char *html)
{
	const struct report_palette *p = &report_palette;
	const char *const named[] = {p->deformation, p->excursion, p->kinetic, p->axis,
				     p->grid, p->on_bar, p->no_share, p->partner};
	static const char *const attrs[] = {"stroke=\"#", "fill=\"#"};

	for (int a = 0; a < 2; a++) {
		for (const char *c = strstr(html, attrs[a]); c; c = strstr(c + 1, attrs[a])) {
			const char *hex = strchr(c, '#');
			size_t n = strcspn(hex, "\"");
			int ok = 0;
			for (size_t k = 0; k < sizeof(p->series) / sizeof(p->series[0]); k++)
				ok |= strlen(p->series[k]) == n && !strncmp(hex, p->series[k], n);
			for (size_t k = 0; k < sizeof(named) / sizeof(named[0]); k++)
				ok |= strlen(named[k]) == n && !strncmp(hex, named[k], n);
			if (!ok) {
				fprintf(stderr, "colour not in the palette: %.*s\n", (int)n, hex);
				return 0;
			}
		}
	}
	return 1;
}

/* report_fmt_unit against hand-worked answers: the rules of web/ui.js
 * fmtUnit (tests/web/browser.mjs checks the same table in Chromium). */
static void fmt_unit_known(void)
{
	static const struct { double v; const char *unit, *text, *shown; } k[] = {
		{28.437, "g", "28.4", "g"}, {2437.2, "g", "2437", "g"}, {0.5329, "g", "0.533", "g"},
		{563.27, "1", "563", ""}, {1234.56, "1", "1235", ""}, {87.65, "1", "87.7", ""},
		{0.54321, "m", "0.543", "m"}, {0.066, "m", "0.066", "m"}, {0.06599999999999999, "m", "0.066", "m"},
		{0.0004, "m", "4e-4", "m"}, {56.25, "km/h", "56.3", "km/h"}, {-3.04, "km/h", "-3", "km/h"},
		{1199.9999999999998, "kg", "1200", "kg"}, {0.05234, "s", "52.3", "ms"},
		{181481.5, "J", "181", "kJ"}, {12.345, "%", "12.3", "%"}, {130000, "N/m", "130000", "N/m"},
		{5e7, "N/m", "5e+7", "N/m"}, {0, "g", "0", "g"}, {-0.0, "m", "0", "m"},
		{9.996, "g", "10", "g"}, {-56.25, "km/h", "-56.3", "km/h"}, {0.0123456, "1", "0.0123", ""},
		{1234567, "1", "1.23e+6", ""}, {1.5, "N*s^2/m^2", "1.5", "N*s^2/m^2"},
	};
	char b[32];

	for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
		const char *shown = report_fmt_unit(b, sizeof b, k[i].v, k[i].unit);
		CHECK(!strcmp(b, k[i].text) && !strcmp(shown, k[i].shown), "%.17g %s reads '%s' %s, want '%s' %s",
		      k[i].v, k[i].unit, b, shown, k[i].text, k[i].shown);
	}
	report_fmt_unit(b, sizeof b, NAN, "g");
	CHECK(!strcmp(b, "\xe2\x80\x93"), "NaN reads a dash, not '%s'", b);
}

/* ">x<" of the page's number format (6 significant digits) found after
 * the row data-key="key" of the collision table, at its column col (0
 * vehicle, 1 partner). */
static int row_prints(const char *html, const char *key, int col, double x)
{
	char k[64], want[64];
	snprintf(k, sizeof k, "data-key=\"%s\"", key);
	snprintf(want, sizeof want, ">%.6g<", x);
	const char *row = strstr(html, k), *end = row ? strstr(row, "</tr>") : NULL;
	const char *cell = row ? strstr(row, "<td") : NULL;
	for (int c = 0; cell && c < col; c++)
		cell = strstr(cell + 1, "<td");
	return cell && end && cell < end && !strncmp(strchr(cell, '>'), want, strlen(want));
}

/* The number of <polyline>s of the plot id (its curves). */
static int curves_of(const char *html, const char *id)
{
	char k[64];
	snprintf(k, sizeof k, "<svg id=\"%s\"", id);
	const char *p = strstr(html, k), *end = p ? strstr(p, "</svg>") : NULL;
	int n = 0;
	for (const char *c = p ? strstr(p, "<polyline") : NULL; c && c < end; c = strstr(c + 1, "<polyline"))
		n++;
	return n;
}

/* A load case's page: eidv head-on against a 2400 kg bl at 56/56 km/h,
 * and the ODB (a fixed wall behind a face: no partner velocity). */
static void test_load_case(struct solver *s)
{
	struct scenario a, w;
	struct sim r, rw;
	size_t len = 0;

	sim_init(&r);
	sim_init(&rw);
	if (run_scenario("{\"model\": \"eidv\", \"speed_kmh\": 56, \"load_case\": {\"type\": "
			 "\"vehicle\", \"speed_kmh\": 56, \"partner\": {\"model\": \"bl\", "
			 "\"vehicle_mass_kg\": 2400}}}", &a, s, &r) == 0) {
		char *pa = page_of(&a, s, &len);
		const struct collision_summary *cs = &r.coll->sum;
		CHECK(pa && strstr(pa, "<section id=\"collision\">") && strstr(pa, "no yaw"),
		      "a collision section with the 1-D note");
		/* known answer: the closing speed is the sum of the two speeds */
		CHECK(pa && row_prints(pa, "closing_speed_kmh", 0, 112), "closing speed 112 km/h");
		for (int k = 0; k < 2; k++) {
			CHECK(pa && row_prints(pa, "delta_v_kmh", k, cs->delta_v_kmh[k]) &&
			      row_prints(pa, "final_velocity_kmh", k, cs->final_velocity_kmh[k]) &&
			      row_prints(pa, "energy_absorbed_j", k, cs->energy_absorbed_j[k] * 1e-3) &&
			      row_prints(pa, "ees_kmh", k, cs->ees_kmh[k]),
			      "side %d: the run's delta-v %g, final velocity, energy, EES", k,
			      cs->delta_v_kmh[k]);
		}
		CHECK(pa && row_prints(pa, "restitution", 0, cs->restitution), "restitution %g",
		      cs->restitution);
		char want[64];
		snprintf(want, sizeof want, ">%.6g<", r.coll->pmx.hic15.value);
		const char *pm = pa ? strstr(pa, "id=\"partner-metrics\"") : NULL;
		CHECK(pm && strstr(pm, want), "the partner's HIC15 %s among its metrics", want);
		CHECK(pa && curves_of(pa, "plot-decel-both") == 3 && curves_of(pa, "plot-velocity") == 3,
		      "both vehicles' decelerations and velocities: vehicle, occupant, partner (%d, %d)",
		      pa ? curves_of(pa, "plot-decel-both") : -1, pa ? curves_of(pa, "plot-velocity") : -1);
		CHECK(pa && colours_from_palette(pa), "every colour of a load case's page is the palette's");
		free(pa);
	}
	scenario_release(&a);
	sim_release(&r);
	sim_init(&r);
	if (run_scenario("{\"model\": \"eidv\", \"speed_kmh\": 64, \"load_case\": {\"type\": "
			 "\"deformable_barrier\", \"face\": \"odb\", \"overlap\": 0.4}}", &a, s, &r) == 0) {
		char *pa = page_of(&a, s, &len);
		CHECK(pa && strstr(pa, "Overlap 0.4:") && !strstr(pa, "id=\"partner-metrics\""),
		      "the ODB: its overlap, no partner metrics (a barrier has none)");
		CHECK(pa && curves_of(pa, "plot-velocity") == 2, "the fixed wall's velocity is left out (%d curves)",
		      pa ? curves_of(pa, "plot-velocity") : -1);
		free(pa);
	}
	scenario_release(&a);
	if (run_scenario("{\"model\": \"eidv\", \"speed_kmh\": 56}", &w, s, &rw) == 0) {
		char *pw = page_of(&w, s, &len);
		CHECK(pw && !strstr(pw, "id=\"collision\"") && !strstr(pw, "plot-velocity"),
		      "the rigid wall's page has no collision part");
		free(pw);
	}
	scenario_release(&w);
	sim_release(&r);
	sim_release(&rw);
}

int main(void)
{
	struct solver *s = solver_new();
	struct scenario a, b;
	struct sim r;
	struct err e;
	size_t la = 0, lb = 0, lc = 0;
	char id[65], want[96];

	fmt_unit_known();
	sim_init(&r);
	scenario_init(&b);
	if (run_scenario("{\"model\": \"kamal_eidv\", \"speed_kmh\": 56}", &a, s, &r) == 0) {
		json_t *def = kamal_vehicle_default();
		CHECK(kamal_vehicle_from_json(def, &a, &e) == 0, "the default vehicle: %s", e.msg);
		json_decref(def);
		char *pa = page_of(&a, s, &la), *pb = page_of(&a, s, &lb), *pc = NULL;
		CHECK(pa && pb && la == lb && memcmp(pa, pb, la) == 0 && strlen(pa) == la,
		      "two runs of one scenario give the same page (%zu, %zu bytes)", la, lb);
		CHECK(scenario_copy(&b, &a, &e) == 0, "copy: %s", e.msg);
		pc = page_of(&b, s, &lc);
		CHECK(pc && lc == la && memcmp(pa, pc, la) == 0,
		      "a copy of the scenario (vehicle as bytes) gives the same page");
		scenario_id(&a, id);
		CHECK(pa && strstr(pa, id), "the page names the id");
		/* the peak for reading (3 significant digits) beside its exact value */
		char txt[32];
		report_fmt_unit(txt, sizeof txt, r.mx.peak_vehicle_decel_g, "g");
		snprintf(want, sizeof(want), " data-value=\"%.17g\">%s<", r.mx.peak_vehicle_decel_g, txt);
		CHECK(pa && strstr(pa, want), "the page prints the peak %s", want);
		const char *pm = pa ? strstr(pa, "id=\"plot-decel-masses\"") : NULL;
		const char *en = pm ? strstr(pm, ">engine<") : NULL;
		const char *cm = pm ? strstr(pm, ">cross_member<") : NULL;
		const char *bu = pm ? strstr(pm, ">bumper<") : NULL;
		CHECK(en && cm && bu && en < cm && cm < bu,
		      "the other masses in the model's order (engine, cross_member, bumper)");
		CHECK(pa && strstr(pa, "<h3 class=\"sub\">vehicle</h3><pre>{&quot;dynamic_load_factor"),
		      "the vehicle file among the inputs, compact canonical JSON");
		CHECK(pa && colours_from_palette(pa), "every plot colour is the palette's");
		free(pa);
		free(pb);
		free(pc);
	}
	scenario_release(&a);
	scenario_release(&b);
	sim_release(&r);
	test_load_case(s);
	solver_free(s);
	TEST_MAIN_END();
}
