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
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>
#include "simpool.h"
#include "report.h"
#include "../db/db.h"

struct simpool_task {
	const struct scenario *sc;
	int what;
	const char *source;        /* static: stored with a new result */
	struct simpool_out *out;
	int done;                  /* 1 ran, -1 refused at shutdown */
	pthread_cond_t cv;         /* simpool_run */
	void (*cb)(void *ud);      /* simpool_submit */
	void *ud;
	struct scenario own;       /* simpool_submit's copy */
	struct simpool_out own_out;
	/* Single flight: a submitted task with the id of one queued or
	 * running is not run again; it follows that task and gets a copy of
	 * its outcome. */
	char id[68];               /* "" : never shared */
	struct simpool_task *followers;    /* of a leader */
	struct simpool_task *next_follower;
	struct simpool_task *next_inflight; /* leaders queued or running */
};
#define task simpool_task

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t work_cv = PTHREAD_COND_INITIALIZER;
static struct task **ring;
static int ring_cap, ring_head, ring_n, running, stopping, n_workers;
static pthread_t *threads;
static long computed, shared;
static struct task *inflight;

static struct task *inflight_find(const char *id, int what)
{
	for (struct task *t = inflight; t; t = t->next_inflight)
		if (t->what == what && !strcmp(t->id, id))
			return t;
	return NULL;
}

static void inflight_remove(struct task *t)
{
	for (struct task **p = &inflight; *p; p = &(*p)->next_inflight)
		if (*p == t) {
			*p = t->next_inflight;
			return;
		}
}

/* Hand the leader's outcome to each follower and tell its caller (under
 * the lock, which is dropped around each callback). */
static void release_followers(struct task *t, int done)
{
	struct task *f = t->followers;

	t->followers = NULL;
	if (t->id[0])
		inflight_remove(t);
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
		pthread_mutex_unlock(&lock);
		cb(ud);
		pthread_mutex_lock(&lock);
		f = next;
	}
}

/* End of the JSON value starting at p (text as json_dump_exact wrote
 * it: valid, compact), or NULL. */
static const char *value_end(const char *p)
{
	int depth = 0, in_str = 0;
	for (; *p; p++) {
		if (in_str) {
			if (*p == '\\' && p[1])
				p++;
			else if (*p == '"')
				in_str = 0;
			if (!in_str && depth == 0)
				return p + 1;
			continue;
		}
		if (*p == '"')
			in_str = 1;
		else if (*p == '{' || *p == '[')
			depth++;
		else if (*p == '}' || *p == ']') {
			if (--depth == 0)
				return p + 1;
			if (depth < 0)
				return p;
		} else if (depth == 0 && *p == ',')
			return p;
	}
	return depth == 0 ? p : NULL;
}

/* The text of a top-level member of the object text, cut out of the
 * dump rather than dumped again (the result is large, this is per POST). */
static char *member_text(const char *obj, const char *key)
{
	size_t kl = strlen(key);
	const char *p = obj + 1;
	while (*p == '"') {
		const char *kend = value_end(p);
		if (!kend || *kend != ':')
			break;
		const char *v = kend + 1, *vend = value_end(v);
		if (!vend)
			break;
		if ((size_t)(kend - p) == kl + 2 && memcmp(p + 1, key, kl) == 0) {
			char *s = xmalloc(vend - v + 1);
			memcpy(s, v, vend - v);
			s[vend - v] = 0;
			return s;
		}
		p = *vend == ',' ? vend + 1 : vend;
	}
	return xstrdup("null");
}

static double now_s(void)
{
	struct timeval tv;
	gettimeofday(&tv, NULL);
	return tv.tv_sec + tv.tv_usec / 1e6;
}

static int run_result(const struct scenario *sc, const char *source,
		      struct sim *r, struct simpool_out *out)
{
	struct db_sim row;
	json_t *res = result_encode(sc, r);
	struct db *d;

	if (!res)
		return err_set(&out->e, 500, "encoding the result failed");
	memset(&row, 0, sizeof row);
	scenario_id(sc, row.id);
	row.model = (char *)sc->model->id;
	row.speed_kmh = sc->speed_kmh;
	row.result = json_dump_exact(res, JSON_COMPACT);
	row.result_len = strlen(row.result);
	row.scenario = member_text(row.result, "scenario");
	row.metrics = member_text(row.result, "metrics");
	row.version = (char *)(sc->model->version ? sc->model->version : "");
	row.created_at = now_s();
	row.source = (char *)source;
	json_decref(res);
	int rc = -1;
	if ((d = db_thread(&out->e)) &&
	    db_sim_put(d, &row, &out->inserted, &out->e) == 0) {
		out->text = row.result;
		out->len = row.result_len;
		row.result = NULL;
		rc = 0;
	}
	free(row.scenario);
	free(row.metrics);
	free(row.result);
	return rc;
}

/* A result stored since its caller looked in the store (a task with its
 * id finished in between, after this one missed the flight): answered
 * from the store, nothing simulated.  1 if so. */
static int stored_since(struct task *t)
{
	struct db_sim row;
	struct err e;
	struct db *d;
	int hit = 0;

	if (t->what != SIMPOOL_RESULT || !t->id[0])
		return 0;
	err_clear(&e);
	memset(&row, 0, sizeof row);
	if ((d = db_thread(&e)) && db_sim_get(d, t->id, DB_SIM_RESULT, &row, &e) > 0 &&
	    row.result) {
		t->out->text = row.result;
		t->out->len = row.result_len;
		t->out->inserted = 0;
		row.result = NULL;
		hit = 1;
	}
	db_sim_release(&row);
	return hit;
}

static void run_task(struct solver *s, struct task *t)
{
	struct sim r;
	struct simpool_out *out = t->out;

	sim_init(&r);
	if (sim_run(t->sc, s, &r, &out->e) == 0) {
		if (t->what == SIMPOOL_RESULT) {
			run_result(t->sc, t->source, &r, out);
		} else if (t->what == SIMPOOL_REPORT) {
			out->text = report_page(t->sc, &r, &out->len);
		} else {
			out->text = pulse_csv(&r);
			out->len = out->text ? strlen(out->text) : 0;
			if (!out->text)
				err_set(&out->e, 500, "encoding the pulse failed");
		}
	}
	sim_release(&r);
}

static void *worker(void *arg)
{
	struct solver *s = solver_new();
	(void)arg;
	pthread_mutex_lock(&lock);
	for (;;) {
		while (!ring_n && !stopping)
			pthread_cond_wait(&work_cv, &lock);
		if (!ring_n && stopping)
			break;
		struct task *t = ring[ring_head];
		ring_head = (ring_head + 1) % ring_cap;
		ring_n--;
		running++;
		pthread_mutex_unlock(&lock);

		int ran = !stored_since(t);
		if (ran)
			run_task(s, t);

		pthread_mutex_lock(&lock);
		running--;
		computed += ran;
		release_followers(t, 1);
		t->done = 1;
		if (t->cb) {
			void (*cb)(void *) = t->cb;
			void *ud = t->ud;
			pthread_mutex_unlock(&lock);
			cb(ud);         /* t may be gone after this */
			pthread_mutex_lock(&lock);
		} else {
			pthread_cond_signal(&t->cv);
		}
	}
	pthread_mutex_unlock(&lock);
	solver_free(s);
	return NULL;
}

int simpool_start(int workers, int queue_cap, struct err *e)
{
	if (workers < 1 || queue_cap < 1)
		return err_set(e, 500, "simpool: need at least one worker and one slot");
	ring_cap = queue_cap;
	ring = xcalloc(ring_cap, sizeof *ring);
	threads = xcalloc(workers, sizeof *threads);
	for (n_workers = 0; n_workers < workers; n_workers++)
		if (pthread_create(&threads[n_workers], NULL, worker, NULL) != 0) {
			simpool_stop();
			return err_set(e, 500, "simpool: cannot start a thread");
		}
	return 0;
}

void simpool_stop(void)
{
	pthread_mutex_lock(&lock);
	stopping = 1;
	/* Queued tasks are refused; running ones finish. */
	while (ring_n) {
		struct task *t = ring[ring_head];
		ring_head = (ring_head + 1) % ring_cap;
		ring_n--;
		err_set(&t->out->e, 503, "the server is shutting down");
		release_followers(t, -1);
		t->done = -1;
		if (t->cb) {
			void (*cb)(void *) = t->cb;
			void *ud = t->ud;
			pthread_mutex_unlock(&lock);
			cb(ud);
			pthread_mutex_lock(&lock);
		} else {
			pthread_cond_signal(&t->cv);
		}
	}
	pthread_cond_broadcast(&work_cv);
	pthread_mutex_unlock(&lock);
	for (int i = 0; i < n_workers; i++)
		pthread_join(threads[i], NULL);
	free(threads);
	free(ring);
	threads = NULL;
	ring = NULL;
	n_workers = 0;
}

int simpool_run(const struct scenario *sc, int what, const char *source,
		struct simpool_out *out)
{
	struct task t = { .sc = sc, .what = what, .source = source, .out = out };

	memset(out, 0, sizeof *out);
	err_clear(&out->e);
	pthread_cond_init(&t.cv, NULL);
	pthread_mutex_lock(&lock);
	if (stopping || !ring) {
		pthread_mutex_unlock(&lock);
		pthread_cond_destroy(&t.cv);
		return err_set(&out->e, 503, "the server is shutting down");
	}
	if (ring_n == ring_cap) {
		pthread_mutex_unlock(&lock);
		pthread_cond_destroy(&t.cv);
		return err_set(&out->e, 429, "too many simulations queued, retry later");
	}
	ring[(ring_head + ring_n) % ring_cap] = &t;
	ring_n++;
	pthread_cond_signal(&work_cv);
	while (!t.done)
		pthread_cond_wait(&t.cv, &lock);
	pthread_mutex_unlock(&lock);
	pthread_cond_destroy(&t.cv);
	if (t.done < 0 || out->e.status) {
		free(out->text);
		out->text = NULL;
		if (!out->e.status)
			err_set(&out->e, 500, "simulation failed");
		return -1;
	}
	return 0;
}

/* Follow an identical task in flight; 1 if t now follows one. */
static int follow(struct task *t)
{
	struct task *lead = t->id[0] ? inflight_find(t->id, t->what) : NULL;

	if (!lead)
		return 0;
	t->next_follower = lead->followers;
	lead->followers = t;
	shared++;
	return 1;
}

struct simpool_task *simpool_submit(const struct scenario *sc, int what,
				    const char *source, const char *id,
				    void (*done)(void *ud), void *ud,
				    struct err *e)
{
	struct task *t = xcalloc(1, sizeof *t);
	snprintf(t->id, sizeof t->id, "%s", id ? id : "");
	/* before follow(): a pulse must not follow a result of the same id */
	t->what = what;
	t->source = source;
	pthread_mutex_lock(&lock);
	if (!stopping && ring && t->id[0]) {
		t->out = &t->own_out;
		t->cb = done;
		t->ud = ud;
		t->sc = &t->own;
		scenario_init(&t->own);
		err_clear(&t->out->e);
		if (follow(t)) {
			pthread_mutex_unlock(&lock);
			return t;
		}
	}
	pthread_mutex_unlock(&lock);
	scenario_init(&t->own);
	if (scenario_copy(&t->own, sc, e) < 0) {
		scenario_release(&t->own);
		free(t);
		return NULL;
	}
	t->sc = &t->own;
	t->what = what;
	t->out = &t->own_out;
	err_clear(&t->out->e);
	t->cb = done;
	t->ud = ud;
	pthread_mutex_lock(&lock);
	if (stopping || !ring || ring_n == ring_cap) {
		int full = !(stopping || !ring);
		pthread_mutex_unlock(&lock);
		scenario_release(&t->own);
		free(t);
		err_set(e, full ? 429 : 503, full ? "too many simulations queued, retry "
			"later" : "the server is shutting down");
		return NULL;
	}
	if (follow(t)) {            /* one came in meanwhile */
		pthread_mutex_unlock(&lock);
		return t;
	}
	ring[(ring_head + ring_n) % ring_cap] = t;
	ring_n++;
	if (t->id[0]) {
		t->next_inflight = inflight;
		inflight = t;
	}
	pthread_cond_signal(&work_cv);
	pthread_mutex_unlock(&lock);
	return t;
}

int simpool_task_result(struct simpool_task *t, struct simpool_out *out)
{
	*out = t->own_out;
	memset(&t->own_out, 0, sizeof t->own_out);
	if (t->done < 0 || out->e.status) {
		free(out->text);
		out->text = NULL;
		if (!out->e.status)
			err_set(&out->e, 500, "simulation failed");
		return -1;
	}
	return 0;
}

void simpool_task_free(struct simpool_task *t)
{
	if (!t)
		return;
	free(t->own_out.text);
	scenario_release(&t->own);
	free(t);
}

int simpool_depth(void)
{
	pthread_mutex_lock(&lock);
	int n = ring_n + running;
	pthread_mutex_unlock(&lock);
	return n;
}

long simpool_shared(void)
{
	pthread_mutex_lock(&lock);
	long n = shared;
	pthread_mutex_unlock(&lock);
	return n;
}

long simpool_computed(void)
{
	pthread_mutex_lock(&lock);
	long n = computed;
	pthread_mutex_unlock(&lock);
	return n;
}

int simpool_workers(void)
{
	return n_workers;
}
