/*
 * simpool.h - the bounded pool of simulation workers.  Network threads
 * never simulate: they hand a scenario to simpool_run(), which queues it
 * for a worker (each with its own struct solver and database connection)
 * and waits.  The worker runs it, encodes the result, stores it and hands
 * back the text.  When the queue is full the call fails at once with
 * status 429 so the client can retry later.
 */
#ifndef CRASHPULSE_SIMPOOL_H
#define CRASHPULSE_SIMPOOL_H

#include <stddef.h>
#include "scenario.h"

enum {
	SIMPOOL_RESULT,  /* simulate, store the result, return its text */
	SIMPOOL_PULSE,   /* simulate, return the pulse CSV (not stored) */
};

struct simpool_out {
	char *text;      /* malloc'd: result JSON or pulse CSV */
	size_t len;
	int inserted;    /* SIMPOOL_RESULT: 1 if this run stored the row */
	struct err e;
};

/* Start workers threads with room for queue_cap waiting scenarios. */
int simpool_start(int workers, int queue_cap, struct err *e);
/* Finish the running simulations, fail the queued ones (503), join. */
void simpool_stop(void);
/* Run sc (borrowed until return).  0 ok, -1 with out->e set (429 queue
 * full, 503 shutting down, else sim_run's status). */
int simpool_run(const struct scenario *sc, int what, struct simpool_out *out);

int simpool_depth(void);       /* scenarios waiting or running */
long simpool_computed(void);   /* simulations run since start */
int simpool_workers(void);

#endif
