/*
 * This file contains the bridge between job contexts and study contexts
 * (job_study.h): progress with its snapshot encoded, the cancellation poll
 * passed through, and checkpoint bytes carried as base64 in JSON.
 */
#include <stdlib.h>
#include <string.h>
#include <nettle/base64.h>
#include "job_study.h"

#define JOB_STUDY_CHECKPOINT 2

static void js_progress(void *ud, const struct study_progress *p)
{
	struct job_study *js = ud;
	struct job_progress jp;
	json_t *snap = NULL;

	if (!js->jc->progress)
		return;
	memset(&jp, 0, sizeof(jp));
	jp.done = p->done;
	jp.planned = p->planned;
	jp.generation = p->generation;
	jp.stage = p->stage;
	jp.n_stages = p->n_stages;
	jp.elapsed_s = p->elapsed_s;
	jp.eta_s = p->eta_s;
	if (p->snapshot && js->snapshot_json)
		snap = js->snapshot_json(p->snapshot, js->arg);
	jp.snapshot = snap;
	js->jc->progress(js->jc, &jp);
	json_decref(snap);
}

static int js_cancelled(void *ud)
{
	struct job_study *js = ud;
	return js->jc->cancelled && js->jc->cancelled(js->jc);
}

static void js_checkpoint(void *ud, const void *state, size_t len)
{
	struct job_study *js = ud;
	char *b64 = xmalloc(BASE64_ENCODE_RAW_LENGTH(len) + 1);

	base64_encode_raw(b64, len, state);
	b64[BASE64_ENCODE_RAW_LENGTH(len)] = 0;
	json_t *j = json_pack("{s:i, s:s, s:s}", "checkpoint", JOB_STUDY_CHECKPOINT,
			      "study", js->tag, "state", b64);
	free(b64);
	js->jc->checkpoint(js->jc, j);
	json_decref(j);
}

/* The resume bytes of a checkpoint written by js_checkpoint, or NULL. */
static void load_resume(struct job_study *js)
{
	json_t *r = js->jc->resume;
	const char *tag, *b64;
	struct base64_decode_ctx d;
	size_t n, len;

	if (!json_is_object(r) ||
	    json_integer_value(json_object_get(r, "checkpoint")) != JOB_STUDY_CHECKPOINT)
		return;
	tag = json_string_value(json_object_get(r, "study"));
	b64 = json_string_value(json_object_get(r, "state"));
	if (!tag || !b64 || strcmp(tag, js->tag))
		return;
	n = strlen(b64);
	js->resume = xmalloc(BASE64_DECODE_LENGTH(n) + 1);
	len = BASE64_DECODE_LENGTH(n) + 1;
	base64_decode_init(&d);
	if (!base64_decode_update(&d, &len, js->resume, n, b64) ||
	    !base64_decode_final(&d)) {
		free(js->resume);
		js->resume = NULL;
		return;
	}
	js->sc.resume = js->resume;
	js->sc.resume_len = len;
}

void job_study_init(struct job_study *js, struct job_ctx *jc, const char *tag,
		    json_t *(*snapshot_json)(const void *snapshot, void *arg),
		    void *arg)
{
	memset(js, 0, sizeof(*js));
	js->jc = jc;
	js->tag = tag;
	js->snapshot_json = snapshot_json;
	js->arg = arg;
	js->sc.progress = js_progress;
	js->sc.cancelled = js_cancelled;
	js->sc.checkpoint = jc->checkpoint ? js_checkpoint : NULL;
	js->sc.workers = jc->workers > 0 ? jc->workers : 1;
	js->sc.ud = js;
	load_resume(js);
}

void job_study_release(struct job_study *js)
{
	free(js->resume);
	js->resume = NULL;
}
