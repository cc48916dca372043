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

/* The statuses a struct err carries.  The rule for bad input:
 *   ERR_BAD_INPUT (400)  the request cannot be read as what it names: the
 *                        document does not parse, a field has the wrong
 *                        type or shape, an unknown key, or a scenario field
 *                        (SPEC 5: model, speed, mass, design factors,
 *                        parameters, times, a vehicle file, speeds_kmh)
 *                        outside its documented range -- the scenario
 *                        contract is input checking;
 *   ERR_UNUSABLE (422)   a well-formed job problem whose own settings
 *                        cannot be used: an unknown algorithm, metric or
 *                        variable, a setting outside its allowed range
 *                        (population, weights), bounds lo >= hi, the wrong
 *                        number of objectives for the algorithm, parameters
 *                        the model rejects as a set;
 *   ERR_TOO_LARGE (413)  a size or budget limit (body, grid, evaluations);
 *   ERR_CANCELLED        a long computation stopped on request (cancel,
 *                        shutdown); not sent over HTTP: a job that ends
 *                        so is "cancelled" (or paused, and resumed).
 * Only cli/ maps statuses to exit codes (400, 413, 422: exit 2). */
enum err_status {
	ERR_BAD_INPUT = 400,
	ERR_UNAUTHORIZED = 401,   /* a route that needs the bearer token */
	ERR_FORBIDDEN = 403,      /* a cross-site request (CSRF) */
	ERR_NOT_FOUND = 404,
	ERR_METHOD = 405,         /* a method the route does not take */
	ERR_NOT_ACCEPTABLE = 406,
	ERR_CONFLICT = 409,
	ERR_LENGTH_REQUIRED = 411,
	ERR_TOO_LARGE = 413,
	ERR_MEDIA_TYPE = 415,     /* a Content-Type the route does not take */
	ERR_RANGE = 416,
	ERR_MISDIRECTED = 421,    /* a Host this daemon does not answer for */
	ERR_UNUSABLE = 422,
	ERR_BUSY = 429,
	ERR_HEADERS_TOO_LARGE = 431,
	ERR_CANCELLED = 499,
	ERR_INTERNAL = 500,
	ERR_NOT_IMPLEMENTED = 501,
	ERR_UPSTREAM = 502,       /* a program we ran (sbatch, squeue) failed */
	ERR_UNAVAILABLE = 503,
	ERR_STORAGE_FULL = 507,   /* the store's disk is full */
};

/* The statuses of an answer that is not an error (the daemon's routes;
 * named here so no file spells a status as a number). */
enum http_status {
	HTTP_OK = 200,
	HTTP_CREATED = 201,
	HTTP_ACCEPTED = 202,
	HTTP_NO_CONTENT = 204,
	HTTP_SEE_OTHER = 303,
	HTTP_NOT_MODIFIED = 304,
};

/* An error status is one of the 4xx/5xx above. */
#define ERR_IS_STATUS(s) ((s) >= ERR_BAD_INPUT && (s) <= 599)
/* A status that is the client's fault (a CLI maps it to exit 2). */
#define ERR_IS_CLIENT(s) ((s) >= ERR_BAD_INPUT && (s) < ERR_INTERNAL)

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
