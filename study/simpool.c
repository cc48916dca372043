/*
 * This file contains the simulation worker pool (simpool.h).  The queue
 * is a ring of pointers to tasks, bounded so that a burst is answered 429
 * rather than buffered without limit.  A task is either waited for
 * (simpool_run: on the caller's stack) or submitted (simpool_submit: on
 * the heap with its own copy of the scenario, the caller told by a
 * callback); the worker touches a submitted task for the last time when
 * it calls that callback.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "simpool.h"

struct simpool_task {
	const struct scenario *sc;
	int what;
	const char *source;        /* static: stored with a new result */
	struct simpool_out *out;
	int done;                  /* 1 ran, -1 refused at shutdown */
	pthread_cond_t cv;         /* simpool_run */
	void (*cb)(void *ud);      /* simpool_submit */
	void *ud;
	const struct simpool_codec *codec; /* releases own */
	struct scenario own;       /* simpool_submit's copy */
	int own_set;               /* 1: own holds a copy to release */
	struct simpool_out own_out;
	/* Single flight: a submitted task with the id of one queued or
	 * running is not run again; it follows that task and gets a copy of
	 * its outcome. */
	char id[68];               /* "" : never shared */
	struct simpool_task *followers;    /* of a leader */
	struct simpool_task *next_follower;
	struct simpool_task *next_inflight; /* leaders queued or running */
	const struct simpool_rating *rating; /* a rated report; NULL: none */
	struct simpool_rating own_rating;   /* simpool_submit_rated's copy */
};
#define task simpool_task

struct simpool {
	pthread_mutex_t lock;
	pthread_cond_t work_cv;
	struct task **ring;
	int ring_cap, ring_head, ring_n, running, stopping, n_workers;
	pthread_t *threads;
	long computed, shared;
	struct task *inflight;
	const struct simpool_codec *codec;
	const struct study_store *store;
};

static struct task *inflight_find(struct simpool *p, const char *id, int what, int rated)
{
	for (struct task *t = p->inflight; t; t = t->next_inflight)
		if (t->what == what && !t->rating == !rated && !strcmp(t->id, id))
			return t;
	return NULL;
}

static void inflight_remove(struct simpool *p, struct task *t)
{
	for (struct task **q = &p->inflight; *q; q = &(*q)->next_inflight)
		if (*q == t) {
			*q = t->next_inflight;
			return;
		}
}

/* Hand the leader's outcome to each follower and tell its caller (under
 * the lock, which is dropped around each callback). */
static void release_followers(struct simpool *p, struct task *t, int done)
{
	struct task *f = t->followers;

	t->followers = NULL;
	if (t->id[0])
		inflight_remove(p, t);
	while (f) {
		struct task *next = f->next_follower;
		struct simpool_out *o = f->out;
		o->e = t->out->e;
		if (t->out->text && !o->e.status) {
			o->text = xmalloc(t->out->len + 1);
			memcpy(o->text, t->out->text, t->out->len + 1);
			o->len = t->out->len;
		}
		o->shared = 1;
		f->done = done;
		void (*cb)(void *) = f->cb;
		void *ud = f->ud;
		pthread_mutex_unlock(&p->lock);
		cb(ud);
		pthread_mutex_lock(&p->lock);
		f = next;
	}
}

/* Encode the run, store it, hand its text to out. */
static int run_result(struct simpool *p, const struct scenario *sc, const char *source,
		      struct sim *r, struct simpool_out *out)
{
	struct simpool_encoded enc;
	int rc = -1;

	memset(&enc, 0, sizeof enc);
	if (p->codec->encode(sc, r, &enc, &out->e) < 0) {
		if (!out->e.status)
			err_set(&out->e, ERR_INTERNAL, "encoding the result failed");
		goto out;
	}
	struct store_sim row = {
		.id = enc.id,
		.model = sc->model->id,
		.speed_kmh = sc->speed_kmh,
		.scenario = enc.scenario,
		.metrics = enc.metrics,
		.result = enc.text,
		.result_len = enc.len,
		.source = source,
		.version = sc->model->version ? sc->model->version : "",
	};
	out->inserted = 0;
	if (!p->store || !p->store->sim_put ||
	    p->store->sim_put(p->store->ud, &row, &out->inserted, &out->e) == 0) {
		out->text = enc.text;
		out->len = enc.len;
		enc.text = NULL;
		rc = 0;
	}
out:
	free(enc.scenario);
	free(enc.metrics);
	free(enc.text);
	return rc;
}

/* A result stored since its caller looked in the store (a task with its
 * id finished in between, after this one missed the flight): answered
 * from the store, nothing simulated.  1 if so. */
static int stored_since(struct simpool *p, struct task *t)
{
	struct err e;
	char *text = NULL;
	size_t len = 0;

	if (t->what != SIMPOOL_RESULT || !t->id[0] || !p->store || !p->store->sim_result)
		return 0;
	err_clear(&e);
	if (p->store->sim_result(p->store->ud, t->id, &text, &len, &e) > 0 && text) {
		t->out->text = text;
		t->out->len = len;
		t->out->inserted = 0;
		return 1;
	}
	free(text);
	return 0;
}

static void run_task(struct simpool *p, struct solver *s, struct task *t)
{
	struct sim r;
	struct simpool_out *out = t->out;

	sim_init(&r);
	if (sim_run(t->sc, s, &r, &out->e) == 0) {
		if (t->what == SIMPOOL_RESULT) {
			run_result(p, t->sc, t->source, &r, out);
		} else if (t->what == SIMPOOL_REPORT && t->rating) {
			out->text = p->codec->report_rated(t->sc, &r, t->rating, &out->len, &out->e);
		} else if (t->what == SIMPOOL_REPORT) {
			out->text = p->codec->report(t->sc, &r, &out->len);
			if (!out->text)
				err_set(&out->e, ERR_INTERNAL, "rendering the report failed");
		} else {
			out->text = p->codec->pulse(&r);
			out->len = out->text ? strlen(out->text) : 0;
			if (!out->text)
				err_set(&out->e, ERR_INTERNAL, "encoding the pulse failed");
		}
	}
	sim_release(&r);
}

/* Tell t's caller it has an outcome (under the lock, dropped around a
 * callback: t may be gone after it). */
static void tell(struct simpool *p, struct task *t, int done)
{
	release_followers(p, t, done);
	t->done = done;
	if (t->cb) {
		void (*cb)(void *) = t->cb;
		void *ud = t->ud;
		pthread_mutex_unlock(&p->lock);
		cb(ud);
		pthread_mutex_lock(&p->lock);
	} else {
		pthread_cond_signal(&t->cv);
	}
}

static void *worker(void *arg)
{
	struct simpool *p = arg;
	struct solver *s = solver_new();

	pthread_mutex_lock(&p->lock);
	for (;;) {
		while (!p->ring_n && !p->stopping)
			pthread_cond_wait(&p->work_cv, &p->lock);
		if (!p->ring_n && p->stopping)
			break;
		struct task *t = p->ring[p->ring_head];
		p->ring_head = (p->ring_head + 1) % p->ring_cap;
		p->ring_n--;
		p->running++;
		pthread_mutex_unlock(&p->lock);

		int ran = !stored_since(p, t);
		if (ran)
			run_task(p, s, t);

		pthread_mutex_lock(&p->lock);
		p->running--;
		p->computed += ran;
		tell(p, t, 1);
	}
	pthread_mutex_unlock(&p->lock);
	solver_free(s);
	return NULL;
}

struct simpool *simpool_start(int workers, int queue_cap,
			      const struct simpool_codec *codec,
			      const struct study_store *store, struct err *e)
{
	if (workers < 1 || queue_cap < 1) {
		err_set(e, ERR_INTERNAL, "simpool: need at least one worker and one slot");
		return NULL;
	}
	struct simpool *p = xcalloc(1, sizeof *p);
	pthread_mutex_init(&p->lock, NULL);
	pthread_cond_init(&p->work_cv, NULL);
	p->codec = codec;
	p->store = store;
	p->ring_cap = queue_cap;
	p->ring = xcalloc(p->ring_cap, sizeof *p->ring);
	p->threads = xcalloc(workers, sizeof *p->threads);
	for (p->n_workers = 0; p->n_workers < workers; p->n_workers++)
		if (pthread_create(&p->threads[p->n_workers], NULL, worker, p) != 0) {
			simpool_free(p);
			err_set(e, ERR_INTERNAL, "simpool: cannot start a thread");
			return NULL;
		}
	return p;
}

void simpool_stop(struct simpool *p)
{
	if (!p)
		return;
	pthread_mutex_lock(&p->lock);
	p->stopping = 1;
	/* Queued tasks are refused; running ones finish. */
	while (p->ring_n) {
		struct task *t = p->ring[p->ring_head];
		p->ring_head = (p->ring_head + 1) % p->ring_cap;
		p->ring_n--;
		err_set(&t->out->e, ERR_UNAVAILABLE, "the server is shutting down");
		tell(p, t, -1);
	}
	pthread_cond_broadcast(&p->work_cv);
	int n = p->n_workers;
	p->n_workers = 0;
	pthread_mutex_unlock(&p->lock);
	for (int i = 0; i < n; i++)
		pthread_join(p->threads[i], NULL);
}

void simpool_free(struct simpool *p)
{
	if (!p)
		return;
	simpool_stop(p);
	free(p->threads);
	free(p->ring);
	pthread_cond_destroy(&p->work_cv);
	pthread_mutex_destroy(&p->lock);
	free(p);
}

/* The error of a call refused at once: 503 when p is stopping (or
 * absent), 429 when its queue is full; 0 when it may queue (p locked). */
static int refused(struct simpool *p, struct err *e)
{
	if (!p || p->stopping)
		return err_set(e, ERR_UNAVAILABLE, "the server is shutting down");
	if (p->ring_n == p->ring_cap)
		return err_set(e, ERR_BUSY, "too many simulations queued, retry later");
	return 0;
}

static int outcome(int done, struct simpool_out *out)
{
	if (done < 0 || out->e.status) {
		free(out->text);
		out->text = NULL;
		if (!out->e.status)
			err_set(&out->e, ERR_INTERNAL, "simulation failed");
		return -1;
	}
	return 0;
}

static int run_one(struct simpool *p, const struct scenario *sc, int what,
		   const char *source, const struct simpool_rating *rt,
		   struct simpool_out *out)
{
	struct task t = { .sc = sc, .what = what, .source = source, .out = out, .rating = rt };

	memset(out, 0, sizeof *out);
	err_clear(&out->e);
	if (!p)
		return refused(p, &out->e);
	pthread_cond_init(&t.cv, NULL);
	pthread_mutex_lock(&p->lock);
	if (refused(p, &out->e)) {
		pthread_mutex_unlock(&p->lock);
		pthread_cond_destroy(&t.cv);
		return -1;
	}
	p->ring[(p->ring_head + p->ring_n) % p->ring_cap] = &t;
	p->ring_n++;
	pthread_cond_signal(&p->work_cv);
	while (!t.done)
		pthread_cond_wait(&t.cv, &p->lock);
	pthread_mutex_unlock(&p->lock);
	pthread_cond_destroy(&t.cv);
	return outcome(t.done, out);
}

int simpool_run(struct simpool *p, const struct scenario *sc, int what,
		const char *source, struct simpool_out *out)
{
	return run_one(p, sc, what, source, NULL, out);
}

int simpool_run_rated(struct simpool *p, const struct scenario *sc,
		      const struct simpool_rating *rt, struct simpool_out *out)
{
	return run_one(p, sc, SIMPOOL_REPORT, NULL, rt, out);
}

/* Follow an identical task in flight; 1 if t now follows one. */
static int follow(struct simpool *p, struct task *t)
{
	struct task *lead = t->id[0] ? inflight_find(p, t->id, t->what, t->rating != NULL) : NULL;

	if (!lead)
		return 0;
	t->next_follower = lead->followers;
	lead->followers = t;
	p->shared++;
	return 1;
}

/* The task's own copy of rt (NULL: none). */
static void rating_copy(struct task *t, const struct simpool_rating *rt)
{
	if (!rt)
		return;
	t->own_rating.test = xstrdup(rt->test);
	t->own_rating.channel = rt->channel ? xstrdup(rt->channel) : NULL;
	t->own_rating.cfc = rt->cfc;
	t->rating = &t->own_rating;
}

static void rating_free(struct task *t)
{
	free((char *)t->own_rating.test);
	free((char *)t->own_rating.channel);
}

static struct simpool_task *submit(struct simpool *p, const struct scenario *sc,
				   int what, const char *source,
				   const struct simpool_rating *rt, const char *id,
				   void (*done)(void *ud), void *ud, struct err *e)
{
	if (!p) {
		refused(p, e);
		return NULL;
	}
	struct task *t = xcalloc(1, sizeof *t);
	snprintf(t->id, sizeof t->id, "%s", id ? id : "");
	/* before follow(): a pulse must not follow a result of the same id */
	t->what = what;
	t->source = source;
	rating_copy(t, rt);
	t->codec = p->codec;
	t->out = &t->own_out;
	t->cb = done;
	t->ud = ud;
	t->sc = &t->own;
	scenario_init(&t->own);
	err_clear(&t->out->e);
	pthread_mutex_lock(&p->lock);
	if (!p->stopping && t->id[0] && follow(p, t)) {
		pthread_mutex_unlock(&p->lock);
		return t;
	}
	pthread_mutex_unlock(&p->lock);
	if (p->codec->copy(&t->own, sc, e) < 0) {
		p->codec->release(&t->own);
		rating_free(t);
		free(t);
		return NULL;
	}
	t->own_set = 1;
	pthread_mutex_lock(&p->lock);
	if (refused(p, e)) {
		pthread_mutex_unlock(&p->lock);
		p->codec->release(&t->own);
		rating_free(t);
		free(t);
		return NULL;
	}
	if (follow(p, t)) {            /* one came in meanwhile */
		pthread_mutex_unlock(&p->lock);
		return t;
	}
	p->ring[(p->ring_head + p->ring_n) % p->ring_cap] = t;
	p->ring_n++;
	if (t->id[0]) {
		t->next_inflight = p->inflight;
		p->inflight = t;
	}
	pthread_cond_signal(&p->work_cv);
	pthread_mutex_unlock(&p->lock);
	return t;
}

struct simpool_task *simpool_submit(struct simpool *p, const struct scenario *sc,
				    int what, const char *source, const char *id,
				    void (*done)(void *ud), void *ud,
				    struct err *e)
{
	return submit(p, sc, what, source, NULL, id, done, ud, e);
}

struct simpool_task *simpool_submit_rated(struct simpool *p, const struct scenario *sc,
					  const struct simpool_rating *rt, const char *id,
					  void (*done)(void *ud), void *ud, struct err *e)
{
	return submit(p, sc, SIMPOOL_REPORT, NULL, rt, id, done, ud, e);
}

int simpool_task_result(struct simpool_task *t, struct simpool_out *out)
{
	*out = t->own_out;
	memset(&t->own_out, 0, sizeof t->own_out);
	return outcome(t->done, out);
}

void simpool_task_free(struct simpool_task *t)
{
	if (!t)
		return;
	free(t->own_out.text);
	if (t->own_set)
		t->codec->release(&t->own);
	rating_free(t);
	free(t);
}

int simpool_depth(struct simpool *p)
{
	if (!p)
		return 0;
	pthread_mutex_lock(&p->lock);
	int n = p->ring_n + p->running;
	pthread_mutex_unlock(&p->lock);
	return n;
}

long simpool_shared(struct simpool *p)
{
	if (!p)
		return 0;
	pthread_mutex_lock(&p->lock);
	long n = p->shared;
	pthread_mutex_unlock(&p->lock);
	return n;
}

long simpool_computed(struct simpool *p)
{
	if (!p)
		return 0;
	pthread_mutex_lock(&p->lock);
	long n = p->computed;
	pthread_mutex_unlock(&p->lock);
	return n;
}

int simpool_workers(struct simpool *p)
{
	if (!p)
		return 0;
	pthread_mutex_lock(&p->lock);
	int n = p->n_workers;
	pthread_mutex_unlock(&p->lock);
	return n;
}
