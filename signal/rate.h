/*
 * rate.h - one channel of a test rated against a reference test's
 * channel by ISO/TS 18571 (iso18571.h; SPEC 13): the channels chosen,
 * brought to one unit, filtered and put on the common grid.  Shared by
 * `crashpulse correlate`, `crashpulse report --test` and the daemon's
 * GET .../report.html?test=ID, so all three rate the same way.
 *
 * The reference channel: the selector sel, else the test's vehicle
 * channel (select_vehicle), else its only one.  The evaluated channel:
 * the one of the same code, else (a vehicle acceleration or a signal)
 * the evaluated side's vehicle channel, else its only one.  A side may be
 * a signal (a two-column CSV, csvtest.h): without a unit it is in the
 * other side's.  Both are compared in SI over the time they share (time
 * zero: impact), each filtered by class cfc when not 0.
 */
#ifndef CRASHPULSE_RATE_H
#define CRASHPULSE_RATE_H

#include "iso18571.h"
#include "sig.h"

struct sig_rating {
	struct iso18571 r;  /* shift_s in seconds */
	char ref_code[32], eval_code[32], unit[32];
	double t0_s;        /* the common grid: n samples ISO18571_DT_S apart */
	int n;
	double *grid;       /* malloc'd: the reference's n samples, then the
			     * evaluated's, in SI (unit), filtered */
};

/* Rate t[1] against the reference t[0] (signal[k]: side k is a signal),
 * the channel chosen by sel (NULL: found as above; errors name it field,
 * e.g. "--channel"), filtered by class cfc (0: none), into out (free
 * out->grid).  A signal's values may be rescaled in place.  0, or -1 with
 * e (e->field is field when no channel could be chosen). */
int sig_rate_tests(struct sig_test t[2], const int signal[2], const char *sel,
		   const char *field, int cfc, struct sig_rating *out, struct err *e);

#endif
