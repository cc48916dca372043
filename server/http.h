/*
 * http.h - the HTTP front of crashpulsed over libmicrohttpd (http.c is
 * the only file that includes microhttpd.h).  Each request body is
 * gathered up to a limit, turned into a struct api_req and answered from
 * api_dispatch() or the static files.
 */
#ifndef CRASHPULSE_HTTP_H
#define CRASHPULSE_HTTP_H

#include <stddef.h>
#include "../common/err.h"

struct http_opts {
	const char *listen;      /* "127.0.0.1:8080", "[::1]:8080", port 0: any */
	size_t max_body;         /* bytes; larger bodies get 413 */
	size_t max_upload;       /* bytes, for POST /api/v1/tests */
	int threads;             /* network threads */
	int timeout_s;           /* idle connection timeout */
	int head_timeout_s;      /* a request head must arrive whole within this */
	int max_conns;           /* connections at once, in all */
	int max_conns_per_ip;    /* connections at once from one address */
	int body_timeout_s;      /* a body must arrive whole within this of its
				  * head, or at body_min_rate on average */
	long body_min_rate;      /* bytes a second */
	int max_body_conns;      /* connections receiving a body at once */
	int upload_workers;      /* threads analysing uploads (api_offload) */
	int log_json;            /* access log as JSON lines */
	int access_log;          /* 0: no access log */
	const char *web_dir;     /* static files, NULL: none */
};

struct http_server;

/* Bind and start serving.  NULL with e set. */
struct http_server *http_start(const struct http_opts *o, struct err *e);
int http_port(const struct http_server *h);
/* Stop accepting new connections; running requests go on. */
void http_quiesce(struct http_server *h);
/* Wait up to seconds for the requests already begun to be answered;
 * returns how many are still open (0: all done). */
int http_drain(struct http_server *h, double seconds);
/* Close every connection and free h.  No request may still be parked on
 * the simulation pool: drain, stop the pool, drain again first. */
void http_stop(struct http_server *h);
/* Open connections now; *reaped (if not NULL): connections closed so far
 * for an overdue request head or body. */
long http_connections(struct http_server *h, long *reaped);

#endif
