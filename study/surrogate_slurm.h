/*
 * surrogate_slurm.h - the design points of a surrogate study (SPEC 10)
 * on Slurm: the work folder (study/executor.h, kind "design-points" or
 * "external-runs"), the job array driven to its end and the shard
 * outputs read back in design order.  Reading a shard's line is the
 * caller's (api/surrogate_slurm.c: the lines are JSON); the task side,
 * `crashpulse shard`, is api/surrogate_slurm.h's too.
 */
#ifndef CRASHPULSE_STUDY_SURROGATE_SLURM_H
#define CRASHPULSE_STUDY_SURROGATE_SLURM_H

#include "executor.h"
#include "store.h"
#include "surrogate.h"

struct surr_slurm {
	const struct executor *x;     /* the base executor (its work_dir) */
	/* The daemon job's id: the work folder is its subfolder, and the
	 * store tells a cancel from a shutdown.  NULL (the CLI): the work
	 * folder itself, every stop a cancel. */
	const char *job;
	const struct study_store *store; /* NULL: none */
	const char *spec;             /* the canonical problem (spec.json) */
	/* One line of shard output (len bytes, with its newline) into
	 * point idx of res; 0, or -1 when it is not that point's line. */
	int (*take_line)(const char *line, size_t len, int idx,
			 struct surr_result *res);
};

/* Run the design points of p on Slurm (surr_remote.run's work): fills
 * res->raw, ok and why of points 0..res->N-1.  0, or -1 with e set. */
int surr_slurm_run(const struct surr_slurm *s, const struct surr_problem *p,
		   struct surr_result *res, const struct study_ctx *c,
		   struct err *e);

#endif
