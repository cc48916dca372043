/*
 * report.h - one simulation run as a printable, self-contained HTML
 * page: inputs, canonical id and versions, plots of the pulses as inline
 * SVG, metrics with units from the one metric table, warnings and the
 * energy account.  No external asset and no script, so the page can be
 * mailed, archived or printed to PDF as it is.  The renderer is fed the
 * run itself (the scenario, struct sim: the trace, struct metrics, the
 * validity checks), never a result document; api/report.h adds what only
 * the JSON edge can print (the id, the canonical inputs) and is what
 * `crashpulse report` and GET /api/v1/simulations/{id}/report.html call.
 */
#ifndef CRASHPULSE_REPORT_REPORT_H
#define CRASHPULSE_REPORT_REPORT_H

#include <stddef.h>
#include "../study/sim.h"

/* The Content-Security-Policy the page needs: its inline <style>, no
 * script, nothing loaded from anywhere. */
#define REPORT_CSP "default-src 'none'; style-src 'unsafe-inline'; " \
	"img-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"

/* The colours of the page's plots, in one table (to be the web's palette
 * too, web/). */
struct report_palette {
	const char *series[8];   /* the pulses: vehicle, occupant, then the
				  * other masses; the energy shares in turn */
	const char *deformation; /* structural deformation */
	const char *excursion;   /* occupant excursion */
	const char *partner;     /* a load case's partner (web ROLE.partner) */
	const char *kinetic;     /* the share still kinetic at the end */
	const char *axis;        /* the zero line */
	const char *grid;        /* the other grid lines */
	const char *on_bar;      /* a share's figure on its bar */
	const char *no_share;    /* the swatch of an element that took nothing */
	const char *measured;    /* a measured test beside a run */
	const char *corridor;    /* ISO/TS 18571's corridors around it */
};
extern const struct report_palette report_palette;

/* A canonical input that is neither a number nor a parameter table (the
 * target corridor, a vehicle file, the solver): its name and its compact
 * canonical text, shown as sent. */
struct report_text {
	const char *name, *text;
};

/* The run rated against a measured test by ISO/TS 18571 (SPEC 13): the
 * rating (signal/iso18571.h's figures) and both signals on its common
 * grid (n samples from t0_s every dt_s; the reference C is the test's),
 * drawn as value * to_plot under ylabel; all borrowed. */
struct report_correlation {
	const char *test;                /* the test as named */
	const char *ref_channel, *eval_channel, *ylabel;
	int cfc;                         /* 0: unfiltered */
	double corridor, phase, magnitude, slope, overall, shift_s;
	const char *grade;
	double t0_s, dt_s, to_plot;
	int n;
	const double *ref, *eval;
};

/* What a page shows: all borrowed. */
struct report_in {
	const struct scenario *sc;       /* the scenario that ran */
	const struct sim *r;             /* its run */
	const char *id;                  /* its canonical id */
	const char *version;             /* the crashpulse version */
	const struct report_text *texts; /* sorted by name */
	int n_texts;
	const struct report_correlation *corr; /* NULL: no test to rate against */
};

/* v for reading by its unit (the metric and parameter tables' units),
 * the web views' rules (web/ui.js fmtUnit): about 3 significant digits
 * with the integer part whole (HIC 1234, 28.4 g, 12.3 %; 4 for N and
 * N/m), metres to the mm, km/h and kg to 0.1, J in kJ and s in ms; a unit
 * without a rule in 6 significant digits; "–" when not finite.  Writes
 * into b (n bytes, 32 are enough) and returns the unit the text is in. */
const char *report_fmt_unit(char *b, size_t n, double v, const char *unit);

/* The page of in, malloc'd and NUL-terminated; *len (if not NULL) gets
 * its length. */
char *report_html(const struct report_in *in, size_t *len);

#endif
