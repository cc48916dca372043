/*
 * api.h - the HTTP-free side of the daemon.  server/http.c turns each
 * request into a `struct api_req`, calls api_dispatch(), and sends the
 * `struct api_resp` it gets back; nothing under api/ knows libmicrohttpd.
 * Handlers live one file per resource (models_api.c, simulations.c,
 * jobs_api.c, ops.c); the table mapping routes to them is routes.c.
 */
#ifndef CRASHPULSE_API_H
#define CRASHPULSE_API_H

#include <stddef.h>
#include <jansson.h>
#include "../common/err.h"

struct api_kv {
	const char *key, *value;
};

#define API_MAX_QUERY 16
#define API_MAX_PARAMS 2

struct api_req {
	const char *method;        /* HEAD is routed as GET */
	const char *path;          /* decoded, without the query */
	struct api_kv query[API_MAX_QUERY];
	int n_query;
	const char *body;          /* NUL-terminated, body_len bytes */
	size_t body_len;
	const char *content_type;  /* NULL if absent */
	const char *if_none_match; /* NULL if absent */
	const char *authorization; /* NULL if absent */
	const char *host;          /* the Host header, NULL if absent */
	/* Filled by api_dispatch: the {id} segments of the route. */
	char params[API_MAX_PARAMS][80];
	int n_params;
	/* Set by a server that can park a request instead of blocking its
	 * thread: wake(wake_ud) may be called from any thread, once, when a
	 * pending answer (api_resp.pending) is ready.  NULL: handlers wait. */
	void (*wake)(void *ud);
	void *wake_ud;
};

struct api_resp {
	int status;
	char *body;                /* malloc'd, sent and freed by the server */
	size_t len;
	const char *content_type;  /* static string */
	const char *cache_control; /* static string or NULL */
	const char *csp;           /* static string: this answer's own
				    * Content-Security-Policy, NULL: the
				    * web app's */
	char location[512];        /* a rated report's address fits */
	char etag[96];             /* with its quotes */
	char allow[64];            /* for 405 */
	int retry_after;           /* seconds, 0: none */
	int www_authenticate;      /* 1: a 401 that names the Bearer scheme */
	int close_connection;      /* 1: close the connection after it */
	int cache;                 /* -1 not a cached resource, 0 miss, 1 hit */
	/* A handler that handed work to the pool leaves status 0 and sets
	 * these; after rq->wake the server calls finish(pending, rs) on its
	 * own thread to fill the answer (finish frees pending). */
	void *pending;
	void (*finish)(void *pending, struct api_resp *rs);
	/* A body produced piece by piece instead of body (rows paged from
	 * the store): the server calls stream_read(stream, buf, max) as the
	 * client takes the answer, until it returns 0 (the end) or -1 (an
	 * error: the connection is cut), then stream_free(stream) once.  The
	 * length is unknown up front (HTTP/1.1 chunked).  Set with
	 * api_stream; api_resp_release frees a stream never handed over. */
	long (*stream_read)(void *stream, char *buf, size_t max);
	void (*stream_free)(void *stream);
	void *stream;
};

typedef void api_handler(const struct api_req *rq, struct api_resp *rs);

struct api_route {
	const char *method;
	const char *pattern;       /* "/api/v1/simulations/{id}" */
	api_handler *handler;
};

/* Who may do what (api/access.c), set by the daemon before it serves.
 * With a token, every write (any method but GET/HEAD), every job route
 * and every upload needs "Authorization: Bearer TOKEN"; reads too with
 * token_reads; /healthz never.  The Host header must name the listen
 * address (or, on loopback, localhost / 127.0.0.1 / ::1; on a wildcard
 * address, any IP literal) or one of allow_hosts: a DNS-rebinding page
 * (Host: evil.example) gets 421. */
struct api_access {
	const char *token;             /* NULL: none required */
	int token_reads;
	const char *listen_host;       /* host part of --listen, "" for any */
	int listen_loopback;           /* 1: a loopback address */
	int listen_any;                /* 1: 0.0.0.0 or :: */
	const char *const *allow_hosts; /* NULL-terminated, or NULL */
};
extern struct api_access api_access;

/* 0 if rq may go on, else -1 with rs filled (421, 401). */
int api_access_check(const struct api_req *rq, struct api_resp *rs);
/* Equal strings, in time that depends only on their lengths. */
int api_token_equal(const char *a, const char *b);

/* routes.c: the table, NULL-terminated. */
extern const struct api_route api_routes[];

/* Find the route for rq and run it.  A path no route matches is 404, a
 * path matched with another method 405 with Allow.  *route is set to the
 * matched pattern (for metrics labels) or NULL.  Returns 1 if a route
 * matched or the path is under /api/ (the caller need not serve static
 * files), 0 if nothing matched outside /api/. */
int api_dispatch(struct api_req *rq, struct api_resp *rs, const char **route);

void api_resp_init(struct api_resp *rs);
void api_resp_release(struct api_resp *rs);

/* An RFC 9457 problem+json body: type, title, status, detail and the
 * offending field (omitted when field is NULL or ""). */
void api_problem(struct api_resp *rs, int status, const char *field,
		 const char *fmt, ...) __attribute__((format(printf, 4, 5)));
/* As api_problem from an err (status 0 is taken as 500). */
void api_problem_err(struct api_resp *rs, const struct err *e);
/* Body from JSON (dumped exactly, compact); steals j. */
void api_json(struct api_resp *rs, int status, json_t *j);
/* Body from malloc'd text; steals text. */
void api_text(struct api_resp *rs, int status, const char *type, char *text,
	      size_t len);

/* A streamed body (see api_resp.stream_read); takes stream. */
void api_stream(struct api_resp *rs, int status, const char *type,
		long (*read)(void *stream, char *buf, size_t max),
		void (*free_fn)(void *stream), void *stream);

/* Shared checks.  Each returns 0, or -1 after filling rs. */
int api_require_json(const struct api_req *rq, struct api_resp *rs);
/* Parse the body as a JSON object (depth bounded); new reference or NULL
 * after filling rs with a 400 naming the field. */
json_t *api_body_object(const struct api_req *rq, struct api_resp *rs);
const char *api_query(const struct api_req *rq, const char *key);
/* Integer query parameter in [lo, hi] (default def when absent). */
int api_query_long(const struct api_req *rq, struct api_resp *rs,
		   const char *key, long def, long lo, long hi, long *out);
/* Unknown query parameters are errors too: every key must be listed. */
int api_query_only(const struct api_req *rq, struct api_resp *rs,
		   const char *const *allowed);
/* A list endpoint's paging: only the allowed keys, limit in [1, 1000]
 * (default 50), offset >= 0 (default 0).  0 ok, -1 with rs filled. */
int api_query_page(const struct api_req *rq, struct api_resp *rs,
		   const char *const *allowed, long *limit, long *offset);
/* Answer a page of a list: {"items", "total", "limit", "offset"};
 * steals items. */
void api_page(struct api_resp *rs, json_t *items, long total, long limit,
	      long offset);
/* 1 if If-None-Match matches etag (so the answer is 304), else 0. */
int api_etag_match(const struct api_req *rq, const char *etag);
/* Unix seconds as ISO 8601 UTC with digits (1..6) of the second's
 * fraction, new reference. */
json_t *api_time_json(double t, int digits);
/* 64 lowercase hex digits. */
int api_is_id(const char *s);
/* s with every byte but the unreserved ones (RFC 3986) as %XX, for a
 * query value, into out[size]; 0, or -1 when it does not fit. */
int api_url_escape(const char *s, char *out, size_t size);

/* Handlers. */
api_handler models_list, sims_post, sims_list, sims_get, sims_pulse,
	sims_report;
/* The stored simulation of sc (simulated on the pool and stored with
 * source, a static string, when it is not there yet) answered as 303 See
 * Other to /api/v1/simulations/{its id}: for routes that name a result
 * point (jobs_api.c). */
struct scenario;
void sims_see_scenario(const struct api_req *rq, struct api_resp *rs,
		       const struct scenario *sc, const char *source);
/* The same, answered as 303 See Other to its report rated against a
 * stored test, /api/v1/simulations/{id}/report.html?test=...&cfc=N
 * [&channel=SEL] (rt from sims_report_query). */
struct simpool_rating;
void sims_see_rated(const struct api_req *rq, struct api_resp *rs,
		    const struct scenario *sc, const char *source,
		    const struct simpool_rating *rt);
/* report.html's query ?test=ID[&channel=SEL][&cfc=N] into rt (rt->test
 * NULL: none given; cfc default 0, unfiltered): a stored test's id (404
 * naming "test" when none is stored), a valid selector, a J211 class (400
 * naming the field); any other parameter 400.  0, or -1 with rs filled. */
int sims_report_query(const struct api_req *rq, struct api_resp *rs,
		      struct simpool_rating *rt);
api_handler jobs_post_optimization, jobs_post_sweep, jobs_post_calibration,
	jobs_post_sensitivity, jobs_post_robustness, jobs_list, jobs_get, jobs_delete,
	jobs_result_csv, jobs_result_jsonl, jobs_point,
	jobs_predict;
api_handler ops_healthz, ops_metrics, ops_openapi;
api_handler tests_post, tests_list, tests_get, tests_channel_csv;
/* The checks of POST /api/v1/tests that need only the head (the content
 * type, the query), made before a byte of the body is read: 0 go on, -1
 * with rs filled (415, 400). */
int tests_post_head(const struct api_req *rq, struct api_resp *rs);

/* Work that must not run on a network thread (the analysis of an
 * upload), set by the server: run work(arg) on one of its workers, then
 * call wake(wake_ud).  0 queued, -1 with e (429 the queue is full, 503
 * shutting down).  NULL (the CLI, tests): handlers work where they are. */
extern int (*api_offload)(void (*work)(void *arg), void *arg,
			  void (*wake)(void *ud), void *wake_ud, struct err *e);

/* The OpenAPI 3.1 document (api/openapi.c), new reference. */
json_t *openapi_doc(void);

/* How to wake the job workers once a job is queued, set by the daemon
 * (server/jobs_api.c; how to find a kind is daemon.h's daemon_kind_find). */
extern void (*api_jobs_notify)(void);

#endif
