/*
 * sweep_job.h - a sweep run as a daemon job: its rows go to the store
 * (study/store.h: rows_put, rows_next, rows_cut) in batches, one
 * transaction each, with the next index checkpointed (bytes through
 * study_ctx) after every batch, so neither the job nor its document holds
 * the grid: memory is the engine's window plus one batch.  On Slurm the
 * grid is run as a job array over the work folder x->work_dir/ID
 * (executor_run_folder) and the shard outputs are stored as the rows.
 *
 * The lines themselves are api/'s (sweep_job_encode in api/sweep.c):
 * the runner knows no JSON.
 */
#ifndef CRASHPULSE_STUDY_SWEEP_JOB_H
#define CRASHPULSE_STUDY_SWEEP_JOB_H

#include "sweep.h"
#include "store.h"
#include "executor.h"

struct sweep_job {
	const char *id;         /* the job's id: its rows are stored under it */
	/* Point idx's item (run on a worker thread, as sweep_sink.encode): a
	 * malloc'd string, '0' (ran) or '1' (failed) then the row's text. */
	void *(*encode)(const struct sweep *sw, long idx,
			const struct scenario *sc, const struct sim *r,
			const struct err *e);
	/* 1 if a row's text (a shard output's line) is a failed run. */
	int (*failed)(const char *row);
	/* Slurm: the spec as the tasks read it (spec.json) and the
	 * executor; NULL x or a local one: this process's threads. */
	const char *spec;
	const struct executor *x;
};

struct sweep_job_result {
	long count;             /* rows stored */
	long done, failed;      /* of them: ran, failed */
};

/* Run sw as job (rows into store, which must have rows_put, rows_next
 * and rows_cut; cancel_requested tells a cancel on Slurm from a
 * shutdown).  Locally it resumes from ctx->resume; on Slurm ctx carries
 * the array's checkpoint.  Progress is passed on at most every half
 * second.  0 with *res set, or -1 with e set (ERR_CANCELLED when
 * stopped). */
int sweep_job_run_rows(const struct sweep *sw, const struct sweep_job *job,
		       const struct study_ctx *ctx, const struct study_store *store,
		       struct sweep_job_result *res, struct err *e);

#endif
