/*
 * job.h - the contract between whoever runs a long computation (the
 * daemon's job workers, server/jobs.c, or the CLI) and the job kinds
 * (optimization, sweep, calibration, sensitivity).
 *
 * A job kind validates a problem body into its canonical form (hashed for
 * the cache: same problem => same job id => stored result) and runs it,
 * reporting progress, honouring cancellation and saving checkpoints
 * through a `struct job_ctx` that the runner implements.
 */
#ifndef CRASHPULSE_JOB_H
#define CRASHPULSE_JOB_H

#include <jansson.h>
#include "../common/err.h"

struct job_progress {
	long done;          /* evaluations (simulations) done */
	long planned;       /* evaluations planned */
	int generation;     /* generation / iteration, 0 if none */
	int stage;          /* e.g. the speed being solved, 0-based */
	int n_stages;       /* e.g. the number of speeds; <= 1: one */
	double elapsed_s;
	double eta_s;       /* < 0 unknown */
	json_t *snapshot;   /* borrowed: best so far or the current front */
};

struct job_ctx {
	/* Called at least every few seconds by a running job. */
	void (*progress)(struct job_ctx *c, const struct job_progress *p);
	/* 1 once the job should stop (cancel, shutdown); the run then
	 * returns NULL with e->status 499. */
	int (*cancelled)(struct job_ctx *c);
	/* Save resumable state (borrowed; the runner copies or dumps it). */
	void (*checkpoint)(struct job_ctx *c, json_t *state);
	json_t *resume;     /* borrowed: the last checkpoint, or NULL */
	int workers;        /* threads the job may use */
	/* The job's id (64 hex digits) when it runs in the daemon's store
	 * (a sweep writes its rows under it), NULL in the CLI. */
	const char *id;
	void *ud;           /* the runner's */
};

struct job_kind {
	const char *kind;   /* "optimization", "sweep", "calibration", ... */
	/* Validate a request body; returns its canonical form (defaults
	 * filled, new reference) or NULL with e set (status 400/413/422,
	 * e->field naming the field). */
	json_t *(*validate)(json_t *body, struct err *e);
	/* Evaluations the canonical problem plans (for budget limits). */
	long (*cost)(json_t *canonical);
	/* Run; the result as a new reference, or NULL with e set. */
	json_t *(*run)(json_t *canonical, struct job_ctx *c, struct err *e);
};

/* The id of a job (api/jobs_api.c): the SHA-256, 64 hex digits, of
 * this build's version, the kind and the canonical problem's compact
 * exact JSON (json_dump_exact), so the same problem is the same job
 * wherever it is stored from (POST, crashpulse merge --db). */
void api_job_id(const char *kind, const char *canon, char hex[65]);

/* The registered kinds (api/jobkinds.c), NULL-terminated. */
extern const struct job_kind *const job_kinds[];
const struct job_kind *job_kind_find(const char *kind);

#endif
