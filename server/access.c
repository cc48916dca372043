/*
 * This file contains the access rules of the daemon (api.h, struct
 * api_access): the Host check against DNS rebinding and the bearer token
 * on writes and job routes.
 */
#include <arpa/inet.h>
#include <ctype.h>
#include <string.h>
#include <strings.h>
#include "api.h"

struct api_access api_access = { .listen_host = "127.0.0.1", .listen_loopback = 1 };

int api_token_equal(const char *a, const char *b)
{
	size_t la = strlen(a), lb = strlen(b), n = la > lb ? la : lb;
	unsigned char d = la != lb;

	for (size_t i = 0; i < n; i++)
		d |= (unsigned char)((i < la ? a[i] : 0) ^ (i < lb ? b[i] : 0));
	return d == 0;
}

/* The name part of a Host header, lower-cased, in out: "[::1]:8080" ->
 * "::1", "Crash.Example.:80" -> "crash.example" (one trailing dot is the
 * same name).  A port must be all digits; anything else after the name
 * or the bracket ("[::1]evil.example", "a:b:c") is not a host. */
static int host_name(const char *h, char *out, size_t n)
{
	const char *name = h, *end, *port;

	if (h[0] == '[') {
		name = h + 1;
		end = strchr(name, ']');
		if (!end)
			return -1;
		port = end + 1;
	} else {
		end = strchr(h, ':');
		if (!end)
			end = h + strlen(h);
		port = end;
	}
	if (*port == ':') {
		port++;
		if (!*port || strlen(port) > 5)
			return -1;
		for (const char *c = port; *c; c++)
			if (!isdigit((unsigned char)*c))
				return -1;
	} else if (*port) {
		return -1;
	}
	size_t l = (size_t)(end - name);
	if (h[0] != '[' && l > 1 && name[l - 1] == '.')
		l--;
	if (l == 0 || l >= n)
		return -1;
	for (size_t i = 0; i < l; i++)
		out[i] = (char)tolower((unsigned char)name[i]);
	out[l] = 0;
	return 0;
}

/* 4 or 6 for an IP literal (parsed as an address, never by its prefix:
 * "127.evil.example" is a name), else 0; the address in addr. */
static int ip_literal(const char *h, unsigned char addr[16])
{
	if (inet_pton(AF_INET, h, addr) == 1)
		return 4;
	if (inet_pton(AF_INET6, h, addr) == 1)
		return 6;
	return 0;
}

static int is_loopback_host(const char *h)
{
	static const unsigned char v6_loop[16] = { [15] = 1 };
	unsigned char a[16];
	int v = ip_literal(h, a);

	if (v == 4)
		return a[0] == 127;
	if (v == 6)
		return !memcmp(a, v6_loop, 16);
	return !strcmp(h, "localhost");
}

/* A Host name (host_name: its one trailing dot already dropped) equals a
 * configured name: whole, case-insensitively, the name's one trailing dot
 * ignored too. */
static int same_host(const char *h, const char *name)
{
	size_t lh = strlen(h), ln = strlen(name);

	if (ln > 1 && name[ln - 1] == '.')
		ln--;
	return lh == ln && !strncasecmp(h, name, lh);
}

static int host_allowed(const char *header)
{
	char h[256];
	unsigned char a[16];

	if (!header)            /* HTTP/1.0: no Host, no rebinding */
		return 1;
	if (host_name(header, h, sizeof h) < 0)
		return 0;
	for (const char *const *n = api_access.allow_hosts; n && *n; n++)
		if (same_host(h, *n))
			return 1;
	if (api_access.listen_host && same_host(h, api_access.listen_host))
		return 1;
	if (api_access.listen_loopback && is_loopback_host(h))
		return 1;
	return api_access.listen_any && (ip_literal(h, a) || !strcmp(h, "localhost"));
}

static int needs_token(const struct api_req *rq)
{
	int read = !strcmp(rq->method, "GET") || !strcmp(rq->method, "HEAD");

	if (!api_access.token || !strcmp(rq->path, "/healthz"))
		return 0;
	if (!read || !strncmp(rq->path, "/api/v1/jobs", 12))
		return 1;
	return api_access.token_reads &&
	       (!strncmp(rq->path, "/api/", 5) || !strcmp(rq->path, "/metrics"));
}

int api_access_check(const struct api_req *rq, struct api_resp *rs)
{
	const char *a = rq->authorization;

	if (!host_allowed(rq->host)) {
		api_problem(rs, ERR_MISDIRECTED, "Host", "this server does not answer for host '%.100s' "
			    "(start it with --allow-host NAME to allow a name)", rq->host);
		return -1;
	}
	if (!needs_token(rq))
		return 0;
	if (a && !strncasecmp(a, "Bearer ", 7) && api_token_equal(a + 7, api_access.token))
		return 0;
	api_problem(rs, ERR_UNAUTHORIZED, "Authorization", a ? "the bearer token is not valid"
		    : "this route needs 'Authorization: Bearer TOKEN' (the daemon's --token-file)");
	rs->www_authenticate = 1;
	return -1;
}
