/*
 * select.h - channel selectors and the automatic choice of a test's
 * vehicle and head channels.
 *
 * An ISO-MME code has 16 characters: test object (1), seat position (2),
 * main location (3-6: VEHC, HEAD, SEAT, SILL ...), fine locations (7-12),
 * physical dimension (13-14: AC acceleration, VE velocity, DS
 * displacement, FO force), direction (15: X, Y, Z, R) and filter class
 * (16).  A selector is 16 characters where '?' matches any one; letters
 * match either case.
 */
#ifndef CRASHPULSE_SELECT_H
#define CRASHPULSE_SELECT_H

#include "sig.h"

/* Whether sel is a valid selector: 0, or -1 with e (ERR_BAD_INPUT) naming
 * what (e.g. "--vehicle"). */
int select_check(const char *sel, const char *what, struct err *e);
/* The direction of a code (character 15): X, Y, Z, R ..., NHTSA's
 * numeric 1, 2, 3 read as X, Y, Z. */
char select_direction(const char *code);
/* Whether code matches selector sel (directions compared as
 * select_direction reads them). */
int select_match(const char *sel, const char *code);

/* The one channel of t matching sel: its index, or -1 with e when sel is
 * invalid, matches nothing or more than one channel. */
int select_one(const struct sig_test *t, const char *sel, const char *what,
	       struct err *e);

/* The vehicle channel found automatically: dimension AC, direction X,
 * main location the first of VEHC, SEAT, SILL, BPIL, TUNL, FLOR, SECM
 * (seat cross member), CRME (cross member) that has one (test object 1
 * preferred); -1 when none. */
int select_vehicle(const struct sig_test *t);

/* The head triaxial set into idx[0..2] (X, Y, Z).  With sel NULL: the
 * first HEAD..AC X channel whose Y and Z siblings (same code but the
 * direction) exist; returns 1 when there is none.  With sel: the
 * channels sel matches must be exactly one X, one Y and one Z (-1 with e
 * otherwise).  0 when found. */
int select_head(const struct sig_test *t, const char *sel, int idx[3],
		struct err *e);

#endif
