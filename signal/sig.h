/*
 * sig.h - a measured crash test in memory: header key/values and channels
 * of uniformly sampled values in SI units (SPEC 9).
 *
 *	struct sig_test t;
 *	sig_test_init(&t);
 *	if (sig_test_open("tests/T1", &t, &e))   // folder, .mme or .csv
 *		return cli_fail(&e);
 *	for (int i = 0; i < t.n_ch; i++)
 *		printf("%s %d samples\n", t.ch[i].code, t.ch[i].n);
 *	sig_test_release(&t);
 *
 * Sample i of a channel is at t0_s + i * dt_s; time zero is the test's
 * time zero (first contact), so pre-trigger samples have negative times.
 */
#ifndef CRASHPULSE_SIG_H
#define CRASHPULSE_SIG_H

#include <stddef.h>
#include "../common/err.h"

/* Bounds checked before anything is allocated for the data. */
#define SIG_MAX_BYTES (256u << 20)   /* all files of one test together */
#define SIG_MAX_SAMPLES 10000000     /* per channel */
#define SIG_MAX_CHANNELS 512
#define SIG_CODE_LEN 16              /* ISO-MME channel codes */
/* Largest magnitude of a sample, in its file's unit or in SI: far beyond
 * any transducer, small enough that filters and integrals stay finite. */
#define SIG_MAX_ABS 1e12

struct sig_kv {
	char *key;
	char *value;  /* NULL for NOVALUE */
};

/* Ordered key/value lines of a header; keys may repeat. */
struct sig_header {
	struct sig_kv *kv;
	int n, alloc;
};

struct sig_channel {
	char code[SIG_CODE_LEN + 1];  /* upper case */
	char *name;                   /* "" when the file gives none */
	char raw_unit[32];            /* the unit as the file gives it */
	char unit[32];                /* SI unit of values[], or raw_unit */
	double scale;                 /* values[i] = scale * raw sample */
	int unit_known;               /* raw_unit is in units_table */
	double dt_s, t0_s;
	int t0_given;                 /* 0: the file gave no first time (0 used) */
	int n;
	double *values;               /* n values, SI */
	struct sig_header hdr;        /* the channel file's header lines */
};

struct sig_test {
	char *name;              /* test name ("" if none) */
	struct sig_header hdr;   /* the .mme header (empty for CSV) */
	struct sig_channel *ch;
	int n_ch, alloc;
	char **warnings;         /* what the readers let pass but say (SPEC 13) */
	int n_warnings, alloc_warnings;
};

void sig_header_add(struct sig_header *h, const char *key, const char *value,
		    size_t vlen);
/* The first value of key (case-insensitive), NULL when absent or NOVALUE. */
const char *sig_header_get(const struct sig_header *h, const char *key);
void sig_header_release(struct sig_header *h);

void sig_test_init(struct sig_test *t);
/* Add a warning (printf format) to t's list. */
void sig_test_warn(struct sig_test *t, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
/* Free everything the test owns; t is empty (and reusable) afterwards. */
void sig_test_release(struct sig_test *t);
/* A new, empty channel owned by t (its address is stable only until the
 * next sig_test_add). */
struct sig_channel *sig_test_add(struct sig_test *t);

/* Set the channel's raw unit (trimmed) and from it unit, scale and
 * unit_known (units.h). */
void sig_channel_set_unit(struct sig_channel *c, const char *raw, size_t len);
/* Time of sample i, s. */
double sig_time(const struct sig_channel *c, int i);

/* The impact speed the test's header gives, km/h: "Impact velocity"
 * (km/h), else "Velocity test object N" (ISO/TS 13499: m/s), N the test
 * object (first character of the vehicle channel's code); a value may
 * carry its unit ("50 km/h", "13.9 m/s").  0 and *kmh; 1 when the header
 * has neither; -1 with e (ERR_BAD_INPUT) when the value is not a speed in
 * [0, 300] km/h. */
int sig_impact_speed(const struct sig_test *t, char object, double *kmh, struct err *e);

/* Read a test from path: an ISO-MME folder (holding one .mme file), a
 * .mme file, a .csv file, or a .zip, .tar, .tar.gz (.tgz) archive of a
 * folder (signal/archive.h, as the daemon reads an upload); a FIFO, a device or a socket is refused at
 * once, never opened.  0, or -1 with e (ERR_BAD_INPUT, the file,
 * line and field named; ERR_TOO_LARGE past a bound).  t must be
 * initialised; on failure it holds nothing. */
int sig_test_open(const char *path, struct sig_test *t, struct err *e);

/* Read a whole file of at most max bytes: malloc'd, NUL-terminated, length
 * in *len.  shown is the name errors use.  Anything but a regular file (a
 * FIFO, a device) is refused without blocking (common/file.h).  NULL with
 * e on failure. */
char *sig_read_file(const char *path, const char *shown, size_t max,
		    size_t *len, struct err *e);

#endif
