/*
 * archive.h - a measured test uploaded as one body: a tar (ustar, GNU or
 * pax), a gzip'd tar, or a zip (stored or deflated) archive of an ISO-MME
 * folder, unpacked in memory and read with isomme_read_files.
 *
 * Bounded while it is unpacked, never after: at most ARCHIVE_MAX_FILES
 * entries, and the bytes and lines of the limits (struct archive_limits;
 * SIG_MAX_BYTES by default).  The bytes are counted as they come out of
 * zlib, whatever an entry declares: a zip whose entries claim more than
 * the limit is refused before inflating, one that lies about its size is
 * stopped at the limit.  Lines bound the samples before any is parsed (an
 * ISO-MME channel file holds one sample a line).  Paths are taken
 * relative to the folder holding the one .mme file; absolute paths and
 * ".." are refused.
 */
#ifndef CRASHPULSE_ARCHIVE_H
#define CRASHPULSE_ARCHIVE_H

#include <stddef.h>
#include "sig.h"

#define ARCHIVE_MAX_FILES (2 * SIG_MAX_CHANNELS + 16)

enum archive_kind { ARCHIVE_NONE, ARCHIVE_TAR, ARCHIVE_ZIP, ARCHIVE_GZIP };

/* What one unpacking may produce (0: the default), and, after a refusal
 * with ERR_TOO_LARGE, which bound it passed and how far it got. */
struct archive_limits {
	size_t max_bytes;       /* unpacked bytes in all (a gzip'd tar: the tar
				 * and its files each); 0: SIG_MAX_BYTES */
	long max_lines;         /* '\n' in all unpacked files; 0: no bound */
	int over;               /* out: ARCHIVE_OVER_BYTES / _LINES / 0 */
	size_t bytes;           /* out: bytes unpacked when it stopped */
	long lines;             /* out: lines counted when it stopped */
};
enum { ARCHIVE_OVER_BYTES = 1, ARCHIVE_OVER_LINES = 2 };

/* What buf holds, from its first bytes. */
enum archive_kind archive_kind(const void *buf, size_t len);

struct archive_file {
	char *path;
	char *data;     /* NUL-terminated */
	size_t len;
};

struct archive {
	struct archive_file *f;
	int n, alloc;
};

/* Unpack every regular file of a tar, gzip'd tar or zip archive within
 * lim (NULL: the defaults).  0, or -1 with e (ERR_BAD_INPUT naming the
 * entry, ERR_TOO_LARGE past a bound, lim->over telling which); a is left
 * empty on failure. */
int archive_unpack(const void *buf, size_t len, struct archive_limits *lim,
		   struct archive *a, struct err *e);
void archive_release(struct archive *a);

/* The ISO-MME test an archive holds.  0, or -1 with e. */
int archive_read_test(const void *buf, size_t len, struct sig_test *t, struct err *e);
/* The same within lim (NULL: the defaults). */
int archive_read_test_limited(const void *buf, size_t len, struct archive_limits *lim,
			      struct sig_test *t, struct err *e);

#endif
