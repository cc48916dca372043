/*
 * This file contains a job kind for the daemon's own tests, enabled by
 * --test-jobs: it lets the job runner (queue, progress, checkpoints,
 * cancel, resume after kill -9) be tested without depending on how long
 * a real optimisation takes.  Problem: {"steps": 1..10000, "step_ms":
 * 0..2000, "fail": false}.  It sums 0..steps-1, one step per step_ms,
 * checkpointing (i, sum) after each step.  Its codec and its runner are
 * both here: the kind exists only in the daemon.
 */
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "jobs.h"
#include "../api/job.h"
#include "../common/blob.h"

struct test_problem {
	long steps, step_ms;
	int fail;
};

struct test_result {
	long steps, sum, from;
};

static int get_int(json_t *body, const char *key, long def, long lo, long hi,
		   long *out, struct err *e)
{
	json_t *v = json_object_get(body, key);
	if (!v) {
		*out = def;
		return 0;
	}
	if (!json_is_integer(v) || json_integer_value(v) < lo ||
	    json_integer_value(v) > hi)
		return err_field(e, ERR_BAD_INPUT, key, "'%s' must be an integer in [%ld, %ld]",
				 key, lo, hi);
	*out = json_integer_value(v);
	return 0;
}

static json_t *test_validate(json_t *body, struct err *e)
{
	const char *k;
	json_t *v;
	long steps, step_ms;
	json_object_foreach(body, k, v)
		if (strcmp(k, "steps") && strcmp(k, "step_ms") && strcmp(k, "fail")) {
			err_field(e, ERR_BAD_INPUT, k, "unknown field '%s'", k);
			return NULL;
		}
	if (get_int(body, "steps", 10, 1, 10000, &steps, e) < 0 ||
	    get_int(body, "step_ms", 10, 0, 2000, &step_ms, e) < 0)
		return NULL;
	v = json_object_get(body, "fail");
	if (v && !json_is_boolean(v)) {
		err_field(e, ERR_BAD_INPUT, "fail", "'fail' must be a boolean");
		return NULL;
	}
	return json_pack("{s:I, s:I, s:b}", "steps", (json_int_t)steps,
			 "step_ms", (json_int_t)step_ms, "fail", v && json_is_true(v));
}

static long test_cost(json_t *canon)
{
	return (long)json_integer_value(json_object_get(canon, "steps"));
}

static void *test_decode(json_t *canon, struct err *e)
{
	struct test_problem *p = xmalloc(sizeof *p);
	(void)e;
	p->steps = json_integer_value(json_object_get(canon, "steps"));
	p->step_ms = json_integer_value(json_object_get(canon, "step_ms"));
	p->fail = json_is_true(json_object_get(canon, "fail"));
	return p;
}

static void *test_run(const void *problem, const struct study_ctx *c, struct err *e)
{
	const struct test_problem *p = problem;
	long i = 0, sum = 0, from;
	struct timespec t0, t;
	struct strbuf ck = STRBUF_INIT;

	if (c->resume) {
		struct blob_reader r;
		blob_reader_init(&r, c->resume, c->resume_len);
		i = (long)blob_get_i64(&r);
		sum = (long)blob_get_i64(&r);
		if (!blob_ok(&r))
			i = sum = 0;
	}
	from = i;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	for (; i < p->steps; i++) {
		if (study_cancelled(c)) {
			err_set(e, ERR_CANCELLED, "cancelled at step %ld", i);
			goto fail;
		}
		if (p->fail && i >= p->steps / 2) {
			err_field(e, ERR_UNUSABLE, "fail", "failing on purpose at step %ld", i);
			goto fail;
		}
		struct timespec d = {p->step_ms / 1000, (p->step_ms % 1000) * 1000000L};
		nanosleep(&d, NULL);
		sum += i;
		strbuf_reset(&ck);
		blob_put_i64(&ck, i + 1);
		blob_put_i64(&ck, sum);
		if (c->checkpoint)
			c->checkpoint(c->ud, ck.buf, ck.len);
		clock_gettime(CLOCK_MONOTONIC, &t);
		double el = (t.tv_sec - t0.tv_sec) + (t.tv_nsec - t0.tv_nsec) / 1e9;
		struct study_progress pr = { .done = i + 1, .planned = p->steps,
			.elapsed_s = el, .eta_s = i + 1 > from ?
			el / (i + 1 - from) * (p->steps - i - 1) : -1 };
		study_report(c, &pr);
	}
	strbuf_release(&ck);
	struct test_result *r = xmalloc(sizeof *r);
	*r = (struct test_result){p->steps, sum, from};
	return r;
fail:
	strbuf_release(&ck);
	return NULL;
}

static json_t *test_encode(const void *problem, void *result, struct err *e)
{
	const struct test_result *r = result;
	json_t *rows = json_array();
	(void)problem, (void)e;
	for (long k = 0; k < r->steps && k < 100; k++)
		json_array_append_new(rows, json_pack("{s:I, s:{s:I}}", "i", (json_int_t)k,
			"metrics", "square", (json_int_t)(k * k)));
	return json_pack("{s:I, s:I, s:I, s:o}", "steps", (json_int_t)r->steps,
			 "sum", (json_int_t)r->sum, "resumed_from", (json_int_t)r->from,
			 "rows", rows);
}

static void test_free(void *problem, void *result)
{
	free(problem);
	free(result);
}

const struct job_kind jobs_test_kind = {
	.kind = "test",
	.validate = test_validate,
	.cost = test_cost,
	.decode = test_decode,
	.run = test_run,
	.encode = test_encode,
	.free = test_free,
};
