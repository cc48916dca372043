/*
 * This file contains the problem mapping (raw outputs to objectives and
 * constraints) and the evaluator: a per-problem cache keyed by the exact
 * bits of a point, and a fixed pool of threads, each with its own context
 * (for the models: its own struct solver).
 *
 * A batch is resolved on the driving thread first: cache hits are copied,
 * repeated points are mapped onto one pending entry, and only the distinct
 * misses are handed to the pool.  So the count of computed points, like
 * every value, is the same for any number of threads.
 */
#include <assert.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "../common/err.h"
#include "problem.h"
#include "rng.h"
#include "../common/clock.h"

enum { CACHE_MAX_ENTRIES = 1 << 20 };

struct optim_eval {
	struct optim_problem p;
	int workers;
	pthread_t *th;
	void **tctx;                    /* one per thread, [0] the driver's */
	pthread_mutex_t mu;
	pthread_cond_t go, done;
	int quit;
	unsigned batch_id;
	int busy;                       /* helper threads still on the batch */
	/* the batch being computed: entry ids of the distinct misses */
	const int *todo;
	int n_todo;
	atomic_int next;
	/* cache: rows of x[n_var], raw[n_raw], ok; open-addressed index */
	int n_entries, cap_entries;
	double *ex, *eraw;
	int *eok;
	int *slot;                      /* -1 empty, else entry id */
	unsigned n_slots;
	long requested, computed;
	optim_tick_fn tick;
	void *tick_ud;
	double tick_s, last_tick;
	int stopped;
};

void optim_sample_uniform(const struct optim_problem *p, uint64_t seed,
			  uint64_t stream, int n, double *x)
{
	struct rng r;

	rng_init(&r, seed, stream, 0);
	for (int i = 0; i < n; i++)
		for (int k = 0; k < p->n_var; k++)
			x[(size_t)i * p->n_var + k] =
				p->lo[k] + rng_uniform(&r) * (p->hi[k] - p->lo[k]);
}

int optim_nf(const struct optim_problem *p)
{
	return p->weighted ? 1 : p->n_obj;
}

double optim_clamp(double v, double lo, double hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

static double violation(double v, double bound, int upper)
{
	double d = upper ? v - bound : bound - v;
	double s = fabs(bound) > 0 ? fabs(bound) : 1;
	return d / s;
}

void optim_map(const struct optim_problem *p, const double *raw, int ok,
	       double *f, double *g, double *cv)
{
	int nf = optim_nf(p);
	double sum = 0;

	if (!ok) {
		for (int i = 0; i < nf; i++)
			f[i] = OPTIM_FAILED;
		for (int j = 0; g && j < p->n_con; j++)
			g[j] = OPTIM_FAILED;
		if (cv)
			*cv = OPTIM_FAILED;
		return;
	}
	if (p->weighted) {
		double s = 0;
		for (int i = 0; i < p->n_obj; i++)
			s += p->obj_weight[i] * p->obj_sign[i] *
			     raw[p->obj_raw[i]] / p->obj_scale[i];
		f[0] = s;
	} else {
		for (int i = 0; i < p->n_obj; i++)
			f[i] = p->obj_sign[i] * raw[p->obj_raw[i]];
	}
	for (int j = 0; j < p->n_con; j++) {
		double v = raw[p->con_raw[j]], gj = -INFINITY;
		if (!isnan(p->con_hi[j]))
			gj = violation(v, p->con_hi[j], 1);
		if (!isnan(p->con_lo[j])) {
			double gl = violation(v, p->con_lo[j], 0);
			gj = gl > gj ? gl : gj;
		}
		if (!isfinite(v))
			gj = OPTIM_FAILED;
		if (g)
			g[j] = gj;
		if (gj > 0)
			sum += gj;
	}
	if (cv)
		*cv = sum <= OPTIM_CV_TOL ? 0 : sum;
}

int optim_better(double fa, double cva, double fb, double cvb)
{
	if (cva <= 0 && cvb <= 0)
		return fa < fb ? -1 : fa > fb ? 1 : 0;
	if (cva <= 0)
		return -1;
	if (cvb <= 0)
		return 1;
	return cva < cvb ? -1 : cva > cvb ? 1 : (fa < fb ? -1 : fa > fb);
}

/* ---- cache ---- */

static uint64_t hash_point(const double *x, int n)
{
	uint64_t h = 1469598103934665603ULL;
	for (int i = 0; i < n; i++) {
		uint64_t b;
		double v = x[i] == 0 ? 0 : x[i]; /* -0 and +0 alike */
		memcpy(&b, &v, sizeof(b));
		for (int k = 0; k < 8; k++) {
			h ^= (b >> (8 * k)) & 0xff;
			h *= 1099511628211ULL;
		}
	}
	return h;
}

static int same_point(const double *a, const double *b, int n)
{
	for (int i = 0; i < n; i++)
		if (!(a[i] == b[i]))
			return 0;
	return 1;
}

static void cache_clear(struct optim_eval *ev)
{
	ev->n_entries = 0;
	for (unsigned i = 0; i < ev->n_slots; i++)
		ev->slot[i] = -1;
}

/* Slot of x: holds its entry id, or -1 where it would go. */
static unsigned cache_find(const struct optim_eval *ev, const double *x)
{
	int nv = ev->p.n_var;
	unsigned mask = ev->n_slots - 1;
	unsigned i = (unsigned)hash_point(x, nv) & mask;

	while (ev->slot[i] >= 0 &&
	       !same_point(ev->ex + (size_t)ev->slot[i] * nv, x, nv))
		i = (i + 1) & mask;
	return i;
}

/* Room for n more entries (done before a batch: rows never move while the
 * pool writes into them). */
static void cache_reserve(struct optim_eval *ev, int n)
{
	int nv = ev->p.n_var, nr = ev->p.n_raw;

	if (ev->n_entries + n > CACHE_MAX_ENTRIES)
		cache_clear(ev);
	if (ev->n_entries + n > ev->cap_entries) {
		int cap = ev->cap_entries ? ev->cap_entries : 1024;
		while (cap < ev->n_entries + n)
			cap *= 2;
		ev->ex = xrealloc(ev->ex, (size_t)cap * nv * sizeof(double));
		ev->eraw = xrealloc(ev->eraw, (size_t)cap * nr * sizeof(double));
		ev->eok = xrealloc(ev->eok, (size_t)cap * sizeof(int));
		ev->cap_entries = cap;
	}
	if ((unsigned)(ev->n_entries + n) * 2 > ev->n_slots) {
		unsigned ns = ev->n_slots ? ev->n_slots : 2048;
		while ((unsigned)(ev->n_entries + n) * 2 > ns)
			ns *= 2;
		free(ev->slot);
		ev->slot = xmalloc(ns * sizeof(int));
		ev->n_slots = ns;
		for (unsigned i = 0; i < ns; i++)
			ev->slot[i] = -1;
		for (int k = 0; k < ev->n_entries; k++)
			ev->slot[cache_find(ev, ev->ex + (size_t)k * nv)] = k;
	}
}

static int cache_add(struct optim_eval *ev, unsigned s, const double *x)
{
	int k = ev->n_entries++;
	memcpy(ev->ex + (size_t)k * ev->p.n_var, x, ev->p.n_var * sizeof(double));
	ev->slot[s] = k;
	return k;
}

/* ---- pool ---- */

static void run_entry(struct optim_eval *ev, int tid, int k)
{
	const struct optim_problem *p = &ev->p;
	double *raw = ev->eraw + (size_t)k * p->n_raw;
	int ok = p->eval(p->ud, ev->tctx[tid], ev->ex + (size_t)k * p->n_var,
			 raw) == 0;

	for (int i = 0; ok && i < p->n_raw; i++)
		if (!isfinite(raw[i]))
			ok = 0;
	ev->eok[k] = ok;
}

static void work(struct optim_eval *ev, int tid)
{
	int i;
	while ((i = atomic_fetch_add(&ev->next, 1)) < ev->n_todo) {
		run_entry(ev, tid, ev->todo[i]);
		if (tid == 0 && ev->tick && clock_mono_s() - ev->last_tick >= ev->tick_s) {
			ev->last_tick = clock_mono_s();
			if (ev->tick(ev->tick_ud))
				ev->stopped = 1;
		}
	}
}

struct helper_arg {
	struct optim_eval *ev;
	int tid;
};

static void *helper(void *arg)
{
	struct helper_arg a = *(struct helper_arg *)arg;
	struct optim_eval *ev = a.ev;
	unsigned seen = 0;

	free(arg);
	pthread_mutex_lock(&ev->mu);
	for (;;) {
		while (!ev->quit && ev->batch_id == seen)
			pthread_cond_wait(&ev->go, &ev->mu);
		if (ev->quit)
			break;
		seen = ev->batch_id;
		pthread_mutex_unlock(&ev->mu);
		work(ev, a.tid);
		pthread_mutex_lock(&ev->mu);
		if (--ev->busy == 0)
			pthread_cond_signal(&ev->done);
	}
	pthread_mutex_unlock(&ev->mu);
	return NULL;
}

struct optim_eval *optim_eval_new(const struct optim_problem *p, int workers)
{
	struct optim_eval *ev = xcalloc(1, sizeof(*ev));

	ev->p = *p;
	ev->workers = workers < 1 ? 1 : workers;
	ev->tctx = xcalloc(ev->workers, sizeof(void *));
	for (int i = 0; i < ev->workers; i++)
		ev->tctx[i] = p->tctx_new ? p->tctx_new(p->ud) : NULL;
	pthread_mutex_init(&ev->mu, NULL);
	pthread_cond_init(&ev->go, NULL);
	pthread_cond_init(&ev->done, NULL);
	ev->th = xcalloc(ev->workers, sizeof(pthread_t));
	for (int i = 1; i < ev->workers; i++) {
		struct helper_arg *a = xmalloc(sizeof(*a));
		a->ev = ev;
		a->tid = i;
		if (pthread_create(&ev->th[i], NULL, helper, a) != 0) {
			/* out of threads: evaluate on the i running ones (the
			 * batch hands points out from one cursor, so the
			 * answers do not depend on how many there are) */
			free(a);
			for (int k = i; k < ev->workers; k++)
				if (p->tctx_free)
					p->tctx_free(p->ud, ev->tctx[k]);
			ev->workers = i;
			break;
		}
	}
	ev->tick_s = 1.0;
	ev->last_tick = clock_mono_s();
	return ev;
}

void optim_eval_free(struct optim_eval *ev)
{
	if (!ev)
		return;
	pthread_mutex_lock(&ev->mu);
	ev->quit = 1;
	pthread_cond_broadcast(&ev->go);
	pthread_mutex_unlock(&ev->mu);
	for (int i = 1; i < ev->workers; i++)
		pthread_join(ev->th[i], NULL);
	for (int i = 0; i < ev->workers; i++)
		if (ev->p.tctx_free)
			ev->p.tctx_free(ev->p.ud, ev->tctx[i]);
	pthread_mutex_destroy(&ev->mu);
	pthread_cond_destroy(&ev->go);
	pthread_cond_destroy(&ev->done);
	free(ev->th);
	free(ev->tctx);
	free(ev->ex);
	free(ev->eraw);
	free(ev->eok);
	free(ev->slot);
	free(ev);
}

const struct optim_problem *optim_eval_problem(const struct optim_eval *ev)
{
	return &ev->p;
}

void optim_eval_set_tick(struct optim_eval *ev, optim_tick_fn fn, void *ud,
			 double tick_s)
{
	ev->tick = fn;
	ev->tick_ud = ud;
	ev->tick_s = tick_s;
}

int optim_eval_stopped(const struct optim_eval *ev)
{
	return ev->stopped;
}

void optim_eval_stop(struct optim_eval *ev)
{
	ev->stopped = 1;
}

int optim_eval_poll(struct optim_eval *ev)
{
	if (ev->tick && !ev->stopped && clock_mono_s() - ev->last_tick >= ev->tick_s) {
		ev->last_tick = clock_mono_s();
		if (ev->tick(ev->tick_ud))
			ev->stopped = 1;
	}
	return ev->stopped;
}

static void run_batch(struct optim_eval *ev, const int *todo, int n)
{
	ev->todo = todo;
	ev->n_todo = n;
	atomic_store(&ev->next, 0);
	if (ev->workers > 1 && n > 1) {
		pthread_mutex_lock(&ev->mu);
		ev->busy = ev->workers - 1;
		ev->batch_id++;
		pthread_cond_broadcast(&ev->go);
		pthread_mutex_unlock(&ev->mu);
		work(ev, 0);
		pthread_mutex_lock(&ev->mu);
		while (ev->busy > 0)
			pthread_cond_wait(&ev->done, &ev->mu);
		pthread_mutex_unlock(&ev->mu);
	} else {
		work(ev, 0);
	}
}

void optim_eval_points(struct optim_eval *ev, int n, const double *x,
		       double *raw, double *f, double *g, double *cv)
{
	const struct optim_problem *p = &ev->p;
	int nv = p->n_var, nr = p->n_raw, nf = optim_nf(p);
	int *ent = xmalloc((n ? n : 1) * sizeof(int));
	int *todo = xmalloc((n ? n : 1) * sizeof(int));
	int n_todo = 0;

	ev->requested += n;
	cache_reserve(ev, n);
	for (int i = 0; i < n; i++) {
		unsigned s = cache_find(ev, x + (size_t)i * nv);
		if (ev->slot[s] >= 0) {
			ent[i] = ev->slot[s];
		} else {
			ent[i] = cache_add(ev, s, x + (size_t)i * nv);
			ev->eok[ent[i]] = 0;
			todo[n_todo++] = ent[i];
		}
	}
	if (ev->stopped) {
		/* Stopped: leave the misses failed and forget them, so a
		 * stopped run never caches a point it did not compute. */
		for (int i = 0; i < n_todo; i++)
			ev->eok[todo[i]] = 0;
	} else {
		run_batch(ev, todo, n_todo);
		ev->computed += n_todo;
	}
	for (int i = 0; i < n; i++) {
		const double *r = ev->eraw + (size_t)ent[i] * nr;
		int ok = ev->eok[ent[i]];
		if (raw)
			memcpy(raw + (size_t)i * nr, r, nr * sizeof(double));
		optim_map(p, r, ok, f + (size_t)i * nf,
			  g ? g + (size_t)i * p->n_con : NULL, cv ? cv + i : NULL);
	}
	if (ev->stopped && n_todo)
		cache_clear(ev);
	if (ev->tick && !ev->stopped && clock_mono_s() - ev->last_tick >= ev->tick_s) {
		ev->last_tick = clock_mono_s();
		if (ev->tick(ev->tick_ud))
			ev->stopped = 1;
	}
	free(ent);
	free(todo);
}

int optim_eval_lookup(struct optim_eval *ev, const double *x, double *raw,
		      int *ok)
{
	unsigned s;

	if (!ev->n_slots)
		return 0;
	s = cache_find(ev, x);
	if (ev->slot[s] < 0)
		return 0;
	if (raw)
		memcpy(raw, ev->eraw + (size_t)ev->slot[s] * ev->p.n_raw,
		       ev->p.n_raw * sizeof(double));
	if (ok)
		*ok = ev->eok[ev->slot[s]];
	return 1;
}

void optim_eval_seed(struct optim_eval *ev, const double *x,
		     const double *raw, int ok)
{
	unsigned s;
	int k;

	cache_reserve(ev, 1);
	s = cache_find(ev, x);
	k = ev->slot[s] >= 0 ? ev->slot[s] : cache_add(ev, s, x);
	memcpy(ev->eraw + (size_t)k * ev->p.n_raw, raw,
	       ev->p.n_raw * sizeof(double));
	ev->eok[k] = ok;
}

int optim_eval_n_cached(const struct optim_eval *ev)
{
	return ev->n_entries;
}

void optim_eval_cached(const struct optim_eval *ev, int k, const double **x,
		       const double **raw, int *ok)
{
	assert(k >= 0 && k < ev->n_entries);
	*x = ev->ex + (size_t)k * ev->p.n_var;
	*raw = ev->eraw + (size_t)k * ev->p.n_raw;
	*ok = ev->eok[k];
}

long optim_eval_requested(const struct optim_eval *ev)
{
	return ev->requested;
}

long optim_eval_computed(const struct optim_eval *ev)
{
	return ev->computed;
}

void optim_eval_set_counts(struct optim_eval *ev, long requested,
			   long computed)
{
	ev->requested = requested;
	ev->computed = computed;
}
