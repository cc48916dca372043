/*
 * static.h - serve the files of the web front end (web/) with their
 * content type and caching headers.  Paths are checked before any file
 * is opened: no "..", no backslash, no hidden files, and the resolved
 * path must stay under the root (symlinks included).
 */
#ifndef CRASHPULSE_STATIC_H
#define CRASHPULSE_STATIC_H

#include "api.h"

/* Answer GET path from root into rs (200, 304, 404 or 405). */
void static_serve(const char *root, const struct api_req *rq,
		  struct api_resp *rs);

#endif
