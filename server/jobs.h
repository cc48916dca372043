/*
 * jobs.h - the job workers of the daemon.  The jobs table is the queue:
 * a worker claims the oldest queued row, drives its kind (api/job.h:
 * decode, run, encode) over a study_ctx that saves progress and
 * checkpoints to the row every second or so, hands the study the store
 * (server/store.h) and the job's id, and polls the row for a cancel;
 * then it stores the result or the error in the same row.  Jobs left
 * running by a killed process are queued again at start-up and resume
 * from their checkpoint.
 */
#ifndef CRASHPULSE_JOBS_H
#define CRASHPULSE_JOBS_H

#include "../common/err.h"

/* threads job workers; each job may use sim_workers threads. */
int jobs_start(int threads, int sim_workers, struct err *e);
/* Wake a worker: a job was queued. */
void jobs_notify(void);
/* Ask running jobs to stop (they stay 'running' with their checkpoint,
 * so the next start resumes them) and join the workers. */
void jobs_stop(void);

/* The test-only job kind ("--test-jobs"): counts to "steps" sleeping
 * "step_ms" each step, checkpointing as it goes (server/testkind.c). */
extern const struct job_kind jobs_test_kind;

#endif
