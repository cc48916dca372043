/*
 * This file contains the dispatcher over the route table (api.h's
 * api_dispatch): the access rules first, then the first route whose
 * pattern and method match; 405 with Allow, or 404 under /api/.
 */
#include <stdio.h>
#include <string.h>
#include "api.h"

/* Segment-wise match; {name} takes one non-empty segment. */
static int match(const char *pat, const char *path, struct api_req *rq)
{
	int np = 0;
	while (*pat && *path) {
		if (*pat != '/' || *path != '/')
			return 0;
		pat++;
		path++;
		const char *pe = strchr(pat, '/'), *se = strchr(path, '/');
		size_t pl = pe ? (size_t)(pe - pat) : strlen(pat);
		size_t sl = se ? (size_t)(se - path) : strlen(path);
		if (pl > 1 && pat[0] == '{') {
			if (sl == 0 || sl >= sizeof rq->params[0] || np == API_MAX_PARAMS)
				return 0;
			memcpy(rq->params[np], path, sl);
			rq->params[np][sl] = 0;
			np++;
		} else if (pl != sl || memcmp(pat, path, pl) != 0) {
			return 0;
		}
		pat += pl;
		path += sl;
	}
	if (*pat || *path)
		return 0;
	rq->n_params = np;
	return 1;
}

int api_dispatch(struct api_req *rq, struct api_resp *rs, const char **route)
{
	const char *m = strcmp(rq->method, "HEAD") == 0 ? "GET" : rq->method;
	int any = 0;

	*route = NULL;
	rs->allow[0] = 0;
	if (api_access_check(rq, rs) < 0)
		return 1;
	for (const struct api_route *r = api_routes; r->method; r++) {
		if (!match(r->pattern, rq->path, rq))
			continue;
		if (strcmp(r->method, m) == 0) {
			*route = r->pattern;
			r->handler(rq, rs);
			return 1;
		}
		if (!any)
			*route = r->pattern;
		any = 1;
		size_t l = strlen(rs->allow);
		snprintf(rs->allow + l, sizeof rs->allow - l, "%s%s", l ? ", " : "",
			 r->method);
		if (strcmp(r->method, "GET") == 0 && l + 12 < sizeof rs->allow) {
			l = strlen(rs->allow);
			snprintf(rs->allow + l, sizeof rs->allow - l, ", HEAD");
		}
	}
	if (any) {
		api_problem(rs, ERR_METHOD, NULL, "method %s is not allowed on '%s'",
			    rq->method, rq->path);
		return 1;
	}
	if (strncmp(rq->path, "/api/", 5) == 0 || strcmp(rq->path, "/api") == 0) {
		api_problem(rs, ERR_NOT_FOUND, NULL, "no such resource: '%s'", rq->path);
		return 1;
	}
	return 0;
}

