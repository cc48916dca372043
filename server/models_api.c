/*
 * This file contains GET /api/v1/models: the registry as JSON.  The
 * table is fixed for the life of the process, so the text and its ETag
 * are built once.
 */
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <nettle/sha2.h>
#include "api.h"
#include "../api/scenario.h"

static char *text;
static size_t text_len;
static char etag[48];
static pthread_once_t once = PTHREAD_ONCE_INIT;

static void build(void)
{
	struct sha256_ctx h;
	unsigned char dg[SHA256_DIGEST_SIZE];
	json_t *j = models_encode();
	json_t *wrap = json_is_array(j) ? json_pack("{s:o}", "models", j) : j;

	text = json_dump_exact(wrap, JSON_COMPACT);
	json_decref(wrap);
	text_len = strlen(text);
	sha256_init(&h);
	sha256_update(&h, text_len, (const unsigned char *)text);
	sha256_digest(&h, sizeof dg, dg);
	char *p = etag;
	*p++ = '"';
	for (int i = 0; i < 16; i++)
		p += sprintf(p, "%02x", dg[i]);
	*p++ = '"';
	*p = 0;
}

void models_list(const struct api_req *rq, struct api_resp *rs)
{
	pthread_once(&once, build);
	snprintf(rs->etag, sizeof rs->etag, "%s", etag);
	rs->cache_control = "public, max-age=300";
	if (api_etag_match(rq, etag)) {
		rs->status = HTTP_NOT_MODIFIED;
		return;
	}
	api_text(rs, HTTP_OK, "application/json", xstrdup(text), text_len);
}
