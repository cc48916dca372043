/*
 * executor.h - where the shards of a study run (SPEC 11): `local` (this
 * process's own worker threads) or `slurm` (one Slurm job array over a
 * work folder on a shared filesystem).
 *
 * Work is cut into n shards, numbered in grid order.  With Slurm, the
 * caller first writes the work folder's `spec.json` (what to run); the
 * executor writes `kind` (a sweep's grid points, a design's points, or
 * an external solver's runs), `shards` (n) and `task.sh`, submits one
 * `sbatch --array=0-(n-1)`, and each task runs
 * `crashpulse shard WORKDIR K`, which writes `out/K.jsonl` whole (a
 * `.part` file renamed when complete, so a file there is a finished
 * shard).  The executor polls `squeue` for the array's live tasks and the
 * folder for finished ones, resubmits each failed task once, and returns
 * when every shard's output is there; the caller then reads them in
 * order (executor_shard_path).  The array id is checkpointed so a runner
 * restarted mid-array resumes polling instead of submitting again.
 */
#ifndef CRASHPULSE_STUDY_EXECUTOR_H
#define CRASHPULSE_STUDY_EXECUTOR_H

#include <limits.h>
#include "study.h"
#include "../common/err.h"

enum executor_kind { EXECUTOR_LOCAL, EXECUTOR_SLURM };

/* The sbatch options.  Defaults (executor_init): partition, account and
 * time from SLURM_PARTITION, SLURM_ACCOUNT, SLURM_TIMELIMIT when set,
 * else the cluster's defaults (no option given); cpus per task from
 * SLURM_CPUS_PER_TASK, else 1. */
struct slurm_opts {
	char partition[64];     /* "" : the cluster's default partition */
	char account[64];       /* "" : the user's default account */
	char time[32];          /* --time; "" : the partition's default */
	int cpus;               /* --cpus-per-task, >= 1 */
	char binary[PATH_MAX];  /* crashpulse as every node sees it */
	double poll_s;          /* squeue interval, default 2 s */
};

/* What a work folder's shards are (WORKDIR/kind; a folder without it,
 * written before kinds existed, holds a sweep). */
enum executor_work { WORK_SWEEP, WORK_DESIGN_POINTS, WORK_EXTERNAL_RUNS,
		     WORK_N_KINDS };
/* The kind's name in WORKDIR/kind: "sweep", "design-points",
 * "external-runs". */
extern const char *const executor_work_names[WORK_N_KINDS];
/* The kind of the work folder dir (WORK_SWEEP when it has no kind
 * file); -1 with e set for an unknown one. */
int executor_work_kind(const char *dir, struct err *e);

struct executor {
	enum executor_kind kind;
	char work_dir[PATH_MAX];/* slurm: on a filesystem every node shares */
	int shards;             /* 0: executor_shards() picks */
	enum executor_work work;/* written to WORKDIR/kind */
	/* 1: task.sh exports CRASHPULSE_ALLOW_EXTERNAL=1 (set only when the
	 * submitting process has it: a task never runs commands its
	 * submitter could not) */
	int pass_external;
	struct slurm_opts slurm;
	/* When the run's cancellation poll says stop: 1 if that is only the
	 * runner shutting down (the array is left to run and polled again
	 * on resume), 0 if the work is cancelled (scancel).  NULL: always
	 * cancelled. */
	int (*stop_only)(void *ud);
	void *stop_ud;
};

/* Defaults: local, no work folder, the Slurm options from the
 * environment, binary = the crashpulse beside this program. */
void executor_init(struct executor *x);
/* "local" or "slurm" into x->kind; -1 with e (400) otherwise. */
int executor_set_kind(struct executor *x, const char *name, struct err *e);
/* The executor every daemon job uses (set from crashpulsed's flags). */
extern struct executor executor_default;

/* Shards for total points: x->shards if set, else one per 10,000
 * points, at least 1 and at most 1000 (an array task should run for
 * seconds at least: scheduling costs about a second per task). */
int executor_shards(const struct executor *x, long total);

/* The output path of shard k in the work folder dir. */
void executor_shard_path(const char *dir, int k, char *out, size_t cap);

/* Run shards 0..n-1 of the work folder x->work_dir on Slurm (spec.json
 * must be there).  Progress counts finished shards; cancellation
 * scancels the array (-1, ERR_CANCELLED).  Checkpoints the array id
 * through ctx and resumes from ctx->resume.  0 when every shard's output
 * exists; -1 with e set otherwise (a task that failed twice names its
 * log). */
int executor_slurm_run(const struct executor *x, int n,
		       const struct study_ctx *ctx, struct err *e);

/* The work folder of one study: x copied into *out with out->work_dir
 * base->work_dir/sub (sub NULL: the folder itself, as the CLI gives it;
 * a daemon job's id: its own subfolder).  -1 with e set when base has no
 * work folder (400) or the path is too long. */
int executor_folder(const struct executor *base, const char *sub,
		    struct executor *out, struct err *e);

/* How a study reads its shards' outputs back (executor_run_folder). */
struct executor_reader {
	/* Once every shard is finished, before the first line; may be
	 * NULL. */
	int (*begin)(void *ud, struct err *e);
	/* Each line of shard k's output in order, with its newline (len
	 * bytes, NUL-terminated), borrowed for the call. */
	int (*line)(void *ud, int k, const char *line, size_t len, struct err *e);
	/* After shard k's last line; may be NULL. */
	int (*shard_end)(void *ud, int k, struct err *e);
	void *ud;
};

/* A study on Slurm, the routine every caller shares (sweep jobs,
 * surrogate studies, `crashpulse sweep --executor slurm`): make the work
 * folder x->work_dir, write spec (the text of what to run) as its
 * spec.json (atomically: tasks of a resumed array may be reading it),
 * run its n shards (executor_slurm_run through ctx), then hand every
 * shard's output to rd in shard order.  Each callback returns 0 or -1
 * with e set, which stops the read.  0, or -1 with e set. */
int executor_run_folder(const struct executor *x, const char *spec, int n,
			const struct study_ctx *ctx,
			const struct executor_reader *rd, struct err *e);

#endif
