/*
 * This file contains the host's side of a job kind (job.h): decode, run,
 * encode in that order, and a study's checkpoint bytes carried as base64
 * in the stored JSON.
 */
#include <stdlib.h>
#include <string.h>
#include <nettle/base64.h>
#include "job.h"

#define JOB_CHECKPOINT_VERSION 2

/* The bytes of a checkpoint of tag stored by job_checkpoint_json, or
 * NULL (not one, another tag or version, corrupt). */
static unsigned char *checkpoint_bytes(json_t *j, const char *tag, size_t *len)
{
	const char *t, *b64;
	struct base64_decode_ctx d;
	unsigned char *out;
	size_t n;

	if (!json_is_object(j) ||
	    json_integer_value(json_object_get(j, "checkpoint")) != JOB_CHECKPOINT_VERSION)
		return NULL;
	t = json_string_value(json_object_get(j, "study"));
	b64 = json_string_value(json_object_get(j, "state"));
	if (!t || !b64 || strcmp(t, tag))
		return NULL;
	n = strlen(b64);
	*len = BASE64_DECODE_LENGTH(n) + 1;
	out = xmalloc(*len);
	base64_decode_init(&d);
	if (!base64_decode_update(&d, len, out, n, b64) || !base64_decode_final(&d)) {
		free(out);
		return NULL;
	}
	return out;
}

int job_run_init(struct job_run *r, const struct job_kind *k, json_t *canonical,
		 json_t *resume, struct err *e)
{
	memset(r, 0, sizeof *r);
	r->kind = k;
	if (!(r->problem = k->decode(canonical, e)))
		return -1;
	r->tag = k->tag ? k->tag(r->problem) : k->kind;
	if (resume)
		r->resume = checkpoint_bytes(resume, r->tag, &r->resume_len);
	return 0;
}

json_t *job_run_go(struct job_run *r, struct study_ctx *c, struct err *e)
{
	json_t *out = NULL;
	void *res;

	c->resume = r->resume;
	c->resume_len = r->resume ? r->resume_len : 0;
	if (c->workers < 1)
		c->workers = 1;
	if ((res = r->kind->run(r->problem, c, e)))
		out = r->kind->encode(r->problem, res, e);
	r->kind->free(NULL, res);
	return out;
}

json_t *job_run_snapshot(const struct job_run *r, const void *snapshot)
{
	if (!snapshot || !r->kind->snapshot)
		return NULL;
	return r->kind->snapshot(r->problem, snapshot);
}

json_t *job_checkpoint_json(const struct job_run *r, const void *state, size_t len)
{
	char *b64 = xmalloc(BASE64_ENCODE_RAW_LENGTH(len) + 1);
	json_t *j;

	base64_encode_raw(b64, len, state);
	b64[BASE64_ENCODE_RAW_LENGTH(len)] = 0;
	j = json_pack("{s:i, s:s, s:s}", "checkpoint", JOB_CHECKPOINT_VERSION,
		      "study", r->tag, "state", b64);
	free(b64);
	return j;
}

void job_run_release(struct job_run *r)
{
	if (r->kind && r->problem)
		r->kind->free(r->problem, NULL);
	free(r->resume);
	memset(r, 0, sizeof *r);
}
