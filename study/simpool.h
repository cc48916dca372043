/*
 * simpool.h - the bounded pool of simulation workers.  Network threads
 * never simulate: they hand a scenario to simpool_submit(), which queues
 * it for a worker (each with its own struct solver) and calls back when
 * it is done, so the network thread serves other connections meanwhile
 * (simpool_run waits).  The worker runs it, has the result encoded by the
 * pool's codec (api/'s: the pool knows no JSON), stores it through the
 * pool's store (study/store.h) and hands back the text.  When the queue
 * is full the call fails at once with status 429 so the client can retry
 * later.
 */
#ifndef CRASHPULSE_STUDY_SIMPOOL_H
#define CRASHPULSE_STUDY_SIMPOOL_H

#include <stddef.h>
#include "sim.h"
#include "store.h"

enum {
	SIMPOOL_RESULT,  /* simulate, store the result, return its text */
	SIMPOOL_PULSE,   /* simulate, return the pulse CSV (not stored) */
	SIMPOOL_REPORT,  /* simulate, return the report page (not stored) */
};

struct simpool_out {
	char *text;      /* malloc'd: result JSON, pulse CSV or report page */
	size_t len;
	int inserted;    /* SIMPOOL_RESULT: 1 if this run stored the row */
	int shared;      /* 1: the outcome of an identical task in flight */
	struct err e;
};

/* A run's result as the store keeps it, filled by simpool_codec.encode. */
struct simpool_encoded {
	char id[65];     /* the scenario's id, 64 hex digits */
	char *text;      /* the whole result, malloc'd (store_sim.result) */
	size_t len;
	char *scenario;  /* malloc'd: store_sim.scenario */
	char *metrics;   /* malloc'd: store_sim.metrics */
};

/* A report rated against a stored test (SIMPOOL_REPORT through
 * simpool_run_rated / simpool_submit_rated, SPEC 13). */
struct simpool_rating {
	const char *test;     /* a stored test's id */
	const char *channel;  /* the test's channel selector; NULL: found */
	int cfc;              /* both filtered with it; 0: none */
};

/* What the pool cannot do without knowing JSON (api/simpool_codec.h). */
struct simpool_codec {
	/* sc's run r encoded into out; 0, or -1 with e set. */
	int (*encode)(const struct scenario *sc, const struct sim *r,
		      struct simpool_encoded *out, struct err *e);
	/* r's pulse CSV, malloc'd, or NULL. */
	char *(*pulse)(const struct sim *r);
	/* sc's run r as the report page (report/), malloc'd with its length
	 * in *len, or NULL. */
	char *(*report)(const struct scenario *sc, const struct sim *r, size_t *len);
	/* The same rated against rt's test; NULL with e. */
	char *(*report_rated)(const struct scenario *sc, const struct sim *r,
			      const struct simpool_rating *rt, size_t *len, struct err *e);
	/* A deep copy of a scenario (its model data with it) and its
	 * release. */
	int (*copy)(struct scenario *dst, const struct scenario *src,
		    struct err *e);
	void (*release)(struct scenario *sc);
};

struct simpool;

/* Start workers threads with room for queue_cap waiting scenarios; codec
 * and store (borrowed, must outlive the pool) encode and keep results.
 * NULL with e set when a thread cannot start. */
struct simpool *simpool_start(int workers, int queue_cap,
			      const struct simpool_codec *codec,
			      const struct study_store *store, struct err *e);
/* Finish the running simulations, fail the queued ones (503), join.  The
 * pool then refuses every call (503) until simpool_free.  NULL-safe, may
 * be called again. */
void simpool_stop(struct simpool *p);
/* Stop, then free p.  NULL-safe. */
void simpool_free(struct simpool *p);

/* Run sc (borrowed until return).  source (a static string, NULL: none)
 * is stored with a new result (store_sim.source).  0 ok, -1 with out->e
 * set (429 queue full, 503 shutting down or no pool, else sim_run's
 * status). */
int simpool_run(struct simpool *p, const struct scenario *sc, int what,
		const char *source, struct simpool_out *out);

/* Queue a copy of sc and return at once; done(ud) is called from a
 * worker thread (or from simpool_stop) once the task has an outcome.
 * With an id (the scenario's), a task identical to one queued or running
 * is not run again: it gets a copy of that one's outcome (out->shared),
 * so concurrent identical POSTs simulate once (the leader's source is
 * the one stored).  source as for simpool_run.  NULL with e set (429
 * queue full, 503 shutting down). */
struct simpool_task;
struct simpool_task *simpool_submit(struct simpool *p, const struct scenario *sc,
				    int what, const char *source, const char *id,
				    void (*done)(void *ud), void *ud,
				    struct err *e);
/* simpool_run / simpool_submit of SIMPOOL_REPORT rated against rt (run:
 * borrowed until return; submit: copied).  A submitted one follows only
 * a rated one of the same id: give it an id of the rating's own (the
 * simulation's with the test, channel and CFC). */
int simpool_run_rated(struct simpool *p, const struct scenario *sc,
		      const struct simpool_rating *rt, struct simpool_out *out);
struct simpool_task *simpool_submit_rated(struct simpool *p, const struct scenario *sc,
					  const struct simpool_rating *rt, const char *id,
					  void (*done)(void *ud), void *ud, struct err *e);
/* After done(): move the outcome into out (the caller then owns
 * out->text).  0 ok, -1 with out->e set. */
int simpool_task_result(struct simpool_task *t, struct simpool_out *out);
void simpool_task_free(struct simpool_task *t);

/* Statistics (/metrics); 0 for a NULL pool. */
int simpool_depth(struct simpool *p);     /* scenarios waiting or running */
long simpool_computed(struct simpool *p); /* simulations run since start */
long simpool_shared(struct simpool *p);   /* submissions answered by another's run */
int simpool_workers(struct simpool *p);

#endif
