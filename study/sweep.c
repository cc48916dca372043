/*
 * This file contains the sweep engine (study/sweep.h): the point
 * enumeration and a thread pool whose workers run points out of order
 * while the calling thread hands them to the sink strictly in order.
 *
 * Workers run at most SWEEP_WINDOW points ahead of the last one emitted,
 * so a slow point holds back memory, not correctness.  Only the calling
 * thread talks to the runner (progress, cancellation): a job's
 * cancellation poll reads its database connection, which is not the
 * workers' to use.
 */
#include <assert.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "sweep.h"
#include "../common/clock.h"

enum { SWEEP_WINDOW = 4096, SWEEP_MAX_WORKERS = 64 };

void sweep_axes_release(struct sweep *sw)
{
	for (int a = 0; a < sw->n_axes; a++) {
		free(sw->axes[a].v);
		sw->axes[a].v = NULL;
	}
	sw->n_axes = 0;
	sw->total = 0;
}

void sweep_point(const struct sweep *sw, long idx, struct scenario *sc)
{
	*sc = sw->base;
	for (int a = sw->n_axes - 1; a >= 0; a--) {
		const struct sweep_axis *ax = &sw->axes[a];
		/* values were checked when the sweep was parsed */
		if (strcmp(ax->name, SWEEP_LOAD_CASES) == 0) {
			const struct scenario_case *c = &sw->cases[(int)ax->v[idx % ax->n]];
			sc->load_case = c->lc;
			scenario_set(sc, "speed_kmh", c->speed_kmh, NULL);
		} else {
			scenario_set(sc, ax->name, ax->v[idx % ax->n], NULL);
		}
		idx /= ax->n;
	}
}

struct pool {
	const struct sweep *sw;
	const struct sweep_sink *sink;
	long next, end, emitted;
	void *slot[SWEEP_WINDOW];
	int stop;           /* take no new point: cancelled or emit stopped */
	int quit;           /* the emitter is done: leave at once */
	pthread_mutex_t mu;
	pthread_cond_t done_cv, room_cv;
};

static void *run_point(const struct sweep *sw, const struct sweep_sink *sink,
		       long idx, struct solver *s, struct sim *r)
{
	struct scenario sc;
	struct err e;

	err_clear(&e);
	sweep_point(sw, idx, &sc);
	if (sim_run(&sc, s, r, &e))
		return sink->encode(sw, idx, &sc, NULL, &e);
	return sink->encode(sw, idx, &sc, r, &e);
}

/* The next index to run, or -1 when there is none (called locked). */
static long pool_take(struct pool *p)
{
	while (!p->quit && !p->stop && p->next < p->end &&
	       p->next >= p->emitted + SWEEP_WINDOW)
		pthread_cond_wait(&p->room_cv, &p->mu);
	if (p->quit || p->stop || p->next >= p->end)
		return -1;
	return p->next++;
}

static void *pool_worker(void *arg)
{
	struct pool *p = arg;
	struct solver *s = solver_new();
	struct sim r;
	long idx;

	sim_init(&r);
	r.metrics_skip = p->sw->metrics_skip;
	r.lean = 1;     /* a sweep's line reads the metrics and validity only */
	pthread_mutex_lock(&p->mu);
	while ((idx = pool_take(p)) >= 0) {
		pthread_mutex_unlock(&p->mu);
		void *item = run_point(p->sw, p->sink, idx, s, &r);
		pthread_mutex_lock(&p->mu);
		p->slot[idx % SWEEP_WINDOW] = item;
		pthread_cond_broadcast(&p->done_cv);
	}
	pthread_mutex_unlock(&p->mu);
	sim_release(&r);
	solver_free(s);
	return NULL;
}

/* Poll the runner without holding the pool's lock (called locked). */
static void pool_poll_cancel(struct pool *p, const struct study_ctx *ctx)
{
	pthread_mutex_unlock(&p->mu);
	int c = study_cancelled(ctx);
	pthread_mutex_lock(&p->mu);
	if (c) {
		p->stop = 1;
		pthread_cond_broadcast(&p->room_cv);
	}
}

/* The next item in order, or NULL once stopped with nothing left in
 * flight (called locked; polls for cancellation while waiting). */
static void *pool_wait_next(struct pool *p, const struct study_ctx *ctx)
{
	void *item;

	while (!(item = p->slot[p->emitted % SWEEP_WINDOW])) {
		if (p->stop && p->next <= p->emitted)
			return NULL;
		struct timespec ts;
		clock_gettime(CLOCK_REALTIME, &ts);
		ts.tv_nsec += 100000000;
		if (ts.tv_nsec >= 1000000000) {
			ts.tv_sec++;
			ts.tv_nsec -= 1000000000;
		}
		if (pthread_cond_timedwait(&p->done_cv, &p->mu, &ts) != 0)
			pool_poll_cancel(p, ctx);
	}
	p->slot[p->emitted % SWEEP_WINDOW] = NULL;
	return item;
}

static void report(const struct study_ctx *ctx, long start, long done,
		   long total, double t0)
{
	double el = clock_mono_s() - t0;
	struct study_progress sp = {
		.done = done, .planned = total, .n_stages = 1, .elapsed_s = el,
		.eta_s = done > start ? el * (double)(total - done) / (double)(done - start)
				      : -1,
	};
	study_report(ctx, &sp);
}

/* Emit in order until the end or a stop; returns the count emitted. */
static long pool_emit(struct pool *p, const struct study_ctx *ctx, long start)
{
	double t0 = clock_mono_s();
	long count = 0;
	void *item;

	pthread_mutex_lock(&p->mu);
	while (p->emitted < p->end && (item = pool_wait_next(p, ctx))) {
		long idx = p->emitted++;
		pthread_cond_broadcast(&p->room_cv);
		pthread_mutex_unlock(&p->mu);
		int halt = p->sink->emit(p->sink->ud, idx, item);
		free(item);
		count++;
		report(ctx, start, idx + 1, p->end, t0);
		pthread_mutex_lock(&p->mu);
		if (halt)
			break;
		if (!p->stop)
			pool_poll_cancel(p, ctx);
	}
	p->quit = 1;
	pthread_cond_broadcast(&p->room_cv);
	pthread_mutex_unlock(&p->mu);
	return count;
}

/* One worker: the points run on the calling thread, each emitted as it
 * is done -- the same items in the same order as the pool gives, without
 * a thread to hand each point over (two context switches a point,
 * measured as several per cent of a --workers 1 sweep).  Cancellation is
 * polled before each point, as often as the pool polls it.  Returns the
 * count emitted. */
static long run_inline(const struct sweep *sw, const struct sweep_sink *sink,
		       const struct study_ctx *ctx, long start, long end)
{
	struct solver *s = solver_new();
	struct sim r;
	double t0 = clock_mono_s();
	long count = 0;

	sim_init(&r);
	r.metrics_skip = sw->metrics_skip;
	r.lean = 1;
	for (long idx = start; idx < end && !study_cancelled(ctx); idx++) {
		void *item = run_point(sw, sink, idx, s, &r);
		int halt = sink->emit(sink->ud, idx, item);
		free(item);
		count++;
		report(ctx, start, idx + 1, end, t0);
		if (halt)
			break;
	}
	sim_release(&r);
	solver_free(s);
	return count;
}

void sweep_shard_range(long total, int k, int n, long *start, long *end)
{
	assert(n >= 1 && k >= 0 && k < n);
	/* k * total / n without overflow for any grid this program takes */
	*start = (long)((long long)total * k / n);
	*end = (long)((long long)total * (k + 1) / n);
}

int sweep_run(const struct sweep *sw, long start, const struct sweep_sink *sink,
	      const struct study_ctx *ctx, long *emitted, struct err *e)
{
	return sweep_run_range(sw, start, sw->total, sink, ctx, emitted, e);
}

int sweep_run_range(const struct sweep *sw, long start, long end,
		    const struct sweep_sink *sink, const struct study_ctx *ctx,
		    long *emitted, struct err *e)
{
	pthread_t th[SWEEP_MAX_WORKERS];
	int nth = ctx->workers < 1 ? 1 : ctx->workers > SWEEP_MAX_WORKERS
		  ? SWEEP_MAX_WORKERS : ctx->workers;

	assert(start >= 0 && start <= end && end <= sw->total);
	if (nth == 1) {
		*emitted = run_inline(sw, sink, ctx, start, end);
		if (start + *emitted < end)
			return err_set(e, ERR_CANCELLED, "sweep cancelled after %ld of %ld runs",
				       start + *emitted, end);
		return 0;
	}
	struct pool *p = xcalloc(1, sizeof(*p));
	p->sw = sw;
	p->sink = sink;
	p->next = p->emitted = start;
	assert(start >= 0 && start <= end && end <= sw->total);
	p->end = end;
	pthread_mutex_init(&p->mu, NULL);
	pthread_cond_init(&p->done_cv, NULL);
	pthread_cond_init(&p->room_cv, NULL);
	/* as many workers as start (fewer run the same points, slower);
	 * none: an error, nothing emitted */
	int started = 0;
	while (started < nth && pthread_create(&th[started], NULL, pool_worker, p) == 0)
		started++;
	*emitted = started ? pool_emit(p, ctx, start) : 0;
	for (int i = 0; i < started; i++)
		pthread_join(th[i], NULL);
	for (int i = 0; i < SWEEP_WINDOW; i++)
		free(p->slot[i]);
	pthread_mutex_destroy(&p->mu);
	pthread_cond_destroy(&p->done_cv);
	pthread_cond_destroy(&p->room_cv);
	free(p);
	if (!started)
		return err_set(e, ERR_INTERNAL, "sweep: cannot start a worker thread");
	if (start + *emitted < end)
		return err_set(e, ERR_CANCELLED, "sweep cancelled after %ld of %ld runs",
			       start + *emitted, end);
	return 0;
}
