/*
 * This file contains the static file server for web/.  The URL path has
 * already been percent-decoded by the HTTP layer, so "%2e%2e" and "%2f"
 * arrive here as ".." and "/" and are refused like the plain ones.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "static.h"

#define STATIC_MAX_FILE (64u << 20)

static const struct {
	const char *ext, *type;
} types[] = {
	{".html", "text/html; charset=utf-8"},
	{".js", "text/javascript; charset=utf-8"},
	{".mjs", "text/javascript; charset=utf-8"},
	{".css", "text/css; charset=utf-8"},
	{".json", "application/json"},
	{".map", "application/json"},
	{".svg", "image/svg+xml"},
	{".png", "image/png"},
	{".jpg", "image/jpeg"},
	{".ico", "image/x-icon"},
	{".woff2", "font/woff2"},
	{".txt", "text/plain; charset=utf-8"},
	{".csv", "text/csv; charset=utf-8"},
	{".wasm", "application/wasm"},
};

static const char *type_of(const char *path)
{
	const char *dot = strrchr(path, '.');
	if (dot && !strchr(dot, '/'))
		for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
			if (strcasecmp(dot, types[i].ext) == 0)
				return types[i].type;
	return "application/octet-stream";
}

/* Each segment must be a plain name: no "", ".", "..", no leading dot. */
static int path_ok(const char *p)
{
	if (p[0] != '/' || strchr(p, '\\') || strlen(p) > 512)
		return 0;
	for (const char *s = p; *s; s++)
		if ((unsigned char)*s < 0x20 || *s == 0x7f)
			return 0;
	const char *seg = p + 1;
	while (*seg) {
		const char *end = strchr(seg, '/');
		size_t n = end ? (size_t)(end - seg) : strlen(seg);
		if (n == 0 && end)
			return 0;              /* "//" */
		if (n > 0 && seg[0] == '.')
			return 0;              /* ".", "..", dotfiles */
		if (!end)
			break;
		seg = end + 1;
	}
	return 1;
}

static void not_found(struct api_resp *rs, const char *path)
{
	api_problem(rs, ERR_NOT_FOUND, NULL, "no such file: '%s'", path);
}

void static_serve(const char *root, const struct api_req *rq,
		  struct api_resp *rs)
{
	char rel[600], full[PATH_MAX], real_root[PATH_MAX], real[PATH_MAX];
	struct stat stt;
	int fd = -1;
	char *buf = NULL;

	if (strcmp(rq->method, "GET") && strcmp(rq->method, "HEAD")) {
		snprintf(rs->allow, sizeof rs->allow, "GET, HEAD");
		api_problem(rs, ERR_METHOD, NULL, "method %s is not allowed on '%s'",
			    rq->method, rq->path);
		return;
	}
	if (!root || !path_ok(rq->path)) {
		not_found(rs, rq->path);
		return;
	}
	snprintf(rel, sizeof rel, "%s%s", rq->path,
		 rq->path[strlen(rq->path) - 1] == '/' ? "index.html" : "");
	if (snprintf(full, sizeof full, "%s%s", root, rel) >= (int)sizeof full ||
	    !realpath(root, real_root) || !realpath(full, real)) {
		not_found(rs, rq->path);
		return;
	}
	size_t rl = strlen(real_root);
	if (strncmp(real, real_root, rl) != 0 || (real[rl] != '/' && real[rl] != 0)) {
		not_found(rs, rq->path);
		return;
	}
	if ((fd = open(real, O_RDONLY | O_CLOEXEC)) < 0 || fstat(fd, &stt) < 0 ||
	    !S_ISREG(stt.st_mode) || stt.st_size > STATIC_MAX_FILE) {
		if (fd >= 0)
			close(fd);
		not_found(rs, rq->path);
		return;
	}
	snprintf(rs->etag, sizeof rs->etag, "\"%lx-%lx\"",
		 (unsigned long)stt.st_mtime, (unsigned long)stt.st_size);
	/* Vendored libraries never change under the same name; the page and
	 * the app are revalidated (cheaply, by ETag) on every load. */
	rs->cache_control = strstr(rel, "/vendor/") ? "public, max-age=86400"
		: "no-cache";
	if (api_etag_match(rq, rs->etag)) {
		close(fd);
		rs->status = HTTP_NOT_MODIFIED;
		return;
	}
	size_t n = stt.st_size, got = 0;
	buf = xmalloc(n + 1);
	while (got < n) {
		ssize_t r = read(fd, buf + got, n - got);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0)
			break;
		got += r;
	}
	close(fd);
	if (got != n) {
		free(buf);
		api_problem(rs, ERR_INTERNAL, NULL, "reading '%s' failed", rq->path);
		return;
	}
	buf[n] = 0;
	api_text(rs, HTTP_OK, type_of(real), buf, n);
}
