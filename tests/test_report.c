/*
 * The report renderer (report/report.h, api/report.h): a page is drawn
 * from the run itself, so two runs of one scenario -- also a copy of it,
 * its kamal vehicle copied as bytes -- give the same bytes; the other
 * masses are plotted in the model's mass order; the page names the id
 * and prints the metrics; every colour of its plots comes from the one
 * palette table.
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
				     p->grid, p->on_bar, p->no_share};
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
	solver_free(s);
	TEST_MAIN_END();
}
