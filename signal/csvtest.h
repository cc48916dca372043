/*
 * csvtest.h - a measured test as CSV (SPEC 9): a header row, then one row
 * per sample time.  The first column is the time in s (any header name),
 * each other column one channel named CODE or CODE[unit], CODE a
 * 16-character ISO-MME code.  Cells are separated by commas and may be
 * quoted; lines end in LF or CRLF; the text may be UTF-8 or ISO-8859-1.
 * crashpulse's own pulse.csv (header t_s, vehicle_decel_g, ...) is read
 * too: vehicle_decel_g, vehicle_v_ms, vehicle_x_m and occupant_decel_g as
 * 10VEHC000000ACXP / VEXP / DSXP and 11CHST0000H3ACXP (decelerations
 * turned into ISO accelerations), the impact velocity from the first
 * vehicle_v_ms; its other columns are not read.
 * The time axis must increase and be uniform (every time within 5 % of a
 * sampling interval of t0 + i dt, dt = (t_last - t0) / (n - 1)).
 */
#ifndef CRASHPULSE_CSVTEST_H
#define CRASHPULSE_CSVTEST_H

#include <stddef.h>
#include "sig.h"

/* Read the CSV file path into t (initialised; its name becomes the file's
 * base name).  0, or -1 with e (ERR_BAD_INPUT naming the line and column,
 * ERR_TOO_LARGE past the bounds of sig.h); t is empty on failure. */
int csvtest_read(const char *path, struct sig_test *t, struct err *e);

/* Parse CSV text buf[0..len) into t; shown names it in messages.  As
 * csvtest_read. */
int csvtest_parse(const char *buf, size_t len, const char *shown,
		  struct sig_test *t, struct err *e);

/* A two-column signal "time_s,value" (the value column any name, with
 * an optional [unit]): one channel of code CSVTEST_SIGNAL_CODE whose name
 * is the column's.  As csvtest_parse otherwise. */
#define CSVTEST_SIGNAL_CODE "SIGNAL0000000000"
int csvtest_parse_signal(const char *buf, size_t len, const char *shown,
			 struct sig_test *t, struct err *e);

#endif
