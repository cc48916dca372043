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

/* A test to rate the run against (SPEC 13), as `crashpulse correlate
 * TEST RESULT` rates it (signal/rate.h): all borrowed. */
struct sig_test;
struct report_rating {
	const char *test;        /* the test as the page names it */
	struct sig_test *ref;    /* the reference test, read (a signal's
				  * values may be rescaled) */
	int ref_signal;          /* 1: ref is a two-column signal */
	const char *sel;         /* the reference channel; NULL: found */
	const char *field;       /* what errors call sel ("--channel") */
	int cfc;                 /* both filtered with it; 0: none */
};
/* The page of sc's run r with its rating against rt->ref; NULL with e
 * when the run cannot be rated (no such channel, no common time). */
char *report_page_rated(const struct scenario *sc, const struct sim *r,
			const struct report_rating *rt, size_t *len, struct err *e);

#endif
