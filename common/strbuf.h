/*
 * strbuf.h - a growing, always NUL-terminated byte buffer (git's strbuf is
 * the model).  The one buffer every encoder, CSV writer and log line uses.
 *
 *	struct strbuf sb = STRBUF_INIT;
 *	strbuf_addf(&sb, "%d runs", n);
 *	puts(sb.buf);
 *	strbuf_release(&sb);
 *
 * sb.buf is never NULL (an empty buffer points at a shared "" until the
 * first add), sb.len excludes the terminating NUL.  Out of memory aborts
 * (xrealloc).
 */
#ifndef CRASHPULSE_STRBUF_H
#define CRASHPULSE_STRBUF_H

#include <stddef.h>

struct strbuf {
	size_t alloc;
	size_t len;
	char *buf;
};

extern char strbuf_slopbuf[];
#define STRBUF_INIT { 0, 0, strbuf_slopbuf }

/* An empty buffer with room for hint bytes (0: none allocated). */
void strbuf_init(struct strbuf *sb, size_t hint);
/* Free the storage; sb is empty (and reusable) afterwards. */
void strbuf_release(struct strbuf *sb);
/* Hand the storage to the caller (malloc'd, NUL-terminated, never NULL);
 * *len (if not NULL) gets the length.  sb is empty afterwards. */
char *strbuf_detach(struct strbuf *sb, size_t *len);
/* Make room for extra more bytes. */
void strbuf_grow(struct strbuf *sb, size_t extra);
/* Truncate to len bytes (len <= sb->len). */
void strbuf_setlen(struct strbuf *sb, size_t len);
#define strbuf_reset(sb) strbuf_setlen((sb), 0)

void strbuf_add(struct strbuf *sb, const void *data, size_t len);
void strbuf_addstr(struct strbuf *sb, const char *s);
void strbuf_addch(struct strbuf *sb, int c);
void strbuf_addf(struct strbuf *sb, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* The shortest of %.15g..%.17g that reads back to exactly v: the one
 * number format of the project's JSON and CSV ("nan"/"inf" as printf
 * has them; callers decide what a non-finite value becomes).  Returns
 * the length written into out (at least 32 bytes). */
int fmt_double_exact(char *out, size_t n, double v);
/* The same by its definition (printf and strtod at 15, 16, 17 digits):
 * what tests/test_numfmt.c holds fmt_double_exact to. */
int fmt_double_exact_reference(char *out, size_t n, double v);
/* Append fmt_double_exact(v). */
void strbuf_add_double(struct strbuf *sb, double v);

/* The value of hex digit c (either case), or -1: the one decoder of %XX
 * in a request's path and of \uXXXX in a stored line. */
int hexval(char c);

#endif
