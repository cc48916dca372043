/*
 * This file contains the libmicrohttpd front of the daemon; it is the
 * only file that includes microhttpd.h.  The access handler follows
 * doc/examples/simplepost.c: the first call for a request allocates its
 * state, later calls append upload data, the last one answers; the
 * completion callback frees the state.  libmicrohttpd runs its own pool
 * of network threads over epoll; handlers only parse, look up and wait
 * for the simulation pool, never simulate.
 */
#include <arpa/inet.h>
#include <pthread.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include <microhttpd.h>
#include "http.h"
#include "static.h"
#include "api.h"
#include "stats.h"
#include "../common/clock.h"
#include "../common/strbuf.h"

/* A TCP connection, from accept to close: the deadlines of its request
 * head and body (slowloris: a byte a second would reset the idle timeout
 * for ever) are kept by the reaper thread.  Fields under conn_lock. */
struct conn {
	int fd;
	double t_wait;           /* since when a request head is awaited */
	int in_request;          /* head complete, request not yet done */
	int in_body;             /* a body is being received (in n_body) */
	double t_body;           /* since when */
	size_t body_bytes;       /* received so far */
	int reaped;
	struct conn *prev, *next;
};

struct http_server {
	struct MHD_Daemon *d;
	struct http_opts o;
	int port;
	int active;              /* requests begun and not completed (atomic) */
	pthread_mutex_t conn_lock;
	struct conn conns;       /* list head */
	long n_conns, n_reaped;
	long n_body;             /* connections receiving a body now */
	pthread_t reaper;
	int reaper_started, stopping;
};

/* Bodies declared up to this many times the limit are read and dropped
 * before the 413, so clients that only read the answer after sending
 * see it; larger ones are refused at once and the connection closed. */
#define HTTP_DRAIN_FACTOR 16

/* The request head: libmicrohttpd answers a head larger than its
 * per-connection pool itself, with an HTML body and no hook to change it
 * (0.9.75 connection.c: transmit_error_response_static).  So its pool is
 * made twice our limit (above 32 KiB the pool is mmap'd, so only the
 * pages a head touches cost memory) and heads over HTTP_MAX_HEAD reach
 * us, to be answered 431 problem+json; only heads beyond about
 * HTTP_POOL_BYTES still get its HTML.  docs/daemon.md "Limits". */
#define HTTP_MAX_HEAD (32 * 1024)
#define HTTP_POOL_BYTES (2 * HTTP_MAX_HEAD)

#define HTTP_CSP "default-src 'self'; script-src 'self'; style-src 'self'; " \
	"img-src 'self' data: blob:; connect-src 'self' blob:; object-src 'none'; " \
	"base-uri 'none'; form-action 'self'; frame-ancestors 'none'"

struct request {
	struct conn *k;            /* its connection (NULL: unknown) */
	struct api_resp early;     /* refused from the head, answered once
				    * the small body is read and dropped */
	int has_early;
	char *body;
	size_t len, cap, limit;    /* limit: the largest body this route takes */
	int too_big;
	int answered;
	struct timespec t0;
	/* A request parked while the simulation pool works on it. */
	struct MHD_Connection *c;
	struct api_resp rs;
	const char *route;
	int parked;                /* rs.pending is set */
	int suspended, woken;      /* under lock */
	pthread_mutex_t lock;
};

static double since(const struct timespec *t0)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (t.tv_sec - t0->tv_sec) + (t.tv_nsec - t0->tv_nsec) / 1e9;
}

static void on_connection(void *cls, struct MHD_Connection *c, void **ctx,
			  enum MHD_ConnectionNotificationCode toe)
{
	struct http_server *h = cls;
	struct conn *k = *ctx;

	if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
		const union MHD_ConnectionInfo *ci =
			MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_FD);
		k = xcalloc(1, sizeof *k);
		k->fd = ci ? ci->connect_fd : -1;
		k->t_wait = clock_mono_s();
		pthread_mutex_lock(&h->conn_lock);
		k->next = h->conns.next;
		k->prev = &h->conns;
		h->conns.next->prev = k;
		h->conns.next = k;
		h->n_conns++;
		pthread_mutex_unlock(&h->conn_lock);
		*ctx = k;
	} else if (k) {
		pthread_mutex_lock(&h->conn_lock);
		if (k->in_body)
			h->n_body--;
		k->prev->next = k->next;
		k->next->prev = k->prev;
		h->n_conns--;
		pthread_mutex_unlock(&h->conn_lock);
		free(k);
		*ctx = NULL;
	}
}

/* The request head of c is complete (in = 1), or its request is done and
 * the next head is awaited (in = 0). */
static void conn_mark(struct http_server *h, struct MHD_Connection *c, int in)
{
	const union MHD_ConnectionInfo *ci =
		MHD_get_connection_info(c, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
	struct conn *k = ci ? ci->socket_context : NULL;

	if (!k)
		return;
	pthread_mutex_lock(&h->conn_lock);
	k->in_request = in;
	k->t_wait = clock_mono_s();
	pthread_mutex_unlock(&h->conn_lock);
}

static struct conn *conn_of(struct MHD_Connection *c)
{
	const union MHD_ConnectionInfo *ci =
		MHD_get_connection_info(c, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
	return ci ? ci->socket_context : NULL;
}

/* When max_body_conns bodies are being received, the slowest of those
 * below body_min_rate (on average, after a second) is closed to make room
 * for a new one: slow bodies cannot keep every upload out.  1 if one was
 * closed, 0 if none is below the rate.  Under conn_lock. */
static int body_evict(struct http_server *h, double t)
{
	struct conn *worst = NULL;
	double worst_rate = 0;

	for (struct conn *k = h->conns.next; k != &h->conns; k = k->next) {
		double el = t - k->t_body;
		if (!k->in_body || k->reaped || k->fd < 0 || el < 1.0)
			continue;
		double rate = (double)k->body_bytes / el;
		if (rate < (double)h->o.body_min_rate && (!worst || rate < worst_rate)) {
			worst = k;
			worst_rate = rate;
		}
	}
	if (!worst)
		return 0;
	shutdown(worst->fd, SHUT_RDWR);
	worst->reaped = 1;
	worst->in_body = 0;
	h->n_body--;
	h->n_reaped++;
	return 1;
}

/* A body begins on k: 0, or -1 when max_body_conns are receiving one, none
 * of them below the rate. */
static int body_begin(struct http_server *h, struct conn *k)
{
	int rc = 0;

	if (!k)
		return 0;
	pthread_mutex_lock(&h->conn_lock);
	if (h->n_body >= h->o.max_body_conns && !body_evict(h, clock_mono_s())) {
		rc = -1;
	} else if (!k->in_body) {
		k->in_body = 1;
		k->t_body = clock_mono_s();
		k->body_bytes = 0;
		h->n_body++;
	}
	pthread_mutex_unlock(&h->conn_lock);
	return rc;
}

static void body_add(struct http_server *h, struct conn *k, size_t n)
{
	if (!k)
		return;
	pthread_mutex_lock(&h->conn_lock);
	k->body_bytes += n;
	pthread_mutex_unlock(&h->conn_lock);
}

static void body_end(struct http_server *h, struct conn *k)
{
	if (!k)
		return;
	pthread_mutex_lock(&h->conn_lock);
	if (k->in_body) {
		k->in_body = 0;
		h->n_body--;
	}
	pthread_mutex_unlock(&h->conn_lock);
}

/* A body is overdue once body_timeout_s have passed since its head and it
 * has come at less than body_min_rate on average. */
static int body_overdue(const struct http_server *h, const struct conn *k, double t)
{
	double el = t - k->t_body;
	return el > h->o.body_timeout_s && (double)k->body_bytes < (double)h->o.body_min_rate * el;
}

/* Shut the socket of every connection whose head or body is overdue: libmicrohttpd
 * then sees the end of the stream and closes it on its own thread (the
 * descriptor itself is never closed here, so it cannot be reused under
 * it). */
static void *reaper(void *arg)
{
	struct http_server *h = arg;
	struct timespec tick = {0, 200000000L};

	for (;;) {
		nanosleep(&tick, NULL);
		pthread_mutex_lock(&h->conn_lock);
		if (h->stopping) {
			pthread_mutex_unlock(&h->conn_lock);
			return NULL;
		}
		double t = clock_mono_s();
		for (struct conn *k = h->conns.next; k != &h->conns; k = k->next) {
			if (k->in_body && !k->reaped && k->fd >= 0 && body_overdue(h, k, t)) {
				shutdown(k->fd, SHUT_RDWR);
				k->reaped = 1;
				k->in_body = 0;         /* its room is free at once */
				h->n_body--;
				h->n_reaped++;
				continue;
			}
			if (k->in_request || k->reaped || k->fd < 0 ||
			    t - k->t_wait < h->o.head_timeout_s)
				continue;
			shutdown(k->fd, SHUT_RDWR);
			k->reaped = 1;
			h->n_reaped++;
		}
		pthread_mutex_unlock(&h->conn_lock);
	}
}

/* Paths and methods come from the client: escape them for the log. */
static void log_escaped(struct strbuf *sb, const char *s, int json)
{
	for (; *s; s++) {
		unsigned char c = *s;
		if (c < 0x20 || c == 0x7f || c == '"' || c == '\\' || (!json && c == ' '))
			strbuf_addf(sb, json ? "\\u%04x" : "%%%02X", c);
		else
			strbuf_addch(sb, c);
	}
}

/* Access-log lines are written whole, in batches: a request thread
 * appends its line and, unless another thread is writing already, writes
 * everything queued with one call (looping until nothing is left).  One
 * client sees its line written before its answer goes out; many clients
 * share writes.  A character at a time on unbuffered stderr cost dozens
 * of system calls a request. */
static struct {
	pthread_mutex_t lock;
	struct strbuf buf;
	int writing;
} logq = { PTHREAD_MUTEX_INITIALIZER, STRBUF_INIT, 0 };

static void log_append(const struct strbuf *line)
{
	pthread_mutex_lock(&logq.lock);
	strbuf_add(&logq.buf, line->buf, line->len);
	if (logq.writing) {
		pthread_mutex_unlock(&logq.lock);
		return;
	}
	logq.writing = 1;
	while (logq.buf.len) {
		size_t n;
		char *out = strbuf_detach(&logq.buf, &n);
		pthread_mutex_unlock(&logq.lock);
		fwrite(out, 1, n, stderr);
		free(out);
		pthread_mutex_lock(&logq.lock);
	}
	logq.writing = 0;
	pthread_mutex_unlock(&logq.lock);
}

/* One line, formatted in a buffer and handed over whole. */
static void access_log(const struct http_server *h, const char *method,
		       const char *path, int status, double secs, int cache)
{
	struct strbuf sb = STRBUF_INIT;
	char ts[32];
	time_t now = time(NULL);
	struct tm tm;

	if (!h->o.access_log)
		return;
	gmtime_r(&now, &tm);
	strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%SZ", &tm);
	const char *c = cache == 1 ? "hit" : cache == 0 ? "miss" : "-";
	strbuf_grow(&sb, 160);
	if (h->o.log_json) {
		strbuf_addf(&sb, "{\"ts\":\"%s\",\"method\":\"", ts);
		log_escaped(&sb, method, 1);
		strbuf_addstr(&sb, "\",\"path\":\"");
		log_escaped(&sb, path, 1);
		strbuf_addf(&sb, "\",\"status\":%d,\"duration_ms\":%.3f,\"cache\":\"%s\"}\n",
			    status, secs * 1e3, c);
	} else {
		strbuf_addf(&sb, "%s ", ts);
		log_escaped(&sb, method, 0);
		strbuf_addch(&sb, ' ');
		log_escaped(&sb, path, 0);
		strbuf_addf(&sb, " %d %.3fms cache=%s\n", status, secs * 1e3, c);
	}
	log_append(&sb);
	strbuf_release(&sb);
}

static enum MHD_Result add_query(void *cls, enum MHD_ValueKind kind,
				 const char *key, const char *value)
{
	struct api_req *rq = cls;
	(void)kind;
	if (rq->n_query == API_MAX_QUERY) {
		rq->n_query++;          /* marks "too many" */
		return MHD_NO;
	}
	rq->query[rq->n_query].key = key;
	rq->query[rq->n_query].value = value;
	rq->n_query++;
	return MHD_YES;
}

/* A streamed body (api_resp.stream_read) as libmicrohttpd's content
 * reader: called on the connection's own thread whenever the socket takes
 * more, so only one page of rows is ever in memory. */
struct http_stream {
	long (*read)(void *stream, char *buf, size_t max);
	void (*free_fn)(void *stream);
	void *stream;
};

static ssize_t stream_reader(void *cls, uint64_t pos, char *buf, size_t max)
{
	struct http_stream *hs = cls;
	(void)pos;
	long n = hs->read(hs->stream, buf, max);
	if (n < 0)
		return MHD_CONTENT_READER_END_WITH_ERROR;
	return n == 0 ? MHD_CONTENT_READER_END_OF_STREAM : (ssize_t)n;
}

static void stream_free(void *cls)
{
	struct http_stream *hs = cls;
	if (hs->free_fn)
		hs->free_fn(hs->stream);
	free(hs);
}

#define HTTP_STREAM_BLOCK (64 * 1024)

/* The response for a streamed body; the stream is the response's after. */
static struct MHD_Response *stream_response(struct api_resp *rs)
{
	struct http_stream *hs = xmalloc(sizeof *hs);
	hs->read = rs->stream_read;
	hs->free_fn = rs->stream_free;
	hs->stream = rs->stream;
	rs->stream = NULL;
	rs->stream_read = NULL;
	struct MHD_Response *r = MHD_create_response_from_callback(
		MHD_SIZE_UNKNOWN, HTTP_STREAM_BLOCK, stream_reader, hs, stream_free);
	if (!r)
		stream_free(hs);
	return r;
}

static enum MHD_Result respond(struct MHD_Connection *c, struct api_resp *rs)
{
	struct MHD_Response *r;
	char num[24];
	int has_body = rs->status != HTTP_NOT_MODIFIED && (rs->body || rs->stream_read);

	if (rs->status != HTTP_NOT_MODIFIED && rs->stream_read)
		r = stream_response(rs);
	else if (rs->status == HTTP_NOT_MODIFIED || !rs->body)
		r = MHD_create_response_from_buffer(0, NULL, MHD_RESPMEM_PERSISTENT);
	else
		r = MHD_create_response_from_buffer(rs->len, rs->body,
						    MHD_RESPMEM_MUST_FREE);
	if (!r)
		return MHD_NO;
	if (has_body) {
		rs->body = NULL;        /* owned by the response now */
		MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE,
					rs->content_type ? rs->content_type
					: "application/octet-stream");
	}
	if (rs->location[0])
		MHD_add_response_header(r, MHD_HTTP_HEADER_LOCATION, rs->location);
	if (rs->etag[0])
		MHD_add_response_header(r, MHD_HTTP_HEADER_ETAG, rs->etag);
	if (rs->cache_control)
		MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, rs->cache_control);
	if (rs->allow[0])
		MHD_add_response_header(r, MHD_HTTP_HEADER_ALLOW, rs->allow);
	if (rs->retry_after > 0) {
		snprintf(num, sizeof num, "%d", rs->retry_after);
		MHD_add_response_header(r, MHD_HTTP_HEADER_RETRY_AFTER, num);
	}
	if (rs->cache >= 0)
		MHD_add_response_header(r, "X-Cache", rs->cache ? "hit" : "miss");
	if (rs->close_connection)
		MHD_add_response_header(r, MHD_HTTP_HEADER_CONNECTION, "close");
	if (rs->www_authenticate)
		MHD_add_response_header(r, MHD_HTTP_HEADER_WWW_AUTHENTICATE,
					"Bearer realm=\"crashpulse\"");
	MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
	/* The web views are modules from this origin only: no inline
	 * script, no framing (clickjacking), no referrer to other sites. */
	MHD_add_response_header(r, "Content-Security-Policy",
				rs->csp ? rs->csp : HTTP_CSP);
	MHD_add_response_header(r, "X-Frame-Options", "DENY");
	MHD_add_response_header(r, "Referrer-Policy", "no-referrer");
	enum MHD_Result ret = MHD_queue_response(c, rs->status, r);
	MHD_destroy_response(r);
	return ret;
}

static enum MHD_Result finish(struct http_server *h, struct MHD_Connection *c,
			      struct request *q, const char *method,
			      const char *path, struct api_resp *rs,
			      const char *route)
{
	if (!rs->status)
		api_problem(rs, ERR_INTERNAL, NULL, "the handler gave no answer");
	int status = rs->status, cache = rs->cache;
	enum MHD_Result ret = respond(c, rs);
	api_resp_release(rs);
	q->answered = 1;
	double secs = since(&q->t0);
	stats_observe(route, method, status, secs, cache);
	access_log(h, method, path, status, secs, cache);
	return ret;
}

/* Called by a pool worker when a parked request's answer is ready.  The
 * worker may finish before the network thread has suspended the
 * connection: whichever comes second does the resume or the answer.
 * Resume only after unlocking: once resumed, the request may be answered
 * and freed at once by its network thread, lock and all. */
static void wake(void *ud)
{
	struct request *q = ud;
	struct MHD_Connection *c = q->c;
	pthread_mutex_lock(&q->lock);
	q->woken = 1;
	int resume = q->suspended;
	q->suspended = 0;
	pthread_mutex_unlock(&q->lock);
	if (resume)
		MHD_resume_connection(c);
}

struct framing {
	int n_length, conflict, chunked;
	const char *length;
};

static enum MHD_Result count_framing(void *cls, enum MHD_ValueKind kind,
				     const char *key, const char *value)
{
	struct framing *f = cls;
	(void)kind;
	if (!strcasecmp(key, MHD_HTTP_HEADER_CONTENT_LENGTH)) {
		if (f->n_length++ && strcmp(value, f->length))
			f->conflict = 1;
		f->length = value;
		if (!*value || strspn(value, "0123456789") != strlen(value))
			f->conflict = 1;
	} else if (!strcasecmp(key, MHD_HTTP_HEADER_TRANSFER_ENCODING)) {
		f->chunked = 1;
	}
	return MHD_YES;
}

static enum MHD_Result add_head_size(void *cls, enum MHD_ValueKind kind,
				     const char *key, const char *value)
{
	(void)kind;
	*(size_t *)cls += strlen(key) + (value ? strlen(value) : 0) + 4;
	return MHD_YES;
}

/* The head's size as sent, near enough: request line and header lines. */
static size_t head_size(struct MHD_Connection *c, const char *method,
			const char *url)
{
	size_t n = strlen(method) + strlen(url) + 12;

	MHD_get_connection_values(c, MHD_HEADER_KIND, add_head_size, &n);
	return n;
}

/* Two differing Content-Length headers, or one beside Transfer-Encoding,
 * frame the body two ways: a proxy in front may read it the other way
 * (request smuggling).  Refused, and the connection closed. */
static int framing_ambiguous(struct MHD_Connection *c)
{
	struct framing f = {0};
	MHD_get_connection_values(c, MHD_HEADER_KIND, count_framing, &f);
	return f.conflict || (f.n_length && f.chunked);
}

static void fill_request(struct MHD_Connection *c, struct request *q,
			 struct api_req *rq, const char *method, const char *url);

/* The types a state-changing request may carry: none of them is one a
 * page of another origin may send without a CORS preflight (those are
 * text/plain, application/x-www-form-urlencoded and multipart/form-data),
 * and the daemon answers no preflight. */
static const char *const write_types[] = {
	"application/json", "text/csv", "application/zip", "application/x-tar",
	"application/gzip", "application/x-gzip", "application/octet-stream", NULL,
};

static int write_type_ok(const char *ct)
{
	if (!ct)
		return 0;
	while (*ct == ' ' || *ct == '\t')
		ct++;
	size_t n = strcspn(ct, "; \t");
	for (const char *const *t = write_types; *t; t++)
		if (strlen(*t) == n && !strncasecmp(ct, *t, n))
			return 1;
	return 0;
}

/* "host:80" for http (":443" for https) is "host". */
static size_t authority_len(const char *a, size_t n, int https)
{
	const char *dflt = https ? ":443" : ":80";
	size_t dl = strlen(dflt);
	if (n > dl && !strncmp(a + n - dl, dflt, dl))
		return n - dl;
	return n;
}

/* An Origin header names the origin of the Host asked: "http://" or
 * "https://" and the same authority, case aside. */
static int origin_is_host(const char *origin, const char *host)
{
	int https;

	if (!host)
		return 0;
	if (!strncasecmp(origin, "http://", 7))
		https = 0, origin += 7;
	else if (!strncasecmp(origin, "https://", 8))
		https = 1, origin += 8;
	else
		return 0;               /* "null", other schemes */
	size_t lo = strlen(origin), lh = strlen(host);
	if (strpbrk(origin, "/?#@"))
		return 0;
	lo = authority_len(origin, lo, https);
	lh = authority_len(host, lh, https);
	return lo == lh && !strncasecmp(origin, host, lo);
}

static int state_changing(const char *method)
{
	return strcmp(method, "GET") && strcmp(method, "HEAD") && strcmp(method, "OPTIONS");
}

/* Cross-site request forgery: a write that a browser says comes from
 * another site, or whose Origin is not the Host it was sent to, is
 * refused (403); a POST, PUT or PATCH must carry a write type (415). */
static int csrf_check(struct MHD_Connection *c, const struct api_req *rq,
		      struct api_resp *rs)
{
	const char *site = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Sec-Fetch-Site");
	const char *origin = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");

	if (!state_changing(rq->method))
		return 0;
	if (site && !strcasecmp(site, "cross-site")) {
		api_problem(rs, ERR_FORBIDDEN, "Sec-Fetch-Site", "a request from another site "
			    "(Sec-Fetch-Site: cross-site) may not change anything here");
		return -1;
	}
	if (origin && !origin_is_host(origin, rq->host)) {
		api_problem(rs, ERR_FORBIDDEN, "Origin", "a request from origin '%.100s' may not change "
			    "anything on host '%.100s' (only pages of this origin may)", origin,
			    rq->host ? rq->host : "(none)");
		return -1;
	}
	if ((!strcmp(rq->method, "POST") || !strcmp(rq->method, "PUT") ||
	     !strcmp(rq->method, "PATCH")) && !write_type_ok(rq->content_type)) {
		api_problem(rs, ERR_MEDIA_TYPE, "Content-Type", "a write takes application/json, text/csv, "
			    "application/zip, application/x-tar, application/gzip or "
			    "application/octet-stream (types a page of another origin cannot send "
			    "without a preflight), got '%.100s'",
			    rq->content_type ? rq->content_type : "(none)");
		return -1;
	}
	return 0;
}

/* Everything the head alone decides, before a byte of the body is read:
 * the Host and the token (api_access_check), CSRF, and the upload's own
 * checks.  0 go on, -1 with rs filled. */
static int head_checks(struct MHD_Connection *c, struct request *q, const char *method,
		       const char *url, int upload, struct api_resp *rs)
{
	struct api_req rq;

	fill_request(c, q, &rq, method, url);
	rq.wake = NULL;
	if (rq.n_query > API_MAX_QUERY) {
		api_problem(rs, ERR_BAD_INPUT, "query", "more than %d query parameters", API_MAX_QUERY);
		return -1;
	}
	if (api_access_check(&rq, rs) < 0 || csrf_check(c, &rq, rs) < 0)
		return -1;
	return upload ? tests_post_head(&rq, rs) : 0;
}

/* Bodies of refused requests up to this are read and dropped before the
 * answer (a client that reads only after sending sees it); larger ones
 * are answered at once and the connection closed. */
#define HTTP_DROP_SMALL (64 * 1024)

/* The first call for a request: its state; the answers the head decides
 * (421, 401, 403, 415, 413 for a body declared far over the limit, 503
 * when too many bodies are being received) before the body is read. */
static enum MHD_Result begin(struct http_server *h, struct MHD_Connection *c,
			     const char *method, const char *url, void **con_cls)
{
	struct request *q = xcalloc(1, sizeof *q);
	struct api_resp rs;

	q->c = c;
	pthread_mutex_init(&q->lock, NULL);
	clock_gettime(CLOCK_MONOTONIC, &q->t0);
	*con_cls = q;
	__atomic_add_fetch(&h->active, 1, __ATOMIC_SEQ_CST);
	conn_mark(h, c, 1);
	q->k = conn_of(c);
	if (head_size(c, method, url) > HTTP_MAX_HEAD) {
		api_resp_init(&rs);
		api_problem(&rs, ERR_HEADERS_TOO_LARGE, "headers", "the request head is larger than %d "
			    "bytes", HTTP_MAX_HEAD);
		rs.close_connection = 1;
		return finish(h, c, q, method, url, &rs, NULL);
	}
	if (framing_ambiguous(c)) {
		api_resp_init(&rs);
		api_problem(&rs, ERR_BAD_INPUT, "Content-Length", "conflicting Content-Length / "
			    "Transfer-Encoding headers");
		rs.close_connection = 1;
		return finish(h, c, q, method, url, &rs, NULL);
	}
	const char *cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND,
		MHD_HTTP_HEADER_CONTENT_LENGTH);
	unsigned long long n = cl ? strtoull(cl, NULL, 10) : 0;
	/* measured tests are uploads of their own size */
	int upload = !strcmp(method, "POST") && !strcmp(url, "/api/v1/tests");
	q->limit = upload && h->o.max_upload ? h->o.max_upload : h->o.max_body;
	if (n > q->limit)
		q->too_big = 1;
	int chunked = MHD_lookup_connection_value(c, MHD_HEADER_KIND,
		MHD_HTTP_HEADER_TRANSFER_ENCODING) != NULL;
	int has_body = n > 0 || chunked;
	api_resp_init(&rs);
	if (head_checks(c, q, method, url, upload, &rs) < 0) {
		if (!has_body)
			return finish(h, c, q, method, url, &rs, NULL);
		if (!chunked && n <= HTTP_DROP_SMALL && body_begin(h, q->k) == 0) {
			q->early = rs;  /* answered after the body is dropped */
			q->has_early = 1;
			return MHD_YES;
		}
		rs.close_connection = 1;
		return finish(h, c, q, method, url, &rs, NULL);
	}
	if (n > (unsigned long long)q->limit * HTTP_DRAIN_FACTOR || (upload && n > q->limit)) {
		/* Refuse before reading a byte of it. */
		api_problem(&rs, ERR_TOO_LARGE, "body", "the body is larger than %zu bytes", q->limit);
		return finish(h, c, q, method, url, &rs, NULL);
	}
	if (has_body && body_begin(h, q->k) < 0) {
		api_problem(&rs, ERR_UNAVAILABLE, "body", "%d connections are sending a request body "
			    "already (--max-body-conns); retry later", h->o.max_body_conns);
		rs.retry_after = 1;
		rs.close_connection = 1;
		return finish(h, c, q, method, url, &rs, NULL);
	}
	api_resp_release(&rs);
	return MHD_YES;
}

/* Append a piece of the body (past the limit it is counted, not kept). */
static void take_upload(struct request *q, const char *upload, size_t n)
{
	if (q->too_big || q->len + n > q->limit) {
		q->too_big = 1;
		return;
	}
	if (q->len + n + 1 > q->cap) {
		q->cap = (q->len + n + 1) * 2;
		if (q->cap > q->limit + 1)
			q->cap = q->limit + 1;
		q->body = xrealloc(q->body, q->cap);
	}
	memcpy(q->body + q->len, upload, n);
	q->len += n;
}

static void fill_request(struct MHD_Connection *c, struct request *q,
			 struct api_req *rq, const char *method, const char *url)
{
	memset(rq, 0, sizeof *rq);
	rq->method = method;
	rq->path = url;
	rq->body = q->body ? q->body : "";
	rq->body_len = q->len;
	if (q->body)
		q->body[q->len] = 0;
	rq->content_type = MHD_lookup_connection_value(c, MHD_HEADER_KIND,
						       MHD_HTTP_HEADER_CONTENT_TYPE);
	rq->if_none_match = MHD_lookup_connection_value(c, MHD_HEADER_KIND,
							MHD_HTTP_HEADER_IF_NONE_MATCH);
	rq->authorization = MHD_lookup_connection_value(c, MHD_HEADER_KIND,
							MHD_HTTP_HEADER_AUTHORIZATION);
	rq->host = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
	MHD_get_connection_values(c, MHD_GET_ARGUMENT_KIND, add_query, rq);
	rq->wake = wake;
	rq->wake_ud = q;
}

/* The answer of a request the pool worked on. */
static enum MHD_Result answer_parked(struct http_server *h, struct MHD_Connection *c,
				     struct request *q, const char *method,
				     const char *url)
{
	q->parked = 0;
	q->rs.finish(q->rs.pending, &q->rs);
	q->rs.pending = NULL;
	return finish(h, c, q, method, url, &q->rs, q->route);
}

/* Hand the request to the pool: suspend the connection until wake(),
 * unless the answer is ready already. */
static enum MHD_Result park(struct http_server *h, struct MHD_Connection *c,
			    struct request *q, const char *method, const char *url,
			    struct api_resp *rs, const char *route)
{
	q->rs = *rs;
	q->route = route;
	q->parked = 1;
	pthread_mutex_lock(&q->lock);
	if (!q->woken) {
		MHD_suspend_connection(c);
		q->suspended = 1;
	}
	int ready = q->woken;
	pthread_mutex_unlock(&q->lock);
	if (!ready)
		return MHD_YES;
	return answer_parked(h, c, q, method, url);
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c,
				  const char *url, const char *method,
				  const char *version, const char *upload,
				  size_t *upload_size, void **con_cls)
{
	struct http_server *h = cls;
	struct request *q = *con_cls;
	struct api_resp rs;
	struct api_req rq;
	const char *route = NULL;
	(void)version;

	if (!q)
		return begin(h, c, method, url, con_cls);
	if (q->answered) {
		*upload_size = 0;       /* discard what follows a 413 */
		return MHD_YES;
	}
	if (q->parked)          /* resumed: the pool is done with it */
		return answer_parked(h, c, q, method, url);
	if (*upload_size) {
		if (!q->has_early)
			take_upload(q, upload, *upload_size);
		body_add(h, q->k, *upload_size);
		*upload_size = 0;
		return MHD_YES;
	}
	body_end(h, q->k);
	if (q->has_early) {
		q->has_early = 0;
		return finish(h, c, q, method, url, &q->early, NULL);
	}
	api_resp_init(&rs);
	if (q->too_big) {
		api_problem(&rs, ERR_TOO_LARGE, "body", "the body is larger than %zu bytes", q->limit);
		return finish(h, c, q, method, url, &rs, NULL);
	}
	fill_request(c, q, &rq, method, url);
	if (rq.n_query > API_MAX_QUERY) {
		api_problem(&rs, ERR_BAD_INPUT, "query", "more than %d query parameters",
			    API_MAX_QUERY);
		return finish(h, c, q, method, url, &rs, NULL);
	}
	if (!api_dispatch(&rq, &rs, &route))
		static_serve(h->o.web_dir, &rq, &rs);
	if (rs.pending)
		return park(h, c, q, method, url, &rs, route);
	return finish(h, c, q, method, url, &rs, route);
}

static void on_completed(void *cls, struct MHD_Connection *c, void **con_cls,
			 enum MHD_RequestTerminationCode toe)
{
	struct http_server *h = cls;
	struct request *q = *con_cls;
	(void)toe;
	conn_mark(h, c, 0);
	if (q) {
		body_end(h, q->k);
		if (q->has_early)
			api_resp_release(&q->early);
		/* Never parked at this point: a suspended connection is not
		 * completed until it has been resumed and answered. */
		if (q->parked && q->rs.pending)
			q->rs.finish(q->rs.pending, &q->rs);
		api_resp_release(&q->rs);
		pthread_mutex_destroy(&q->lock);
		free(q->body);
		free(q);
		__atomic_sub_fetch(&h->active, 1, __ATOMIC_SEQ_CST);
	}
	*con_cls = NULL;
}

/* Percent-decoding as libmicrohttpd's own, except that %00 stays as it is:
 * a NUL would silently cut the path ("/index.html%00.png"). */
static size_t unescape(void *cls, struct MHD_Connection *c, char *s)
{
	char *w = s;
	(void)cls;
	(void)c;
	for (char *r = s; *r; r++) {
		int hi, lo;
		if (r[0] == '%' && (hi = hexval(r[1])) >= 0 && (lo = hexval(r[2])) >= 0 &&
		    (hi || lo)) {
			*w++ = (char)(hi * 16 + lo);
			r += 2;
		} else {
			*w++ = *r;
		}
	}
	*w = 0;
	return w - s;
}

/* The upload workers (api_offload): a few threads and a bounded queue,
 * so the analysis of an upload (inflating, parsing, filtering) never runs
 * on a network thread.  One set per process, as api_offload is. */
struct offload_task {
	void (*work)(void *arg);
	void *arg;
	void (*wake)(void *ud);
	void *wake_ud;
	struct offload_task *next;
};

#define OFFLOAD_MAX_THREADS 64

static struct {
	pthread_mutex_t lock;
	pthread_cond_t cond;
	struct offload_task *head, *tail;
	int n, cap, stopping, threads;
	pthread_t th[OFFLOAD_MAX_THREADS];
} off = { PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, NULL, NULL, 0, 0, 0, 0, {0} };

static void *offload_worker(void *arg)
{
	(void)arg;
	pthread_mutex_lock(&off.lock);
	for (;;) {
		while (!off.head && !off.stopping)
			pthread_cond_wait(&off.cond, &off.lock);
		struct offload_task *t = off.head;
		if (!t)
			break;          /* stopping, and nothing is left */
		off.head = t->next;
		if (!off.head)
			off.tail = NULL;
		pthread_mutex_unlock(&off.lock);
		t->work(t->arg);
		t->wake(t->wake_ud);
		free(t);
		pthread_mutex_lock(&off.lock);
		off.n--;
	}
	pthread_mutex_unlock(&off.lock);
	return NULL;
}

static int offload_submit(void (*work)(void *arg), void *arg, void (*wake)(void *ud),
			  void *wake_ud, struct err *e)
{
	pthread_mutex_lock(&off.lock);
	if (off.stopping) {
		pthread_mutex_unlock(&off.lock);
		return err_set(e, ERR_UNAVAILABLE, "the daemon is shutting down");
	}
	if (off.n >= off.cap) {
		pthread_mutex_unlock(&off.lock);
		return err_set(e, ERR_BUSY, "%d uploads are being analysed or waiting for it "
			       "already; retry later", off.cap);
	}
	struct offload_task *t = xcalloc(1, sizeof *t);
	*t = (struct offload_task){work, arg, wake, wake_ud, NULL};
	if (off.tail)
		off.tail->next = t;
	else
		off.head = t;
	off.tail = t;
	off.n++;
	pthread_cond_signal(&off.cond);
	pthread_mutex_unlock(&off.lock);
	return 0;
}

static void offload_start(int threads)
{
	if (threads < 1)
		threads = 1;
	if (threads > OFFLOAD_MAX_THREADS)
		threads = OFFLOAD_MAX_THREADS;
	off.stopping = 0;
	off.cap = 8 * threads;          /* waiting and running */
	for (off.threads = 0; off.threads < threads; off.threads++)
		if (pthread_create(&off.th[off.threads], NULL, offload_worker, NULL))
			break;
	if (off.threads)
		api_offload = offload_submit;
}

/* The queued work is done first: each is bounded by the upload budgets. */
static void offload_stop(void)
{
	pthread_mutex_lock(&off.lock);
	off.stopping = 1;
	pthread_cond_broadcast(&off.cond);
	pthread_mutex_unlock(&off.lock);
	for (int i = 0; i < off.threads; i++)
		pthread_join(off.th[i], NULL);
	off.threads = 0;
	api_offload = NULL;
}

static int parse_listen(const char *s, struct sockaddr_storage *ss, int *v6,
			struct err *e)
{
	char host[128];
	const char *colon;
	memset(ss, 0, sizeof *ss);
	if (s[0] == '[') {
		const char *end = strchr(s, ']');
		if (!end || end[1] != ':' || (size_t)(end - s - 1) >= sizeof host)
			return err_set(e, ERR_BAD_INPUT, "--listen: expected [ADDR]:PORT, got '%s'", s);
		memcpy(host, s + 1, end - s - 1);
		host[end - s - 1] = 0;
		colon = end + 1;
	} else {
		colon = strrchr(s, ':');
		if (!colon || (size_t)(colon - s) >= sizeof host)
			return err_set(e, ERR_BAD_INPUT, "--listen: expected ADDR:PORT, got '%s'", s);
		memcpy(host, s, colon - s);
		host[colon - s] = 0;
	}
	char *end;
	long port = strtol(colon + 1, &end, 10);
	if (!colon[1] || *end || port < 0 || port > 65535)
		return err_set(e, ERR_BAD_INPUT, "--listen: bad port in '%s'", s);
	struct sockaddr_in *a4 = (struct sockaddr_in *)ss;
	struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)ss;
	if (inet_pton(AF_INET, host[0] ? host : "127.0.0.1", &a4->sin_addr) == 1) {
		a4->sin_family = AF_INET;
		a4->sin_port = htons((unsigned short)port);
		*v6 = 0;
	} else if (inet_pton(AF_INET6, host, &a6->sin6_addr) == 1) {
		a6->sin6_family = AF_INET6;
		a6->sin6_port = htons((unsigned short)port);
		*v6 = 1;
	} else {
		return err_set(e, ERR_BAD_INPUT, "--listen: '%s' is not a numeric address", host);
	}
	return 0;
}

struct http_server *http_start(const struct http_opts *o, struct err *e)
{
	struct sockaddr_storage ss;
	int v6 = 0;

	if (parse_listen(o->listen, &ss, &v6, e) < 0)
		return NULL;
	struct http_server *h = xcalloc(1, sizeof *h);
	h->o = *o;
	if (h->o.body_timeout_s <= 0)
		h->o.body_timeout_s = 30;
	if (h->o.body_min_rate <= 0)
		h->o.body_min_rate = 64 * 1024;
	if (h->o.max_body_conns <= 0)
		h->o.max_body_conns = 128;
	pthread_mutex_init(&h->conn_lock, NULL);
	h->conns.next = h->conns.prev = &h->conns;
	unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL |
		MHD_ALLOW_SUSPEND_RESUME | MHD_USE_ERROR_LOG | (v6 ? MHD_USE_IPv6 : 0);
	h->d = MHD_start_daemon(flags, 0, NULL, NULL, on_request, h,
		MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss,
		MHD_OPTION_THREAD_POOL_SIZE, (unsigned int)(o->threads > 0 ? o->threads : 1),
		MHD_OPTION_CONNECTION_TIMEOUT, (unsigned int)o->timeout_s,
		MHD_OPTION_CONNECTION_LIMIT, (unsigned int)o->max_conns,
		MHD_OPTION_PER_IP_CONNECTION_LIMIT, (unsigned int)o->max_conns_per_ip,
		MHD_OPTION_NOTIFY_CONNECTION, on_connection, h,
		MHD_OPTION_STRICT_FOR_CLIENT, (int)1,
		MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned int)1024,
		MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)HTTP_POOL_BYTES,
		MHD_OPTION_NOTIFY_COMPLETED, on_completed, h,
		MHD_OPTION_UNESCAPE_CALLBACK, unescape, NULL,
		MHD_OPTION_END);
	if (!h->d) {
		err_set(e, ERR_UNAVAILABLE, "cannot listen on %s (address in use or not local?)",
			o->listen);
		free(h);
		return NULL;
	}
	const union MHD_DaemonInfo *info =
		MHD_get_daemon_info(h->d, MHD_DAEMON_INFO_BIND_PORT);
	h->port = info ? info->port : 0;
	if (pthread_create(&h->reaper, NULL, reaper, h) == 0)
		h->reaper_started = 1;
	offload_start(o->upload_workers > 0 ? o->upload_workers : 2);
	return h;
}

int http_port(const struct http_server *h)
{
	return h->port;
}

void http_quiesce(struct http_server *h)
{
	MHD_socket s = MHD_quiesce_daemon(h->d);
	if (s != MHD_INVALID_SOCKET)
		close(s);
}

int http_drain(struct http_server *h, double seconds)
{
	for (double w = 0; w < seconds; w += 0.01) {
		if (__atomic_load_n(&h->active, __ATOMIC_SEQ_CST) <= 0)
			return 0;
		struct timespec t = {0, 10000000L};
		nanosleep(&t, NULL);
	}
	return __atomic_load_n(&h->active, __ATOMIC_SEQ_CST);
}

long http_connections(struct http_server *h, long *reaped)
{
	pthread_mutex_lock(&h->conn_lock);
	long n = h->n_conns;
	if (reaped)
		*reaped = h->n_reaped;
	pthread_mutex_unlock(&h->conn_lock);
	return n;
}

void http_stop(struct http_server *h)
{
	if (!h)
		return;
	if (h->reaper_started) {
		pthread_mutex_lock(&h->conn_lock);
		h->stopping = 1;
		pthread_mutex_unlock(&h->conn_lock);
		pthread_join(h->reaper, NULL);
	}
	offload_stop();
	MHD_stop_daemon(h->d);
	pthread_mutex_destroy(&h->conn_lock);
	free(h);
}
