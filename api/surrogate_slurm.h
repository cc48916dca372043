/*
 * surrogate_slurm.h - the design points of a surrogate study (SPEC 10)
 * on the executor (SPEC 11): with `--executor slurm` (the CLI's doe and
 * optimize, or crashpulsed's flag) the design is cut into shards run as
 * one Slurm job array, each task running `crashpulse shard` on its slice
 * of the points, and the responses are read back in design order.
 *
 * Work folder (study/executor.h): spec.json the canonical problem, kind
 * "design-points" (the built-in model) or "external-runs" (an
 * "evaluator"), out/K.jsonl one line per point of shard K:
 * {"index": i, "ok": true|false, "raw": ["%a", ...], "why": "..."} with
 * every raw output (surr_n_raw() of them) as a C99 hexadecimal float, so
 * the values read back are the task's bit for bit.
 */
#ifndef CRASHPULSE_API_SURROGATE_SLURM_H
#define CRASHPULSE_API_SURROGATE_SLURM_H

#include <stddef.h>
#include <jansson.h>
#include "../study/executor.h"
#include "../study/surrogate.h"

struct surrogate_slurm {
	struct surr_remote remote;
	struct executor x;
	json_t *canonical;         /* borrowed */
};

/* When executor_default is slurm, route p's design points through it:
 * p->remote = &s->remote (s must outlive the run).  The work folder is
 * executor_default.work_dir in the CLI, its subfolder named after the
 * job in the daemon.  Otherwise p is left alone. */
void surrogate_slurm_attach(struct surrogate_slurm *s, struct surr_problem *p,
			    json_t *canonical);

/* `crashpulse shard` of a design-points or external-runs folder: the
 * canonical problem spec's points of shard k of n, workers at a time,
 * as lines (each with its newline, borrowed) handed to put, which
 * returns 0 or -1 (a write error).  0, or -1 with e set (an "evaluator"
 * is refused unless CRASHPULSE_ALLOW_EXTERNAL is 1, as everywhere). */
int surrogate_shard_write(json_t *spec, int k, int n, int workers,
			  int (*put)(void *ud, const char *line, size_t len), void *ud,
			  struct err *e);

/* A canonical surrogate problem parsed (api/surrogate.c); NULL with e. */
struct surr_job;
struct surr_job *surrogate_problem_new(json_t *canonical, struct err *e);
const struct surr_problem *surrogate_problem_of(const struct surr_job *j);
void surrogate_problem_free(struct surr_job *j);

#endif
