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
};
extern const struct report_palette report_palette;

/* A canonical input that is neither a number nor a parameter table (the
 * target corridor, a vehicle file, the solver): its name and its compact
 * canonical text, shown as sent. */
struct report_text {
	const char *name, *text;
};

/* What a page shows: all borrowed. */
struct report_in {
	const struct scenario *sc;       /* the scenario that ran */
	const struct sim *r;             /* its run */
	const char *id;                  /* its canonical id */
	const char *version;             /* the crashpulse version */
	const struct report_text *texts; /* sorted by name */
	int n_texts;
};

/* The page of in, malloc'd and NUL-terminated; *len (if not NULL) gets
 * its length. */
char *report_html(const struct report_in *in, size_t *len);

#endif
