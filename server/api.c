/*
 * This file contains the helpers every handler shares: problem+json
 * errors, JSON bodies, query parameters, ETags and ids.  The dispatcher
 * over the route table is api/dispatch.c (so the handlers, which use
 * these, and the dispatcher, which calls the handlers, form no cycle).
 */
#include <ctype.h>
#include <math.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "api.h"
#include "../api/scenario.h"

void api_resp_init(struct api_resp *rs)
{
	memset(rs, 0, sizeof *rs);
	rs->cache = -1;
}

void api_resp_release(struct api_resp *rs)
{
	free(rs->body);
	rs->body = NULL;
	if (rs->stream && rs->stream_free)
		rs->stream_free(rs->stream);
	rs->stream = NULL;
	rs->stream_read = NULL;
}

void api_stream(struct api_resp *rs, int status, const char *type,
		long (*read)(void *stream, char *buf, size_t max),
		void (*free_fn)(void *stream), void *stream)
{
	free(rs->body);
	rs->body = NULL;
	rs->len = 0;
	rs->status = status;
	rs->content_type = type;
	rs->stream_read = read;
	rs->stream_free = free_fn;
	rs->stream = stream;
}

static const char *status_title(int status)
{
	switch (status) {
	case ERR_BAD_INPUT: return "Bad Request";
	case ERR_UNAUTHORIZED: return "Unauthorized";
	case ERR_FORBIDDEN: return "Forbidden";
	case ERR_NOT_FOUND: return "Not Found";
	case ERR_METHOD: return "Method Not Allowed";
	case ERR_CONFLICT: return "Conflict";
	case ERR_TOO_LARGE: return "Content Too Large";
	case ERR_MEDIA_TYPE: return "Unsupported Media Type";
	case ERR_MISDIRECTED: return "Misdirected Request";
	case ERR_UNUSABLE: return "Unprocessable Content";
	case ERR_BUSY: return "Too Many Requests";
	case ERR_HEADERS_TOO_LARGE: return "Request Header Fields Too Large";
	case ERR_NOT_IMPLEMENTED: return "Not Implemented";
	case ERR_UNAVAILABLE: return "Service Unavailable";
	case ERR_STORAGE_FULL: return "Insufficient Storage";
	default: return status >= ERR_INTERNAL ? "Internal Server Error" : "Error";
	}
}

static void problem(struct api_resp *rs, int status, const char *field,
		    const char *detail)
{
	json_t *j = json_object();
	char type[64];
	snprintf(type, sizeof type, "https://crashpulse.invalid/problems/%d", status);
	json_object_set_new(j, "type", json_string(type));
	json_object_set_new(j, "title", json_string(status_title(status)));
	json_object_set_new(j, "status", json_integer(status));
	/* detail may hold bytes from the request: keep it valid UTF-8. */
	json_t *dj = json_string(detail);
	if (!dj)
		dj = json_string("(the detail held invalid UTF-8)");
	json_object_set_new(j, "detail", dj);
	if (field && *field) {
		json_t *fj = json_string(field);
		json_object_set_new(j, "field", fj ? fj : json_string("?"));
	}
	api_json(rs, status, j);
	rs->content_type = "application/problem+json";
	rs->cache_control = "no-store";
}

void api_problem(struct api_resp *rs, int status, const char *field,
		 const char *fmt, ...)
{
	char detail[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(detail, sizeof detail, fmt, ap);
	va_end(ap);
	problem(rs, status, field, detail);
}

void api_problem_err(struct api_resp *rs, const struct err *e)
{
	int st = ERR_IS_STATUS(e->status) ? e->status : ERR_INTERNAL;
	problem(rs, st, e->field, e->msg[0] ? e->msg : status_title(st));
}

void api_json(struct api_resp *rs, int status, json_t *j)
{
	char *s = json_dump_exact(j, JSON_COMPACT);
	json_decref(j);
	api_text(rs, status, "application/json", s, strlen(s));
}

void api_text(struct api_resp *rs, int status, const char *type, char *text,
	      size_t len)
{
	free(rs->body);
	rs->status = status;
	rs->body = text;
	rs->len = len;
	rs->content_type = type;
}

int api_require_json(const struct api_req *rq, struct api_resp *rs)
{
	const char *ct = rq->content_type;
	size_t n = strlen("application/json");
	if (ct) {
		while (*ct == ' ')
			ct++;
		if (strncasecmp(ct, "application/json", n) == 0 &&
		    (ct[n] == 0 || ct[n] == ';' || ct[n] == ' '))
			return 0;
	}
	api_problem(rs, ERR_MEDIA_TYPE, "Content-Type", "the body must be application/json, "
		    "got '%s'", rq->content_type ? rq->content_type : "(none)");
	return -1;
}

json_t *api_body_object(const struct api_req *rq, struct api_resp *rs)
{
	struct err e;
	err_clear(&e);
	if (rq->body_len == 0) {
		api_problem(rs, ERR_BAD_INPUT, "body", "the request body is empty");
		return NULL;
	}
	if (memchr(rq->body, 0, rq->body_len)) {
		api_problem(rs, ERR_BAD_INPUT, "body", "the body contains a NUL byte");
		return NULL;
	}
	json_t *j = json_parse_bounded(rq->body, rq->body_len, JSON_MAX_DEPTH, &e);
	if (!j) {
		if (!e.field[0])
			snprintf(e.field, sizeof e.field, "body");
		if (e.status != ERR_TOO_LARGE)
			e.status = ERR_BAD_INPUT;
		api_problem_err(rs, &e);
		return NULL;
	}
	if (!json_is_object(j)) {
		json_decref(j);
		api_problem(rs, ERR_BAD_INPUT, "body", "the body must be a JSON object");
		return NULL;
	}
	return j;
}

const char *api_query(const struct api_req *rq, const char *key)
{
	for (int i = 0; i < rq->n_query; i++)
		if (strcmp(rq->query[i].key, key) == 0)
			return rq->query[i].value ? rq->query[i].value : "";
	return NULL;
}

int api_query_long(const struct api_req *rq, struct api_resp *rs,
		   const char *key, long def, long lo, long hi, long *out)
{
	const char *v = api_query(rq, key);
	char *end;
	if (!v) {
		*out = def;
		return 0;
	}
	errno = 0;
	long x = strtol(v, &end, 10);
	if (!*v || *end || errno || x < lo || x > hi) {
		api_problem(rs, ERR_BAD_INPUT, key, "'%s' must be an integer in [%ld, %ld]",
			    key, lo, hi);
		return -1;
	}
	*out = x;
	return 0;
}

int api_query_page(const struct api_req *rq, struct api_resp *rs,
		   const char *const *allowed, long *limit, long *offset)
{
	if (api_query_only(rq, rs, allowed) < 0 ||
	    api_query_long(rq, rs, "limit", 50, 1, 1000, limit) < 0 ||
	    api_query_long(rq, rs, "offset", 0, 0, 1000000000L, offset) < 0)
		return -1;
	return 0;
}

void api_page(struct api_resp *rs, json_t *items, long total, long limit,
	      long offset)
{
	api_json(rs, HTTP_OK, json_pack("{s:o, s:I, s:I, s:I}", "items", items,
				    "total", (json_int_t)total,
				    "limit", (json_int_t)limit,
				    "offset", (json_int_t)offset));
	rs->cache_control = "no-cache";
}

int api_query_only(const struct api_req *rq, struct api_resp *rs,
		   const char *const *allowed)
{
	for (int i = 0; i < rq->n_query; i++) {
		int ok = 0;
		for (int k = 0; allowed && allowed[k]; k++)
			if (strcmp(rq->query[i].key, allowed[k]) == 0)
				ok = 1;
		if (!ok) {
			api_problem(rs, ERR_BAD_INPUT, rq->query[i].key,
				    "unknown query parameter '%s'", rq->query[i].key);
			return -1;
		}
	}
	return 0;
}

int api_etag_match(const struct api_req *rq, const char *etag)
{
	const char *h = rq->if_none_match;
	size_t n = strlen(etag);
	if (!h || !n)
		return 0;
	while (*h) {
		while (*h == ' ' || *h == ',')
			h++;
		if (*h == '*')
			return 1;
		if (strncmp(h, "W/", 2) == 0)
			h += 2;
		if (strncmp(h, etag, n) == 0 && (h[n] == 0 || h[n] == ',' ||
						 h[n] == ' '))
			return 1;
		while (*h && *h != ',')
			h++;
	}
	return 0;
}

int api_is_id(const char *s)
{
	int n = 0;
	for (; s[n]; n++)
		if (!isdigit((unsigned char)s[n]) && !(s[n] >= 'a' && s[n] <= 'f'))
			return 0;
	return n == 64;
}

json_t *api_time_json(double t, int digits)
{
	char buf[48];
	time_t s = (time_t)t;
	struct tm tm;

	gmtime_r(&s, &tm);
	size_t n = strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
	snprintf(buf + n, sizeof buf - n, ".%0*dZ", digits,
		 (int)((t - floor(t)) * pow(10, digits)));
	return json_string(buf);
}

int api_url_escape(const char *s, char *out, size_t size)
{
	static const char hex[] = "0123456789ABCDEF";
	size_t n = 0;

	for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
		int keep = (*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') ||
			   (*p >= '0' && *p <= '9') || strchr("-._~", *p);
		if (n + (keep ? 1 : 3) >= size)
			return -1;
		if (keep) {
			out[n++] = (char)*p;
		} else {
			out[n++] = '%';
			out[n++] = hex[*p >> 4];
			out[n++] = hex[*p & 15];
		}
	}
	out[n] = 0;
	return 0;
}
