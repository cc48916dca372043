/*
 * test_encode.h - a measured test (signal/sig.h) as JSON: the analysis of
 * SPEC 9 (`crashpulse analyze`, GET /api/v1/tests/{id}).
 */
#ifndef CRASHPULSE_TEST_ENCODE_H
#define CRASHPULSE_TEST_ENCODE_H

#include <jansson.h>
#include "../signal/sig.h"

struct test_analyze_opts {
	const char *vehicle;   /* channel selector, NULL: found automatically */
	const char *head;      /* selector of the triaxial set, NULL: found */
	double speed_kmh;      /* impact speed, NAN: from the test's header */
	/* how errors name the vehicle selector and the speed (NULL: the
	 * CLI's "--vehicle", "--speed-kmh") */
	const char *vehicle_what, *speed_what;
};

/* {"test": header, "channels": [...], "vehicle": {...}|null, "head":
 * {...}|null}; new reference, or NULL with e set (a selector that matches
 * nothing, no impact speed, figures that cannot be made). */
json_t *test_analyze_json(const struct sig_test *t, const struct test_analyze_opts *o,
			  struct err *e);
/* The header lines as an object (repeated keys joined by newlines). */
json_t *test_header_json(const struct sig_header *h);
/* [{"code", "name", "unit", "dt_s", "t0_s", "samples"}]. */
json_t *test_channels_json(const struct sig_test *t);

/* The test an upload holds: a tar or zip of an ISO-MME folder, else CSV;
 * *format "isomme" / "csv".  0, or -1 with e. */
int test_read_upload(const char *data, size_t len, const char **format,
		     struct sig_test *t, struct err *e);
/* A test named by reference: a stored test's id (64 hex digits, looked up
 * in the daemon's store), else a path (folder, .mme or .csv).  0 / -1. */
int test_load(const char *ref, struct sig_test *t, struct err *e);

/* A simulated result (with its pulse) as a test of five channels:
 * 10VEHC000000ACXP / VEXP / DSXP (vehicle acceleration m/s**2, velocity
 * m/s, displacement m) and 11CHST0000H3ACXP / DSXP (occupant), with the
 * impact velocity in the header, so `analyze` and ISO-MME tools read it.
 * t must be initialised.  0, or -1 with e (no pulse in the result). */
int test_from_result(json_t *result, struct sig_test *t, struct err *e);

/* The channel of test t a target names: selector sel, or NULL: the
 * vehicle channel found as analyze finds it.  Its index, or -1 with e
 * set naming field. */
int test_vehicle_channel(const struct sig_test *t, const char *sel,
			 const char *field, struct err *e);

/* Channel c's values filtered with class cfc (0: as recorded), in a new
 * array of c->n (caller frees); NULL with e set. */
double *test_channel_filtered(const struct sig_channel *c, int cfc,
			      struct err *e);

/* The vehicle pulse of a test (ref as test_load; channel a selector, or
 * NULL: found as analyze finds it) from time zero, filtered with class
 * cfc (0: none), as max points t_s[], decel_g[] evenly spread over it;
 * name gets the test's name.  0, or -1 with e. */
int test_pulse_points(const char *ref, const char *channel, int cfc, int max,
		      double *t_s, double *decel_g, int *n, char *name, size_t name_len,
		      struct err *e);

#endif
