/*
 * study.h - the one context between a long-running study (sweep,
 * optimisation and its surrogate strategy, calibration, sensitivity) and
 * whoever runs it: the daemon's job workers (server/jobs.c) and the CLI.
 *
 * The contract:
 *  - A study takes a plain struct (its problem, decoded and checked by
 *    its codec in api/, api/job.h), returns a plain struct (its result,
 *    encoded by the same codec) and talks to its host only through a
 *    `struct study_ctx`: progress reports (with the study's own snapshot
 *    struct), a cancellation poll, and checkpoints as opaque bytes
 *    (common/blob.h) handed back on resume.  How the bytes are stored
 *    (the daemon's job row, the CLI's --checkpoint file) is the host's.
 *  - The job table holds each study's runner as a `study_runner`
 *    (problem + context -> result, or NULL with e set).
 *  - A study that stores or looks things up (a sweep's rows, a stored
 *    test, a cancel asked for in the store) does it through c->store
 *    (study/store.h; the daemon hands server_store, the CLI NULL) under
 *    c->id, the job's id.
 * Nothing under study/ knows JSON, HTTP or SQL.
 */
#ifndef CRASHPULSE_STUDY_H
#define CRASHPULSE_STUDY_H

#include <stddef.h>
#include "../common/err.h"

struct study_store;

struct study_progress {
	long done;          /* evaluations (simulations) done */
	long planned;       /* evaluations planned */
	int generation;     /* generation / iteration, 0 if none */
	int stage;          /* e.g. the speed being solved, 0-based */
	int n_stages;       /* e.g. the number of speeds (1 if one) */
	double elapsed_s;
	double eta_s;       /* < 0 unknown */
	/* The study's best so far (its own struct type, documented by each
	 * study), borrowed for the call; NULL if none. */
	const void *snapshot;
};

struct study_ctx {
	/* Called at least every few seconds by a running study; may be NULL. */
	void (*progress)(void *ud, const struct study_progress *p);
	/* 1 once the study should stop (cancel, shutdown); the study then
	 * returns -1 with e->status ERR_CANCELLED.  May be NULL. */
	int (*cancelled)(void *ud);
	/* Save resumable state (len bytes, borrowed: the runner copies it).
	 * May be NULL: the study then keeps none. */
	void (*checkpoint)(void *ud, const void *state, size_t len);
	const void *resume; /* the last checkpoint, or NULL */
	size_t resume_len;
	int workers;        /* threads the study may use (>= 1) */
	/* The store the study may use (study/store.h): the daemon's
	 * server_store, NULL in the CLI (the study keeps and looks up
	 * nothing). */
	const struct study_store *store;
	/* The job's id (64 hex digits) in the daemon's store, NULL in the
	 * CLI. */
	const char *id;
	void *ud;           /* the host's */
};

/* A study's runner as the job table holds it (api/job.h): problem is the
 * study's problem struct (borrowed); the result is the study's result
 * struct (malloc'd, freed by the codec's free), or NULL with e set
 * (ERR_CANCELLED when c asked to stop). */
typedef void *(*study_runner)(const void *problem, const struct study_ctx *c,
			      struct err *e);

/* Helpers for studies: NULL-safe calls of the callbacks. */
static inline int study_cancelled(const struct study_ctx *c)
{
	return c->cancelled && c->cancelled(c->ud);
}

static inline void study_report(const struct study_ctx *c,
				const struct study_progress *p)
{
	if (c->progress)
		c->progress(c->ud, p);
}

#endif
