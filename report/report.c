/*
 * This file contains the HTML report of one run (report.h): a page built
 * from the run's structs, with its plots drawn here as inline SVG
 * polylines so it needs no script and no external asset, and print rules
 * (A4, no section split over a page) in its inline style.  The inputs
 * are printed with 6 significant digits, so a mass of 1199.9999999999998
 * reads 1200; the figures (metrics, energies, the heading) by their unit
 * as the web views print them (report_fmt_unit: about 3 significant
 * digits, metres to the mm, km/h to 0.1, energy in kJ, times in ms,
 * fractions in %), each metric's exact value in its cell's data-value;
 * every value exactly is in the result JSON the page names by its id.  Named things (parameters, design factors,
 * elements) are listed in the order of their names, as the result
 * document lists them; a value the result document cannot hold (not
 * finite) is shown as "–".
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "report.h"
#include "pulse.h"
#include "../common/strbuf.h"

static const char report_css[] =
	"body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;color:#0f172a;"
	"margin:24px auto;max-width:760px;padding:0 16px}"
	"h1{font-size:22px;margin:0 0 4px}h2{font-size:16px;margin:22px 0 8px;"
	"border-bottom:1px solid #cbd5e1;padding-bottom:3px}"
	".sub{color:#475569;font-size:12px}.mono{font-family:ui-monospace,monospace;"
	"font-size:11px;word-break:break-all}"
	"table{border-collapse:collapse;width:100%;font-size:12.5px}"
	"th,td{text-align:left;padding:3px 6px;border-bottom:1px solid #e2e8f0;vertical-align:top}"
	"td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}"
	".params{columns:3;column-gap:18px;font-size:11.5px}.params div{break-inside:avoid;"
	"display:flex;justify-content:space-between;border-bottom:1px dotted #e2e8f0}"
	".badge{display:inline-block;padding:1px 8px;border-radius:9px;font-weight:600;font-size:12px}"
	".ok{background:#dcfce7;color:#166534}.bad{background:#fee2e2;color:#991b1b}"
	".warn{background:#fef3c7;color:#92400e}"
	"li.invalid{color:#991b1b;font-weight:600}"
	"svg{display:block;width:100%;height:auto}svg.sw{display:inline;width:10px;height:10px}svg text{font-size:11px;fill:#334155}"
	"section{break-inside:avoid;page-break-inside:avoid}"
	"pre{white-space:pre-wrap;word-break:break-all;font-size:10.5px;background:#f8fafc;"
	"padding:6px;margin:0}"
	"@page{size:A4;margin:14mm}"
	"@media print{body{margin:0;max-width:none;font-size:11.5px}h2{break-after:avoid}"
	".plots{break-before:page}}";

#define PAL (&report_palette)
#define N_COLOURS (sizeof report_palette.series / sizeof report_palette.series[0])

static void esc(struct strbuf *sb, const char *s)
{
	for (; s && *s; s++) {
		switch (*s) {
		case '<': strbuf_addstr(sb, "&lt;"); break;
		case '>': strbuf_addstr(sb, "&gt;"); break;
		case '&': strbuf_addstr(sb, "&amp;"); break;
		case '"': strbuf_addstr(sb, "&quot;"); break;
		default: strbuf_addch(sb, *s);
		}
	}
}

/* A number for reading: 6 significant digits, "–" when absent. */
static void num(struct strbuf *sb, double v)
{
	if (!isfinite(v))
		strbuf_addstr(sb, "\xe2\x80\x93");
	else
		strbuf_addf(sb, "%.6g", v == 0 ? 0.0 : v);
}

/* Numbers for reading by unit, the web views' rules (web/ui.js fmtUnit):
 * sig significant digits with the integer part whole, or dec decimals
 * (a value below that resolution in 2 significant digits); scale and
 * shown convert J to kJ and s to ms. */
static const struct unit_rule {
	const char *unit;
	int sig, dec;
	double scale;
	const char *shown;
} unit_rules[] = {
	{"g", 3, 0, 1, "g"}, {"1", 3, 0, 1, ""}, {"%", 3, 0, 1, "%"},
	{"m", 0, 3, 1, "m"}, {"mm", 0, 1, 1, "mm"}, {"km/h", 0, 1, 1, "km/h"},
	{"kg", 0, 1, 1, "kg"}, {"s", 0, 1, 1e3, "ms"}, {"ms", 0, 1, 1, "ms"},
	{"J", 3, 0, 1e-3, "kJ"}, {"kJ", 3, 0, 1, "kJ"}, {"N", 4, 0, 1, "N"},
	{"kN", 3, 0, 1, "kN"}, {"N/m", 4, 0, 1, "N/m"}, {"N*s/m", 4, 0, 1, "N*s/m"},
};

/* "1.50" -> "1.5", "2.000" -> "2", "-0" -> "0" (as JavaScript's
 * Number(x.toFixed(d)) prints) */
static void strip_zeros(char *b)
{
	if (strchr(b, '.')) {
		char *e = b + strlen(b);
		while (e[-1] == '0')
			*--e = 0;
		if (e[-1] == '.')
			e[-1] = 0;
	}
	if (!strcmp(b, "-0"))
		strcpy(b, "0");
}

/* v with d decimals, a tie rounded away from zero (as JavaScript's
 * toFixed does; printf rounds it to even), trailing zeros dropped */
static void fixed_text(char *b, size_t n, double v, int d)
{
	double p = pow(10, d), y = v * p;

	snprintf(b, n, "%.*f", d, fabs(y) < 1e15 ? round(y) / p : v);
	strip_zeros(b);
}

/* sig significant digits, the integer part whole; exponent form (as
 * JavaScript writes it, trailing zeros dropped: 5e+7, 1.23e-4) from 1e6
 * and below 1e-3 */
static void sig_text(char *b, size_t n, double v, int sig)
{
	double a = fabs(v);

	if (a >= 1e6 || a < 1e-3) {
		char m[40];
		snprintf(m, sizeof m, "%.*e", sig - 1, v);
		char *e = strchr(m, 'e');
		int x = atoi(e + 1);
		*e = 0;
		strip_zeros(m);
		snprintf(b, n, "%se%c%d", m, x < 0 ? '-' : '+', abs(x));
		return;
	}
	int d = sig - 1 - (int)floor(log10(a));
	fixed_text(b, n, v, d > 0 ? d : 0);
}

const char *report_fmt_unit(char *b, size_t n, double v, const char *unit)
{
	const struct unit_rule *r = NULL;

	for (size_t i = 0; i < sizeof unit_rules / sizeof unit_rules[0] && unit; i++)
		if (!strcmp(unit_rules[i].unit, unit))
			r = &unit_rules[i];
	if (!isfinite(v)) {
		snprintf(b, n, "\xe2\x80\x93");
	} else if (!r) {
		snprintf(b, n, "%.6g", v == 0 ? 0.0 : v);
	} else if (v == 0) {
		snprintf(b, n, "0");
	} else if (r->sig) {
		sig_text(b, n, v * r->scale, r->sig);
	} else {
		fixed_text(b, n, v * r->scale, r->dec);
		if (!strcmp(b, "0"))
			sig_text(b, n, v * r->scale, 2);
	}
	return r ? r->shown : unit && strcmp(unit, "1") ? unit : "";
}

static const char *num_unit(struct strbuf *sb, double v, const char *unit)
{
	char b[64];
	const char *shown = report_fmt_unit(b, sizeof b, v, unit);

	strbuf_addstr(sb, b);
	return shown;
}

/* A metric for reading: a fraction (unit "1", a name ending in _risk or
 * _error) in %, as the web views read it (web/result.js fmtMetric). */
static const char *metric_text(struct strbuf *sb, const struct metric_def *d, double v)
{
	size_t l = strlen(d->name);
	int frac = !strcmp(d->unit, "1") &&
		   ((l > 5 && !strcmp(d->name + l - 5, "_risk")) ||
		    (l > 6 && !strcmp(d->name + l - 6, "_error")));

	return frac ? num_unit(sb, 100 * v, "%") : num_unit(sb, v, d->unit);
}

/* A value as the result document holds it: not finite is absent. */
static double fin(double v)
{
	return isfinite(v) ? v : NAN;
}

/* Names in the order of their names (the result document's order). */
struct named {
	const char *name;
	int i;
};

static int cmp_named(const void *a, const void *b)
{
	return strcmp(((const struct named *)a)->name, ((const struct named *)b)->name);
}

/* idx[n] of the n names name(i), sorted; malloc'd. */
static struct named *by_name(int n, const char *(*name)(const void *, int),
			     const void *ud)
{
	struct named *o = xmalloc(sizeof(*o) * (size_t)(n ? n : 1));
	for (int i = 0; i < n; i++)
		o[i] = (struct named){name(ud, i), i};
	qsort(o, (size_t)n, sizeof(*o), cmp_named);
	return o;
}

static const char *param_name(const void *m, int i)
{
	return ((const struct model *)m)->params[i].name;
}

static const char *design_name(const void *m, int i)
{
	return ((const struct model *)m)->design[i].name;
}

static const char *elem_name(const void *m, int i)
{
	return ((const struct model *)m)->elems[i].name;
}

static void row_num(struct strbuf *sb, const char *name, double v, const char *unit)
{
	strbuf_addstr(sb, "<tr><th>");
	esc(sb, name);
	strbuf_addstr(sb, "</th><td class=\"num\">");
	num(sb, v);
	strbuf_addstr(sb, "</td><td>");
	esc(sb, unit && strcmp(unit, "1") ? unit : "");
	strbuf_addstr(sb, "</td></tr>\n");
}

static void page_head(struct strbuf *sb, const struct report_in *in)
{
	strbuf_addstr(sb, "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
		      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
		      "<title>crashpulse report: ");
	esc(sb, in->sc->model->id);
	strbuf_addstr(sb, " at ");
	num_unit(sb, fin(in->sc->speed_kmh), "km/h");
	strbuf_addstr(sb, " km/h</title>\n<style>");
	strbuf_addstr(sb, report_css);
	strbuf_addstr(sb, "</style></head><body>\n");
}

static void section_summary(struct strbuf *sb, const struct report_in *in)
{
	const struct model *m = in->sc->model;

	strbuf_addstr(sb, "<header><h1>");
	esc(sb, m->id);
	strbuf_addstr(sb, " at ");
	num_unit(sb, fin(in->sc->speed_kmh), "km/h");
	strbuf_addstr(sb, " km/h, ");
	num_unit(sb, fin(in->sc->vehicle_mass_kg), "kg");
	strbuf_addstr(sb, " kg ");
	strbuf_addstr(sb, in->r->val.valid ? "<span class=\"badge ok\">valid</span>"
		      : "<span class=\"badge bad\">invalid</span>");
	strbuf_addstr(sb, "</h1>\n<div class=\"sub\">");
	esc(sb, m->title);
	strbuf_addstr(sb, "</div>\n<table><tr><th>result id</th><td class=\"mono\" id=\"result-id\">");
	esc(sb, in->id);
	strbuf_addstr(sb, "</td></tr><tr><th>crashpulse version</th><td>");
	esc(sb, in->version);
	strbuf_addstr(sb, "</td></tr><tr><th>model version</th><td>");
	esc(sb, m->version);
	strbuf_addstr(sb, "</td></tr></table></header>\n");
}

/* The parameters (after mass scaling, as the run used them) as name =
 * value lines in columns. */
static void number_grid(struct strbuf *sb, const struct model *m, const double *p)
{
	struct named *o = by_name(m->n_params, param_name, m);

	strbuf_addstr(sb, "<div class=\"params\">");
	for (int j = 0; j < m->n_params; j++) {
		const struct model_param *mp = &m->params[o[j].i];
		strbuf_addstr(sb, "<div><span>");
		esc(sb, mp->name);
		strbuf_addstr(sb, "</span><span>");
		num(sb, fin(p[o[j].i]));
		if (*mp->unit && strcmp(mp->unit, "1"))
			strbuf_addf(sb, " %s", mp->unit);
		strbuf_addstr(sb, "</span></div>");
	}
	strbuf_addstr(sb, "</div>\n");
	free(o);
}

static void section_inputs(struct strbuf *sb, const struct report_in *in)
{
	const struct scenario *sc = in->sc;
	const struct model *m = sc->model;
	struct named top[] = {
		{"speed_kmh", 0}, {"vehicle_mass_kg", 1}, {"end_time_s", 2},
		{"sample_rate_hz", 3},
	};
	const double topv[] = {sc->speed_kmh, sc->vehicle_mass_kg, sc->end_time_s,
			       sc->sample_rate_hz};
	struct model_inst *mi = xmalloc(sizeof(*mi));

	scenario_prepare(sc, mi);
	qsort(top, sizeof(top) / sizeof(top[0]), sizeof(top[0]), cmp_named);
	strbuf_addstr(sb, "<section id=\"inputs\"><h2>Inputs (canonical scenario)</h2>\n<table>");
	for (size_t j = 0; j < sizeof(top) / sizeof(top[0]); j++)
		row_num(sb, top[j].name, fin(topv[top[j].i]), "");
	strbuf_addstr(sb, "</table>\n");
	if (m->n_design) {
		struct named *o = by_name(m->n_design, design_name, m);
		strbuf_addstr(sb, "<h3 class=\"sub\">design factors</h3><table>");
		for (int j = 0; j < m->n_design; j++)
			row_num(sb, o[j].name, fin(sc->design[o[j].i]), "");
		strbuf_addstr(sb, "</table>\n");
		free(o);
	}
	if (m->n_params) {
		strbuf_addf(sb, "<h3 class=\"sub\">model parameters (%d, after mass scaling)</h3>",
			    m->n_params);
		number_grid(sb, m, mi->p);
	}
	for (int j = 0; j < in->n_texts; j++) {
		strbuf_addstr(sb, "<h3 class=\"sub\">");
		esc(sb, in->texts[j].name);
		strbuf_addstr(sb, "</h3><pre>");
		esc(sb, in->texts[j].text);
		strbuf_addstr(sb, "</pre>\n");
	}
	strbuf_addstr(sb, "</section>\n");
	free(mi);
}

static void section_warnings(struct strbuf *sb, const struct validity *v)
{
	strbuf_addstr(sb, "<section id=\"warnings\"><h2>Warnings</h2>\n");
	if (!v->n) {
		strbuf_addstr(sb, "<p>None: every validity check passed.</p></section>\n");
		return;
	}
	strbuf_addstr(sb, "<ul>");
	for (int i = 0; i < v->n; i++) {
		int invalid = v->items[i].kind == VALIDITY_INVALID;
		strbuf_addstr(sb, invalid ? "<li class=\"invalid\">" : "<li>");
		strbuf_addstr(sb, invalid ? "<span class=\"badge bad\">invalid</span> "
			      : "<span class=\"badge warn\">warning</span> ");
		strbuf_addstr(sb, "<code>");
		esc(sb, v->items[i].code);
		strbuf_addstr(sb, "</code>: ");
		esc(sb, v->items[i].message);
		strbuf_addstr(sb, "</li>\n");
	}
	strbuf_addstr(sb, "</ul></section>\n");
}

/* Every scalar of the metric table, in its order, with its label and
 * unit: the same list the API's catalogue and the web labels come from. */
static void section_metrics(struct strbuf *sb, const struct metrics *mx)
{
	strbuf_addstr(sb, "<section id=\"metrics\"><h2>Metrics</h2>\n<table>"
		      "<tr><th>metric</th><th>value</th><th>unit</th><th>name</th></tr>\n");
	for (const struct metric_def *d = metric_table; d->name; d++) {
		strbuf_addstr(sb, "<tr><td>");
		esc(sb, d->label);
		double v = fin(metric_value(mx, d));
		strbuf_addstr(sb, "</td><td class=\"num\"");
		/* the exact value beside the one for reading (17 digits read back) */
		if (isfinite(v))
			strbuf_addf(sb, " data-value=\"%.17g\"", v);
		strbuf_addch(sb, '>');
		const char *shown = metric_text(sb, d, v);
		strbuf_addstr(sb, "</td><td>");
		esc(sb, shown);
		strbuf_addstr(sb, "</td><td class=\"mono\">");
		esc(sb, d->name);
		strbuf_addstr(sb, "</td></tr>\n");
	}
	strbuf_addstr(sb, "</table></section>\n");
}

/* The shares of the initial kinetic energy as one stacked bar: each
 * element's absorbed energy (dissipated + stored) in turn, then the
 * kinetic energy left. */
static void energy_bar(struct strbuf *sb, const struct model *m, const struct metrics *mx,
		       const struct named *o, double e0, double kin)
{
	const double w = 680, hgt = 26;
	double x = 0;
	size_t c = 0;

	strbuf_addf(sb, "<svg id=\"energy-bar\" viewBox=\"0 0 %g %g\" role=\"img\" "
		    "aria-label=\"energy shares\">", w, hgt);
	for (int j = 0; j < m->n_elems; j++) {
		const struct elem_energy *en = &mx->elem[o[j].i];
		double share = (fin(en->dissipated_j) + fin(en->stored_j)) / e0;
		if (!(share > 0))
			continue;
		strbuf_addf(sb, "<rect x=\"%.2f\" y=\"0\" width=\"%.2f\" height=\"%g\" fill=\"%s\">"
			    "<title>", x, share * w, hgt, PAL->series[c++ % N_COLOURS]);
		esc(sb, o[j].name);
		strbuf_addf(sb, " %.1f %%</title></rect>", 100 * share);
		if (share > 0.06)
			strbuf_addf(sb, "<text x=\"%.2f\" y=\"17\" fill=\"%s\">%.0f%%</text>",
				    x + 4, PAL->on_bar, 100 * share);
		x += share * w;
	}
	if (kin > 0)
		strbuf_addf(sb, "<rect x=\"%.2f\" y=\"0\" width=\"%.2f\" height=\"%g\" fill=\"%s\">"
			    "<title>kinetic at end</title></rect>", x, kin / e0 * w, hgt,
			    PAL->kinetic);
	strbuf_addstr(sb, "</svg>\n");
}

static void section_energy(struct strbuf *sb, const struct model *m, const struct metrics *mx)
{
	double e0 = fin(mx->energy_initial_j), kin = fin(mx->energy_kinetic_end_j);
	size_t c = 0;

	strbuf_addstr(sb, "<section id=\"energy\"><h2>Energy account</h2>\n");
	if (!(e0 > 0)) {
		strbuf_addstr(sb, "<p>No energy account in this result.</p></section>\n");
		return;
	}
	struct named *o = by_name(m->n_elems, elem_name, m);
	energy_bar(sb, m, mx, o, e0, kin);
	strbuf_addstr(sb, "<table><tr><th>element</th><th>dissipated kJ</th><th>stored kJ</th>"
		      "<th>share %</th></tr>\n");
	for (int j = 0; j < m->n_elems; j++) {
		const struct model_elem *el = &m->elems[o[j].i];
		double d = fin(mx->elem[o[j].i].dissipated_j), s = fin(mx->elem[o[j].i].stored_j);
		strbuf_addf(sb, "<tr><td><svg class=\"sw\" viewBox=\"0 0 10 10\">"
			    "<rect width=\"10\" height=\"10\" fill=\"%s\"/>"
			    "</svg> ", d + s > 0 ? PAL->series[c++ % N_COLOURS] : PAL->no_share);
		esc(sb, el->name);
		if (el->doc && *el->doc) {
			strbuf_addstr(sb, " <span class=\"sub\">");
			esc(sb, el->doc);
			strbuf_addstr(sb, "</span>");
		}
		strbuf_addstr(sb, "</td><td class=\"num\">");
		num_unit(sb, d, "J");
		strbuf_addstr(sb, "</td><td class=\"num\">");
		num_unit(sb, s, "J");
		strbuf_addf(sb, "</td><td class=\"num\">%.2f</td></tr>\n", 100 * (d + s) / e0);
	}
	free(o);
	strbuf_addstr(sb, "<tr><td>kinetic at end</td><td></td><td class=\"num\">");
	num_unit(sb, kin, "J");
	strbuf_addf(sb, "</td><td class=\"num\">%.2f</td></tr>\n<tr><th>initial kinetic</th>"
		    "<td></td><td class=\"num\">", 100 * kin / e0);
	num_unit(sb, e0, "J");
	strbuf_addstr(sb, "</td><td class=\"num\">100</td></tr></table>\n<p class=\"sub\">"
		      "Energy balance error ");
	num_unit(sb, 100 * fin(mx->energy_balance_error), "%");
	strbuf_addstr(sb, " % of the initial kinetic energy.</p></section>\n");
}

/* One curve: n values, as published (pulse_value). */
struct plot_series {
	const char *name;
	const double *v;
	const char *colour;
	int dashed;
};

/* The frame of a plot in SVG units and its data ranges. */
struct plot {
	double w, h, l, r, t, b;      /* size and margins */
	double x0, x1, y0, y1;        /* data ranges (x in ms) */
	double xstep, ystep;
	int clipped;                  /* the y range is a robust one: values
				       * beyond it are drawn at its edge */
	double peak;                  /* then the largest |value| */
};

static double px(const struct plot *p, double x)
{
	return p->l + (x - p->x0) / (p->x1 - p->x0) * (p->w - p->l - p->r);
}

static double py(const struct plot *p, double y)
{
	if (p->clipped)
		y = fmin(fmax(y, p->y0), p->y1);
	return p->h - p->b - (y - p->y0) / (p->y1 - p->y0) * (p->h - p->t - p->b);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* A spike (an add-on bumper's impact: 2,400 g beside 30) would flatten
 * every other curve of the plot: the range [lo, hi] of the values is
 * narrowed to their 1st to 99th percentiles widened by a quarter of their
 * span when the values reach beyond twice that span.  1 when narrowed. */
static int robust_range(const struct plot_series *s, int ns, int n, double *lo, double *hi)
{
	double *v = xmalloc(sizeof(double) * (size_t)(n * ns > 0 ? n * ns : 1));
	int m = 0, clip = 0;

	for (int k = 0; k < ns; k++)
		for (int i = 0; i < n; i++)
			if (isfinite(s[k].v[i]))
				v[m++] = s[k].v[i];
	if (m >= 100) {
		qsort(v, (size_t)m, sizeof *v, cmp_double);
		double qlo = fmin(0, v[m / 100]), qhi = fmax(0, v[m - 1 - m / 100]);
		double span = qhi - qlo;
		if (span > 0 && (v[m - 1] > qhi + 2 * span || v[0] < qlo - 2 * span)) {
			*lo = v[0] < qlo - 2 * span ? qlo - span / 4 : *lo;
			*hi = v[m - 1] > qhi + 2 * span ? qhi + span / 4 : *hi;
			clip = 1;
		}
	}
	free(v);
	return clip;
}

/* A round tick step (1, 2 or 5 x 10^k) giving about n intervals. */
static double nice_step(double range, int n)
{
	double raw = range / n, p = pow(10, floor(log10(raw))), f = raw / p;
	return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

static void plot_ranges(struct plot *p, const double *t, int n,
			const struct plot_series *s, int ns, int robust)
{
	double lo = 0, hi = 0;
	for (int k = 0; k < ns; k++)
		for (int i = 0; i < n; i++) {
			double v = s[k].v[i];
			if (isfinite(v)) {
				lo = fmin(lo, v);
				hi = fmax(hi, v);
			}
		}
	p->peak = fmax(fabs(lo), fabs(hi));
	p->clipped = robust && robust_range(s, ns, n, &lo, &hi);
	if (!(hi > lo))
		hi = lo + 1;
	p->x0 = 0;
	p->x1 = n ? 1000 * t[n - 1] : 1;
	if (!(p->x1 > 0))
		p->x1 = 1;
	p->xstep = nice_step(p->x1, 8);
	p->ystep = nice_step(hi - lo, 5);
	p->y0 = floor(lo / p->ystep) * p->ystep;
	p->y1 = ceil(hi / p->ystep) * p->ystep;
}

static void plot_axes(struct strbuf *sb, const struct plot *p, const char *ylabel)
{
	for (double y = p->y0; y <= p->y1 + p->ystep * 1e-6; y += p->ystep) {
		strbuf_addf(sb, "<line x1=\"%g\" x2=\"%g\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\"/>"
			    "<text x=\"%g\" y=\"%.1f\" text-anchor=\"end\">%g</text>",
			    p->l, p->w - p->r, py(p, y), py(p, y),
			    fabs(y) < p->ystep * 1e-6 ? PAL->axis : PAL->grid,
			    p->l - 4, py(p, y) + 4, fabs(y) < p->ystep * 1e-6 ? 0 : y);
	}
	for (double x = p->x0; x <= p->x1 + p->xstep * 1e-6; x += p->xstep)
		strbuf_addf(sb, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%g\" y2=\"%g\" stroke=\"%s\"/>"
			    "<text x=\"%.1f\" y=\"%g\" text-anchor=\"middle\">%g</text>",
			    px(p, x), px(p, x), p->t, p->h - p->b, PAL->grid, px(p, x),
			    p->h - p->b + 14, x);
	strbuf_addf(sb, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">time (ms)</text>",
		    (p->l + p->w - p->r) / 2, p->h - 4);
	strbuf_addf(sb, "<text transform=\"translate(12 %g) rotate(-90)\" text-anchor=\"middle\">",
		    (p->t + p->h - p->b) / 2);
	esc(sb, ylabel);
	strbuf_addstr(sb, "</text>");
}

/* One curve; with many samples, each run of k samples is drawn by its
 * lowest and highest point, in time order, so peaks survive. */
static void plot_line(struct strbuf *sb, const struct plot *p, const double *t, int n,
		      const struct plot_series *s)
{
	int k = n / 1200 + 1;

	strbuf_addf(sb, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.4\"%s points=\"",
		    s->colour, s->dashed ? " stroke-dasharray=\"5 3\"" : "");
	for (int i = 0; i < n; i += k) {
		int lo = i, hi = i;
		for (int j = i; j < i + k && j < n; j++) {
			if (s->v[j] < s->v[lo])
				lo = j;
			if (s->v[j] > s->v[hi])
				hi = j;
		}
		int a = lo < hi ? lo : hi, b = lo < hi ? hi : lo;
		for (int j = a; ; j = b) {
			double x = 1000 * t[j], y = s->v[j];
			if (isfinite(y))
				strbuf_addf(sb, "%.1f,%.1f ", px(p, x), py(p, y));
			if (j == b)
				break;
		}
	}
	strbuf_addstr(sb, "\"/>");
}

/* A window of time [t1, t2] s shaded on a plot, named. */
struct plot_window {
	double t1_s, t2_s;
	const char *label, *colour;
};

static void svg_plot(struct strbuf *sb, const char *id, const char *ylabel,
		     const double *t, int n, const struct plot_series *s, int ns,
		     const struct plot_window *win, int robust)
{
	struct plot p = {.w = 680, .h = 250, .l = 52, .r = 12, .t = 10, .b = 34};
	plot_ranges(&p, t, n, s, ns, robust);
	strbuf_addf(sb, "<svg id=\"%s\" viewBox=\"0 0 %g %g\" role=\"img\" aria-label=\"",
		    id, p.w, p.h);
	esc(sb, ylabel);
	strbuf_addstr(sb, " over time\">");
	if (win && isfinite(win->t1_s) && isfinite(win->t2_s) && win->t2_s > win->t1_s) {
		double x1 = px(&p, 1000 * win->t1_s), x2 = px(&p, 1000 * win->t2_s);
		strbuf_addf(sb, "<rect class=\"window\" x=\"%.1f\" y=\"%g\" width=\"%.1f\" "
			    "height=\"%g\" fill=\"%s\" fill-opacity=\"0.14\"/><text x=\"%.1f\" "
			    "y=\"%g\" fill=\"%s\">", x1, p.t, x2 - x1, p.h - p.t - p.b,
			    win->colour, x2 + 3, p.t + 12, win->colour);
		esc(sb, win->label);
		strbuf_addstr(sb, "</text>");
	}
	plot_axes(sb, &p, ylabel);
	for (int k = 0; k < ns; k++)
		plot_line(sb, &p, t, n, &s[k]);
	for (int k = 0; k < ns; k++) {
		double y = p.t + 10 + 14 * k, x = p.w - p.r - 170;
		strbuf_addf(sb, "<line x1=\"%g\" x2=\"%g\" y1=\"%g\" y2=\"%g\" stroke=\"%s\" "
			    "stroke-width=\"2\"%s/><text x=\"%g\" y=\"%g\">", x, x + 22, y, y,
			    s[k].colour, s[k].dashed ? " stroke-dasharray=\"5 3\"" : "", x + 27, y + 4);
		esc(sb, s[k].name);
		strbuf_addstr(sb, "</text>");
	}
	strbuf_addstr(sb, "</svg>\n");
	if (p.clipped) {
		strbuf_addf(sb, "<p class=\"sub clipped\" id=\"%s-clipped\">Axis clipped to ", id);
		num(sb, p.y0);
		strbuf_addstr(sb, " to ");
		num(sb, p.y1);
		strbuf_addstr(sb, " so the other curves stay readable: the peak of ");
		num(sb, p.peak);
		strbuf_addstr(sb, " is off the scale (drawn at its edge).</p>\n");
	}
}

#define MAX_SERIES 12

/* The values of column name of r as published, malloc'd (n of them), or
 * NULL when r has no such column. */
static double *column_values(const struct pulse_column *c, int nc, const char *name, int n)
{
	for (int k = 0; k < nc; k++) {
		if (strcmp(c[k].name, name))
			continue;
		double *v = xmalloc(sizeof(double) * (size_t)(n ? n : 1));
		for (int i = 0; i < n; i++)
			v[i] = pulse_value(&c[k], i);
		return v;
	}
	return NULL;
}

/* Deceleration of vehicle and occupant; the other masses' (an add-on
 * bumper's impact spike, a kamal engine, cross-member) on a plot of
 * their own, so their scale does not flatten the occupant's; deformation
 * and occupant excursion. */
static void section_plots(struct strbuf *sb, const struct model *m, const struct sim *r)
{
	struct pulse_column c[PULSE_MAX_COLS];
	struct plot_series s[MAX_SERIES];
	char names[MAX_SERIES][64];
	double *own[MAX_SERIES] = {NULL};
	int nc = pulse_columns(r, c, PULSE_MAX_COLS), n = r->tr.n, ns = 0;
	double *t = column_values(c, nc, "t_s", n);
	double *veh = column_values(c, nc, "vehicle_decel_g", n);
	double *occ = column_values(c, nc, "occupant_decel_g", n);
	double *def = column_values(c, nc, "deformation_m", n);
	double *exc = column_values(c, nc, "occupant_excursion_m", n);

	strbuf_addstr(sb, "<section class=\"plots\" id=\"plots\"><h2>Pulses</h2>\n");
	if (!t || !n || !veh || !occ || !def || !exc) {
		strbuf_addstr(sb, "<p>No pulse in this result.</p></section>\n");
		goto out;
	}
	s[0] = (struct plot_series){"vehicle", veh, PAL->series[0], 0};
	s[1] = (struct plot_series){"occupant", occ, PAL->series[1], 1};
	char hl[64];
	snprintf(hl, sizeof hl, "HIC15 window (HIC15 %.4g)", r->mx.hic15.value);
	const struct plot_window hw = {r->mx.hic15.t1_s, r->mx.hic15.t2_s, hl, PAL->series[1]};
	svg_plot(sb, "plot-decel", "deceleration (g)", t, n, s, 2, &hw, 0);
	/* the end stops reached, by the model's flag names */
	strbuf_addstr(sb, "<p class=\"sub\" id=\"stops\">");
	int nst = 0;
	for (int f = 0; f < m->n_flags; f++)
		if (r->mx.stops_reached & (1u << f)) {
			strbuf_addstr(sb, nst++ ? ", " : "End stops reached: ");
			esc(sb, m->flag_names[f]);
		}
	strbuf_addstr(sb, nst ? ".</p>\n" : "No end stop reached.</p>\n");
	for (int k = 0; k < nc; k++) {
		const char *cn = c[k].name;
		size_t l = strlen(cn);
		if (ns < MAX_SERIES && l > 8 && !strcmp(cn + l - 8, "_decel_g") &&
		    strcmp(cn, "vehicle_decel_g") && strcmp(cn, "occupant_decel_g")) {
			/* the mass's name: "cross_member_decel_g" is "cross_member" */
			snprintf(names[ns], sizeof names[ns], "%.*s", (int)(l - 8), cn);
			own[ns] = column_values(c, nc, cn, n);
			s[ns] = (struct plot_series){names[ns], own[ns],
				PAL->series[(ns + 2) % N_COLOURS], 0};
			ns++;
		}
	}
	if (ns)
		svg_plot(sb, "plot-decel-masses", "other masses' deceleration (g)", t, n, s, ns,
			 NULL, 1);
	s[0] = (struct plot_series){"structural deformation", def, PAL->deformation, 0};
	s[1] = (struct plot_series){"occupant excursion", exc, PAL->excursion, 1};
	svg_plot(sb, "plot-deform", "displacement (m)", t, n, s, 2, NULL, 0);
	strbuf_addstr(sb, "</section>\n");
out:
	for (int k = 0; k < ns; k++)
		free(own[k]);
	free(t);
	free(veh);
	free(occ);
	free(def);
	free(exc);
}

/* ---- the correlation with a test (SPEC 13) ---- */

/* The band c +- d over the plot (every k-th sample, as plot_line). */
static void plot_band(struct strbuf *sb, const struct plot *p, const double *t,
		      const double *c, int n, double d, const char *cls, double opacity)
{
	int k = n / 1200 + 1, last = n - 1;

	strbuf_addf(sb, "<polygon class=\"%s\" fill=\"%s\" fill-opacity=\"%g\" stroke=\"none\" "
		    "points=\"", cls, PAL->corridor, opacity);
	for (int i = 0; i < n; i += k)
		strbuf_addf(sb, "%.1f,%.1f ", px(p, 1000 * t[i]), py(p, c[i] + d));
	strbuf_addf(sb, "%.1f,%.1f ", px(p, 1000 * t[last]), py(p, c[last] + d));
	strbuf_addf(sb, "%.1f,%.1f ", px(p, 1000 * t[last]), py(p, c[last] - d));
	for (int i = (last / k) * k; i >= 0; i -= k)
		strbuf_addf(sb, "%.1f,%.1f ", px(p, 1000 * t[i]), py(p, c[i] - d));
	strbuf_addstr(sb, "\"/>");
}

static void corr_scores(struct strbuf *sb, const struct report_correlation *c)
{
	const char *name[] = {"corridor", "phase", "magnitude", "slope", "overall"};
	const double v[] = {c->corridor, c->phase, c->magnitude, c->slope, c->overall};
	const char *what[] = {"0.4", "0.2", "0.2", "0.2", ""};

	strbuf_addstr(sb, "<table id=\"iso18571\"><tr><th>score</th><th class=\"num\">value</th>"
		      "<th class=\"num\">weight</th></tr>\n");
	for (int k = 0; k < 5; k++) {
		strbuf_addf(sb, "<tr data-score=\"%s\" data-value=\"%.17g\"><td>%s</td>"
			    "<td class=\"num\">%.4f</td><td class=\"num\">%s</td></tr>\n",
			    name[k], v[k], name[k], v[k], what[k]);
	}
	strbuf_addf(sb, "<tr data-score=\"grade\"><th>grade</th><th class=\"num\">%s</th>"
		    "<th></th></tr></table>\n", c->grade);
}

/* The ISO/TS 18571 rating of the run against a test: the scores, and
 * the test's curve with its inner and outer corridors (C +- 0.05 and
 * +- 0.5 max|C|) under the run's. */
static void section_correlation(struct strbuf *sb, const struct report_correlation *c)
{
	struct plot p = {.w = 680, .h = 250, .l = 52, .r = 12, .t = 10, .b = 34};
	int n = c->n;
	double *t = xmalloc(sizeof(double) * 5 * (size_t)n), *cr = t + n, *ev = cr + n;
	double *hi = ev + n, *lo = hi + n, cmax = 0;

	for (int i = 0; i < n; i++) {
		cmax = fmax(cmax, fabs(c->ref[i]));
		t[i] = c->t0_s + i * c->dt_s;
		cr[i] = c->to_plot * c->ref[i];
		ev[i] = c->to_plot * c->eval[i];
	}
	double di = 0.05 * cmax * fabs(c->to_plot), dd = 0.5 * cmax * fabs(c->to_plot);
	for (int i = 0; i < n; i++)
		hi[i] = cr[i] + dd, lo[i] = cr[i] - dd;
	strbuf_addstr(sb, "<section id=\"correlation\"><h2>Correlation with the test "
		      "(ISO/TS 18571)</h2>\n<p class=\"sub\">");
	esc(sb, c->test);
	strbuf_addstr(sb, ": ");
	esc(sb, c->ref_channel);
	strbuf_addstr(sb, " (reference) against the run's ");
	esc(sb, c->eval_channel);
	if (c->cfc)
		strbuf_addf(sb, ", both CFC %d", c->cfc);
	strbuf_addf(sb, "; %d samples at 10 kHz, phase shift %.4g ms. Overall R = 0.4 corridor + "
		    "0.2 (phase + magnitude + slope).</p>\n", n, 1000 * c->shift_s);
	corr_scores(sb, c);
	struct plot_series s[4] = {{"", hi, "", 0}, {"", lo, "", 0},
				   {"test", cr, PAL->measured, 1}, {"run", ev, PAL->series[0], 0}};
	plot_ranges(&p, t, n, s, 4, 0);
	if (t[0] < 0)
		p.x0 = floor(1000 * t[0] / p.xstep) * p.xstep;
	strbuf_addf(sb, "<svg id=\"plot-corridor\" viewBox=\"0 0 %g %g\" role=\"img\" "
		    "aria-label=\"the run within the test's ISO/TS 18571 corridors\" data-inner=\"%.17g\" "
		    "data-outer=\"%.17g\">", p.w, p.h, di, dd);
	plot_band(sb, &p, t, cr, n, dd, "outer", 0.14);
	plot_band(sb, &p, t, cr, n, di, "inner", 0.32);
	plot_axes(sb, &p, c->ylabel);
	plot_line(sb, &p, t, n, &s[2]);
	plot_line(sb, &p, t, n, &s[3]);
	strbuf_addf(sb, "</svg>\n<p class=\"sub\">Shaded: the inner corridor (test ± ");
	num(sb, di);
	strbuf_addstr(sb, ", a point scores 1) and the outer (test ± ");
	num(sb, dd);
	strbuf_addstr(sb, ", beyond it 0); dashed: the test, solid: the run.</p></section>\n");
	free(t);
}

/* ---- a load case's part (SPEC 12): the partner, the collision figures
 * and both vehicles' pulses; nothing for the rigid wall ---- */

static const char *const partner_kinds[] = {"rigid wall", "moving barrier",
					    "deformable barrier", "vehicle"};

/* "vehicle bl, 2400 kg, at 56 km/h toward the vehicle; face: a curve of 4
 * points, 30 kg" */
static void partner_line(struct strbuf *sb, const struct scenario_load_case *lc)
{
	const struct collision_spec *sp = &lc->spec;

	strbuf_addstr(sb, "<p id=\"partner\">Partner: ");
	esc(sb, partner_kinds[sp->type]);
	if (sp->type == COLLISION_VEHICLE) {
		strbuf_addstr(sb, " <b>");
		esc(sb, lc->partner.model->id);
		strbuf_addstr(sb, "</b>, ");
		num(sb, fin(lc->partner.vehicle_mass_kg));
		strbuf_addstr(sb, " kg");
	}
	if (sp->type == COLLISION_MOVING_BARRIER) {
		strbuf_addstr(sb, ", trolley ");
		num(sb, fin(sp->trolley_mass_kg));
		strbuf_addstr(sb, " kg");
	}
	if (sp->type == COLLISION_VEHICLE || sp->type == COLLISION_MOVING_BARRIER) {
		strbuf_addstr(sb, ", at ");
		num(sb, fin(sp->partner_speed_kmh));
		strbuf_addstr(sb, " km/h toward the vehicle");
	}
	if (sp->face.n) {
		strbuf_addf(sb, "; a crushable face of %d points, ", sp->face.n);
		num(sb, fin(sp->face.mass_kg));
		strbuf_addstr(sb, " kg, unloading ");
		num(sb, fin(sp->face.unload_k));
		strbuf_addstr(sb, " N/m");
	}
	strbuf_addstr(sb, ". Overlap ");
	num(sb, fin(lc->overlap));
	strbuf_addstr(sb, ": a 1-D engagement along one axis, no yaw (an overlap engages "
		      "that share of each chain model's structure and add-ons).</p>\n");
}

static void pair_row(struct strbuf *sb, const char *key, const char *name,
		     const double v[2], double scale, const char *unit)
{
	strbuf_addf(sb, "<tr data-key=\"%s\"><th>", key);
	esc(sb, name);
	strbuf_addstr(sb, "</th><td class=\"num\">");
	num(sb, fin(v[0] * scale));
	strbuf_addstr(sb, "</td><td class=\"num\">");
	num(sb, fin(v[1] * scale));
	strbuf_addstr(sb, "</td><td>");
	esc(sb, unit);
	strbuf_addstr(sb, "</td></tr>\n");
}

/* The partner vehicle's metrics beside the vehicle's, in the metric
 * table's order. */
static void partner_metrics(struct strbuf *sb, const struct sim *r)
{
	strbuf_addstr(sb, "<h3 class=\"sub\">metrics of both vehicles</h3>\n"
		      "<table id=\"partner-metrics\"><tr><th>metric</th><th>vehicle</th>"
		      "<th>partner</th><th>unit</th></tr>\n");
	for (const struct metric_def *d = metric_table; d->name; d++) {
		if (!d->named)
			continue;
		strbuf_addstr(sb, "<tr><td>");
		esc(sb, d->label);
		strbuf_addstr(sb, "</td><td class=\"num\">");
		num(sb, fin(metric_value(&r->mx, d)));
		strbuf_addstr(sb, "</td><td class=\"num\">");
		num(sb, fin(metric_value(&r->coll->pmx, d)));
		strbuf_addstr(sb, "</td><td>");
		esc(sb, strcmp(d->unit, "1") ? d->unit : "");
		strbuf_addstr(sb, "</td></tr>\n");
	}
	strbuf_addstr(sb, "</table>\n");
}

/* The collision figures: closing speed, each vehicle's delta-v, final
 * velocity, absorbed energy (the face counts to the partner) and EES,
 * the restitution; the partner vehicle's metrics. */
static void section_collision(struct strbuf *sb, const struct report_in *in)
{
	const struct sim *r = in->r;
	const struct collision_summary *s = &r->coll->sum;

	strbuf_addstr(sb, "<section id=\"collision\"><h2>Collision</h2>\n");
	partner_line(sb, &in->sc->load_case);
	strbuf_addstr(sb, "<table id=\"collision-table\"><tr><th></th><th>vehicle</th>"
		      "<th>partner</th><th>unit</th></tr>\n<tr data-key=\"closing_speed_kmh\">"
		      "<th>closing speed</th><td class=\"num\" colspan=\"2\">");
	num(sb, fin(s->closing_speed_kmh));
	strbuf_addstr(sb, "</td><td>km/h</td></tr>\n");
	pair_row(sb, "delta_v_kmh", "delta-v", s->delta_v_kmh, 1, "km/h");
	pair_row(sb, "final_velocity_kmh", "final velocity (along the vehicle's travel)",
		 s->final_velocity_kmh, 1, "km/h");
	pair_row(sb, "energy_absorbed_j", "energy absorbed (the face counts to the partner)",
		 s->energy_absorbed_j, 1e-3, "kJ");
	pair_row(sb, "ees_kmh", "energy equivalent speed (EES)", s->ees_kmh, 1, "km/h");
	strbuf_addstr(sb, "<tr data-key=\"restitution\"><th>restitution</th>"
		      "<td class=\"num\" colspan=\"2\">");
	num(sb, fin(s->restitution));
	strbuf_addstr(sb, "</td><td></td></tr>\n</table>\n");
	if (in->sc->load_case.spec.type == COLLISION_VEHICLE)
		partner_metrics(sb, r);
	strbuf_addstr(sb, "</section>\n");
}

/* Both vehicles on one time axis: the vehicle's, its occupant's and the
 * partner's deceleration (the partner along its own travel), and their
 * velocities along the vehicle's travel (the fixed wall's is 0, left
 * out). */
static void section_collision_plots(struct strbuf *sb, const struct sim *r)
{
	const struct trace *ct = &r->coll->ctr;
	int n = ct->n, moving = r->coll->c.spec.type != COLLISION_DEFORMABLE_BARRIER;
	double *v[PULSE_COLLISION_COLS];
	struct plot_series s[3];

	if (n < 1 || r->tr.n != n)
		return;
	for (int k = 0; k < PULSE_COLLISION_COLS; k++) {
		v[k] = xmalloc(sizeof(double) * (size_t)n);
		for (int i = 0; i < n; i++)
			v[k][i] = pulse_round7(pulse_collision_value(r, k, i));
	}
	double *veh = xmalloc(sizeof(double) * (size_t)n), *occ = xmalloc(sizeof(double) * (size_t)n);
	for (int i = 0; i < n; i++) {
		veh[i] = pulse_round7(-r->tr.a[i * r->tr.n_masses] / G_ACCEL);
		occ[i] = pulse_round7(-r->tr.a[i * r->tr.n_masses + 1] / G_ACCEL);
	}
	strbuf_addstr(sb, "<section id=\"collision-plots\"><h2>Both vehicles</h2>\n");
	s[0] = (struct plot_series){"vehicle", veh, PAL->series[0], 0};
	s[1] = (struct plot_series){"occupant", occ, PAL->series[1], 1};
	s[2] = (struct plot_series){"partner", v[2], PAL->partner, 1};
	svg_plot(sb, "plot-decel-both", "deceleration (g)", ct->t, n, s, 2 + moving, NULL, 0);
	s[0].v = v[0];
	s[1].v = v[1];
	s[2].v = v[3];
	svg_plot(sb, "plot-velocity", "velocity (km/h)", ct->t, n, s, 2 + moving, NULL, 0);
	strbuf_addstr(sb, "<p class=\"sub\">Velocities along the vehicle's direction of travel: "
		      "a partner driving toward it is negative.</p></section>\n");
	for (int k = 0; k < PULSE_COLLISION_COLS; k++)
		free(v[k]);
	free(veh);
	free(occ);
}

char *report_html(const struct report_in *in, size_t *len)
{
	struct strbuf sb = STRBUF_INIT;
	const struct sim *r = in->r;

	strbuf_init(&sb, 64 << 10);
	page_head(&sb, in);
	section_summary(&sb, in);
	section_warnings(&sb, &r->val);
	section_metrics(&sb, &r->mx);
	section_energy(&sb, in->sc->model, &r->mx);
	if (r->coll)
		section_collision(&sb, in);
	section_plots(&sb, in->sc->model, r);
	if (in->corr && in->corr->n >= 2)
		section_correlation(&sb, in->corr);
	if (r->coll)
		section_collision_plots(&sb, r);
	section_inputs(&sb, in);
	strbuf_addstr(&sb, "<footer class=\"sub\"><p>crashpulse report; the result JSON is "
		      "GET /api/v1/simulations/");
	esc(&sb, in->id);
	strbuf_addstr(&sb, "</p></footer>\n</body></html>\n");
	return strbuf_detach(&sb, len);
}
