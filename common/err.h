/*
 * err.h - the caller-owned error record and the allocator wrappers.
 *
 * Functions that can fail return 0 / -1 and describe the failure in a
 * `struct err` the caller owns: an HTTP-like status (400 bad input,
 * 404 not found, 422 valid JSON but unusable, 500 internal) and a
 * lowercase message naming the field.  err_set returns -1 so callers can
 * write `return err_set(e, 400, "...")`.  Out of memory aborts.
 */
#ifndef CRASHPULSE_ERR_H
#define CRASHPULSE_ERR_H

#include <stddef.h>

struct err {
	int status;
	char field[96];  /* JSON path of the offending field, "" if none */
	char msg[256];
};

void err_clear(struct err *e);
int err_set(struct err *e, int status, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* As err_set, also recording the field path. */
int err_field(struct err *e, int status, const char *field, const char *fmt,
	      ...) __attribute__((format(printf, 4, 5)));

void *xmalloc(size_t n);
void *xcalloc(size_t n, size_t size);
void *xrealloc(void *p, size_t n);
char *xstrdup(const char *s);

#endif
