/*
 * fuzz_archive.h - the contract the archive fuzz targets (fuzz_tar.c,
 * fuzz_zip.c, fuzz_gzip.c) check on signal/archive.c, each from its own
 * container: no crash, no leak; a refusal carries a message and leaves
 * the archive empty, and ERR_TOO_LARGE past the bytes or lines says which
 * (lim.over); an accepted archive holds safe paths, NUL-terminated data,
 * no more bytes and lines than the limits; the test read from it (within
 * the same limits) is either refused with a message or a usable test.
 */
#ifndef CRASHPULSE_FUZZ_ARCHIVE_H
#define CRASHPULSE_FUZZ_ARCHIVE_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "../../signal/archive.h"
#include "../../signal/sig.h"

/* Small, so a bomb in the corpus costs little: 1 MiB, 20,000 lines. */
#define FUZZ_ARCHIVE_BYTES (1u << 20)
#define FUZZ_ARCHIVE_LINES 20000

static void fuzz_archive_check(const void *buf, size_t len)
{
	struct archive_limits lim = {FUZZ_ARCHIVE_BYTES, FUZZ_ARCHIVE_LINES, 0, 0, 0};
	struct archive a;
	struct sig_test t;
	struct err e;

	err_clear(&e);
	if (archive_unpack(buf, len, &lim, &a, &e) == 0) {
		size_t total = 0;
		long lines = 0;
		for (int i = 0; i < a.n; i++) {
			const char *p = a.f[i].path;
			if (!p || !*p || *p == '/' || strstr(p, "/../") || !strncmp(p, "../", 3) ||
			    !strcmp(p, "..") || a.f[i].data[a.f[i].len] != 0)
				abort();
			total += a.f[i].len;
			for (size_t k = 0; k < a.f[i].len; k++)
				lines += a.f[i].data[k] == '\n';
		}
		if (total > FUZZ_ARCHIVE_BYTES || lines > FUZZ_ARCHIVE_LINES || lim.over)
			abort();
		archive_release(&a);
	} else {
		if (!e.msg[0] || a.n || a.f)
			abort();
		if (lim.over && e.status != ERR_TOO_LARGE)
			abort();
	}
	sig_test_init(&t);
	err_clear(&e);
	memset(&lim, 0, sizeof lim);
	lim.max_bytes = FUZZ_ARCHIVE_BYTES;
	lim.max_lines = FUZZ_ARCHIVE_LINES;
	if (archive_read_test_limited(buf, len, &lim, &t, &e) == 0) {
		for (int k = 0; k < t.n_ch; k++) {
			const struct sig_channel *c = &t.ch[k];
			if (c->n < 1 || !(c->dt_s > 0) || !c->values)
				abort();
			for (int i = 0; i < c->n; i++)
				if (!isfinite(c->values[i]))
					abort();
		}
	} else if (!e.msg[0] || t.n_ch) {
		abort();
	}
	sig_test_release(&t);
}

#endif
