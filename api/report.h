/*
 * report.h - the HTML report of a run (report/report.h renders it) with
 * what only the JSON edge can give it: the canonical id, the version and
 * the canonical inputs that are documents (the target, a vehicle file,
 * the solver) printed as the result's scenario prints them.  Shared by
 * GET /api/v1/simulations/{id}/report.html and `crashpulse report`.
 */
#ifndef CRASHPULSE_REPORT_H
#define CRASHPULSE_REPORT_H

#include <stddef.h>
#include "scenario.h"
#include "../report/report.h"

/* The page of sc's run r (both borrowed), malloc'd and NUL-terminated;
 * *len (if not NULL) gets its length. */
char *report_page(const struct scenario *sc, const struct sim *r, size_t *len);
/* The same with the run's ISO/TS 18571 rating against a test (corr,
 * borrowed; NULL: none) in a section of its own. */
char *report_page_corr(const struct scenario *sc, const struct sim *r,
		       const struct report_correlation *corr, size_t *len);

#endif
