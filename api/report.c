/*
 * This file contains the JSON edge's part of the report (report.h): the
 * id, the version and the canonical scenario's documents, compact, in the
 * order of their names; the page itself is report/report.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "report.h"
#include "test_json.h"
#include "../signal/rate.h"
#include "../signal/units.h"

enum { MAX_TEXTS = 16 };

static int cmp_text(const void *a, const void *b)
{
	return strcmp(((const struct report_text *)a)->name,
		      ((const struct report_text *)b)->name);
}

char *report_page(const struct scenario *sc, const struct sim *r, size_t *len)
{
	return report_page_corr(sc, r, NULL, len);
}

char *report_page_corr(const struct scenario *sc, const struct sim *r,
		       const struct report_correlation *corr, size_t *len)
{
	struct report_text texts[MAX_TEXTS];
	json_t *canon = scenario_canonical(sc);
	char id[65];
	const char *k;
	json_t *v;
	int n = 0;

	scenario_id(sc, id);
	/* the members that are neither numbers nor the design or parameter
	 * tables, as sent */
	json_object_foreach(canon, k, v) {
		if ((!json_is_object(v) && !json_is_array(v)) || !strcmp(k, "design") ||
		    !strcmp(k, "params") || n == MAX_TEXTS)
			continue;
		texts[n].name = k;
		texts[n].text = json_dump_exact(v, JSON_COMPACT);
		n++;
	}
	qsort(texts, (size_t)n, sizeof(texts[0]), cmp_text);
	struct report_in in = {.sc = sc, .r = r, .id = id, .version = CRASHPULSE_VERSION,
			       .texts = texts, .n_texts = n, .corr = corr};
	char *html = report_html(&in, len);
	for (int i = 0; i < n; i++)
		free((char *)texts[i].text);
	json_decref(canon);
	return html;
}

/* How the rating's signals are drawn: an acceleration in g, and a
 * reference whose largest excursion is negative (a vehicle's X
 * acceleration) with its sign reversed, as a deceleration. */
static void plot_units(const struct sig_rating *cr, struct report_correlation *c,
		       char *ylabel, size_t size)
{
	int g = !strcmp(cr->unit, "m/s^2");
	double cmax = 0, peak = 0;

	for (int i = 0; i < cr->n; i++)
		if (fabs(cr->grid[i]) > cmax)
			cmax = fabs(cr->grid[i]), peak = cr->grid[i];
	c->to_plot = (peak < 0 ? -1 : 1) / (g ? UNITS_G : 1);
	if (g)
		snprintf(ylabel, size, "%s (g)", peak < 0 ? "deceleration" : "acceleration");
	else
		snprintf(ylabel, size, "%s", cr->unit);
	c->ylabel = ylabel;
}

/* The run sc, r as a test (the result with its pulse: no second run),
 * rated against rt's test into cr.  0, or -1 with e. */
static int rate_run(const struct scenario *sc, const struct sim *r,
		    const struct report_rating *rt, struct sig_rating *cr, struct err *e)
{
	struct sig_test t[2];
	int signal[2] = {rt->ref_signal, 0}, rc = -1;
	struct scenario s = *sc;
	json_t *doc;

	s.pulse = 1;
	doc = result_encode(&s, r);
	t[0] = *rt->ref;
	sig_test_init(&t[1]);
	if (test_from_result(doc, &t[1], e) == 0)
		rc = sig_rate_tests(t, signal, rt->sel, rt->field, rt->cfc, cr, e);
	json_decref(doc);
	sig_test_release(&t[1]);
	return rc;
}

char *report_page_rated(const struct scenario *sc, const struct sim *r,
			const struct report_rating *rt, size_t *len, struct err *e)
{
	struct sig_rating cr;
	char ylabel[64];

	if (rate_run(sc, r, rt, &cr, e))
		return NULL;
	struct report_correlation corr = {
		.test = rt->test, .ref_channel = cr.ref_code, .eval_channel = cr.eval_code,
		.cfc = rt->cfc, .corridor = cr.r.corridor, .phase = cr.r.phase,
		.magnitude = cr.r.magnitude, .slope = cr.r.slope, .overall = cr.r.overall,
		.shift_s = cr.r.shift_s, .grade = cr.r.grade, .t0_s = cr.t0_s,
		.dt_s = ISO18571_DT_S, .n = cr.n, .ref = cr.grid, .eval = cr.grid + cr.n};
	plot_units(&cr, &corr, ylabel, sizeof ylabel);
	char *html = report_page_corr(sc, r, &corr, len);
	free(cr.grid);
	return html;
}
