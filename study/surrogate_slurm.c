/*
 * This file contains the design points of a surrogate study on Slurm
 * (surrogate_slurm.h): the work folder, the array and the read-back in
 * design order.
 *
 * The task recomputes the design from the canonical problem (the design
 * is deterministic in it: same binary, same points), so only the
 * problem travels.  An external solver's runs default to one task per
 * point (an FE run takes hours); the built-in model's to one per 10,000
 * points, as a sweep's.  Each iteration of a sequential study is its own
 * array in its own folder, iteration-K (under the job's folder in the
 * daemon), its spec the single stage over that iteration's region.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "surrogate_slurm.h"
#include "sweep.h"

struct reader {
	const struct surr_slurm *s;
	struct surr_result *res;
	const struct executor *x;
	int n;
	long idx, end;          /* the next point of the shard, its end */
};

/* Cancelled by the user, not a daemon shutdown (see study/sweep_job.c). */
static int stop_only(void *ud)
{
	const struct surr_slurm *s = ud;
	struct err e;

	if (!s->job || !s->store || !s->store->cancel_requested)
		return 0;
	return s->store->cancel_requested(s->store->ud, s->job, &e) != 1;
}

/* The points of shard k: the next is r->idx, the end r->end. */
static void shard_points(struct reader *r, int k)
{
	sweep_shard_range(r->res->N, k, r->n, &r->idx, &r->end);
}

static int not_points(const struct reader *r, int k, struct err *e)
{
	char path[PATH_MAX + 32];
	long first, end;

	sweep_shard_range(r->res->N, k, r->n, &first, &end);
	executor_shard_path(r->x->work_dir, k, path, sizeof path);
	return err_set(e, ERR_INTERNAL, "slurm: '%s' is not points %ld..%ld of the "
		       "design", path, first, end - 1);
}

static int line(void *ud, int k, const char *text, size_t len, struct err *e)
{
	struct reader *r = ud;

	if (r->idx >= r->end || r->s->take_line(text, len, (int)r->idx, r->res) < 0)
		return not_points(r, k, e);
	r->idx++;
	return 0;
}

static int shard_end(void *ud, int k, struct err *e)
{
	struct reader *r = ud;

	if (r->idx != r->end)
		return not_points(r, k, e);
	if (k + 1 < r->n)
		shard_points(r, k + 1);
	return 0;
}

int surr_slurm_run(const struct surr_slurm *s, const struct surr_problem *p,
		   struct surr_result *res, const struct study_ctx *c,
		   struct err *e)
{
	const char *allow = getenv("CRASHPULSE_ALLOW_EXTERNAL");
	struct executor x;
	char sub[PATH_MAX];

	/* a sequential study's iteration: a folder of its own under the
	 * job's (or the work folder) */
	if (p->iteration) {
		mkdir(s->x->work_dir, 0777);
		if (s->job) {
			if (executor_folder(s->x, s->job, &x, e) < 0)
				return -1;
			mkdir(x.work_dir, 0777);
		}
		snprintf(sub, sizeof sub, "%s%siteration-%d", s->job ? s->job : "",
			 s->job ? "/" : "", p->iteration);
	}
	if (executor_folder(s->x, p->iteration ? sub : s->job, &x, e) < 0)
		return -1;
	x.work = p->ext ? WORK_EXTERNAL_RUNS : WORK_DESIGN_POINTS;
	x.pass_external = p->ext && allow && !strcmp(allow, "1");
	x.stop_only = stop_only;
	x.stop_ud = (void *)s;
	if (p->ext && x.shards <= 0)
		x.shards = res->N;
	struct reader r = {.s = s, .res = res, .x = &x, .n = executor_shards(&x, res->N)};
	struct executor_reader rd = {.line = line, .shard_end = shard_end, .ud = &r};
	shard_points(&r, 0);
	return executor_run_folder(&x, s->spec, r.n, c, &rd, e);
}
