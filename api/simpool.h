/*
 * simpool.h - the bounded pool of simulation workers.  Network threads
 * never simulate: they hand a scenario to simpool_submit(), which queues
 * it for a worker (each with its own struct solver and database
 * connection) and calls back when it is done, so the network thread
 * serves other connections meanwhile (simpool_run waits).  The worker
 * runs it, encodes the result, stores it and hands back the text.  When
 * the queue is full the call fails at once with status 429 so the client
 * can retry later.
 */
#ifndef CRASHPULSE_SIMPOOL_H
#define CRASHPULSE_SIMPOOL_H

#include <stddef.h>
#include "scenario.h"

enum {
	SIMPOOL_RESULT,  /* simulate, store the result, return its text */
	SIMPOOL_PULSE,   /* simulate, return the pulse CSV (not stored) */
	SIMPOOL_REPORT,  /* simulate, return the report page (api/report.h) */
};

struct simpool_out {
	char *text;      /* malloc'd: result JSON, pulse CSV or report page */
	size_t len;
	int inserted;    /* SIMPOOL_RESULT: 1 if this run stored the row */
	int shared;      /* 1: the outcome of an identical task in flight */
	struct err e;
};

/* Start workers threads with room for queue_cap waiting scenarios. */
int simpool_start(int workers, int queue_cap, struct err *e);
/* Finish the running simulations, fail the queued ones (503), join. */
void simpool_stop(void);
/* Run sc (borrowed until return).  source (a static string, NULL: none)
 * is stored with a new result (db_sim.source).  0 ok, -1 with out->e set
 * (429 queue full, 503 shutting down, else sim_run's status). */
int simpool_run(const struct scenario *sc, int what, const char *source,
		struct simpool_out *out);

/* Queue a copy of sc and return at once; done(ud) is called from a
 * worker thread (or from simpool_stop) once the task has an outcome.
 * With an id (the scenario's), a task identical to one queued or running
 * is not run again: it gets a copy of that one's outcome (out->shared),
 * so concurrent identical POSTs simulate once (the leader's source is
 * the one stored).  source as for simpool_run.  NULL with e set (429
 * queue full, 503 shutting down). */
struct simpool_task;
struct simpool_task *simpool_submit(const struct scenario *sc, int what,
				    const char *source, const char *id,
				    void (*done)(void *ud), void *ud,
				    struct err *e);
/* After done(): move the outcome into out (the caller then owns
 * out->text).  0 ok, -1 with out->e set. */
int simpool_task_result(struct simpool_task *t, struct simpool_out *out);
void simpool_task_free(struct simpool_task *t);

int simpool_depth(void);       /* scenarios waiting or running */
long simpool_computed(void);   /* simulations run since start */
long simpool_shared(void);     /* submissions answered by another's run */
int simpool_workers(void);

#endif
