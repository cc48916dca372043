/*
 * test_json.h - a measured test (signal/sig.h) as JSON: the analysis of
 * SPEC 9 (`crashpulse analyze`, GET /api/v1/tests/{id}), and a simulated
 * result read back as a test (`crashpulse export --isomme`).  Reading a
 * test by reference, and what targets take from it, is study/testref.h's.
 */
#ifndef CRASHPULSE_TEST_JSON_H
#define CRASHPULSE_TEST_JSON_H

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

/* Time before impact an exported test starts at: 50 ms, beyond the J211
 * start-up padding of CFC 60 (5 periods of 124.6 Hz, 40 ms), so a filter
 * sees the pulse begin from rest as a real test's pre-trigger shows it
 * (500 samples at the default 10 kHz). */
#define TEST_EXPORT_PRE_S 0.05

/* A simulated result (with its pulse) as a test of five channels:
 * 10VEHC000000ACXP / VEXP / DSXP (vehicle acceleration m/s**2, velocity
 * m/s, displacement m) and 11CHST0000H3ACXP / DSXP (occupant), with the
 * impact velocity in the header, so `analyze` and ISO-MME tools read it.
 * The channels start TEST_EXPORT_PRE_S before impact (each mass moving on
 * at its first speed); the test is named after the result's id.
 * t must be initialised.  0, or -1 with e (no pulse in the result). */
int test_from_result(json_t *result, struct sig_test *t, struct err *e);

#endif
