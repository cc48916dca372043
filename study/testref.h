/*
 * testref.h - a measured test named by reference, and what targets take
 * from it: the vehicle channel, filtered, resampled (a ΔErr target pulse
 * of a scenario, a calibration target's pulse or figure).  Plain C over
 * signal/'s structs.
 *
 * Parsing never opens anything: a reference ("target": {"test": REF})
 * is resolved by the test source its caller supplies -- the daemon's
 * reads a stored test's id through the study store (testref_store_source;
 * a path is refused without being looked at), the CLI's reads a path
 * (cli/io.c).  No source: every reference is refused.
 */
#ifndef CRASHPULSE_TESTREF_H
#define CRASHPULSE_TESTREF_H

#include <stddef.h>
#include "store.h"
#include "../signal/sig.h"

struct test_source {
	/* 0 if ref has a form this source resolves, else -1 with e (a message
	 * that names no file and says nothing of one; the caller adds the
	 * field).  Does no I/O.  NULL: every form. */
	int (*check)(void *ud, const char *ref, struct err *e);
	/* The test ref names into t (initialised): 0, or -1 with e. */
	int (*load)(void *ud, const char *ref, struct sig_test *t, struct err *e);
	void *ud;
};

/* 1 if s is a stored test's id: 64 lowercase hex digits. */
int testref_is_id(const char *s);

/* The source over a store: ids only, looked up with s->test_get (s is
 * borrowed for the life of the source). */
struct test_source testref_store_source(const struct study_store *s);

/* src->check of ref; src NULL: refused ("no test source here"). */
int testref_check(const struct test_source *src, const char *ref, struct err *e);
/* testref_check, then src->load. */
int testref_load(const struct test_source *src, const char *ref, struct sig_test *t,
		 struct err *e);

/* The test an upload holds: a tar or zip of an ISO-MME folder, else CSV;
 * *format "isomme" / "csv".  0, or -1 with e. */
int test_read_upload(const char *data, size_t len, const char **format,
		     struct sig_test *t, struct err *e);

/* The channel of test t a target names: selector sel, or NULL: the
 * vehicle channel found as analyze finds it.  Its index, or -1 with e
 * set naming field. */
int testref_vehicle_channel(const struct sig_test *t, const char *sel,
			    const char *field, struct err *e);

/* Channel c's values filtered with class cfc (0: as recorded), in a new
 * array of c->n (caller frees); NULL with e set. */
double *testref_channel_filtered(const struct sig_channel *c, int cfc, struct err *e);

/* The vehicle pulse of test t (channel a selector, or NULL: found as
 * analyze finds it, errors naming "target.channel") from time zero,
 * filtered with class cfc (0: none), as max points t_s[], decel_g[]
 * evenly spread over it (linear between samples); name gets the test's
 * name, else ref.  0, or -1 with e. */
int testref_pulse_points(const struct sig_test *t, const char *ref, const char *channel,
			 int cfc, int max, double *t_s, double *decel_g, int *n, char *name,
			 size_t name_len, struct err *e);

/* Channel c from time zero, filtered with class cfc, as at most max rows
 * t_s[], decel_g[] (every k-th sample, k the smallest step that fits);
 * *n rows.  0, or -1 with e. */
int testref_pulse_rows(const struct sig_channel *c, int cfc, int max, double *t_s,
		       double *decel_g, int *n, struct err *e);

#endif
