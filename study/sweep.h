/*
 * sweep.h - a grid of runs over scenario fields (SPEC 6) as plain data,
 * and the engine that runs it on a thread pool.  Parsing a sweep spec,
 * its canonical form and the JSON of a point are api/sweep.h's.
 *
 * A sweep is a base scenario and up to SWEEP_MAX_AXES axes, each a field
 * scenario_set knows (speed_kmh, a design factor, a parameter) with its
 * list of values.  Points are numbered in grid order: axis 0 varies
 * slowest, the last axis fastest.
 */
#ifndef CRASHPULSE_STUDY_SWEEP_H
#define CRASHPULSE_STUDY_SWEEP_H

#include "sim.h"
#include "study.h"

enum { SWEEP_MAX_AXES = 8, SWEEP_MAX_CASES = 8 };

/* The axis named SWEEP_LOAD_CASES runs over the sweep's load cases (SPEC
 * 12): value i is case i, which sets the point's speed and partner. */
#define SWEEP_LOAD_CASES "load_cases"

struct sweep_axis {
	char name[64];
	int n;
	double *v;          /* n values, malloc'd, owned by the sweep */
	/* Given as {from, to, step} (v[i] = from + i * step): the canonical
	 * form keeps it so, not as n numbers. */
	int ranged;
	double from, to, step;
};

struct sweep {
	struct scenario base;
	int n_case;
	struct scenario_case cases[SWEEP_MAX_CASES];
	int n_axes;
	struct sweep_axis axes[SWEEP_MAX_AXES];
	long total;         /* product of the axes' n */
	/* "metrics" (issue 24): the metrics a point's line carries; empty
	 * (the default): every metric and the energy account.
	 * metrics_skip: the metric parts (enum metrics_part) none of them
	 * needs, which the runs leave out (struct sim's metrics_skip). */
	struct metric_list metrics;
	unsigned metrics_skip;
};

/* Free the axes' values (not the base scenario: its model data is
 * api/'s, see sweep_release in api/sweep.h). */
void sweep_axes_release(struct sweep *sw);

/* Point idx (0 <= idx < total) as a scenario: the base with every axis
 * set.  Shares the base's model data.  The values must have been checked
 * with scenario_set before (the parser does). */
void sweep_point(const struct sweep *sw, long idx, struct scenario *sc);

/* Where the points of a run go. */
struct sweep_sink {
	/* Called on a worker thread (so it must be thread-safe) once per
	 * point: turn its run into the item emit gets, e.g. its JSON line.
	 * r is the run, or NULL when it failed with e.  Returns a malloc'd
	 * item; the engine frees it after emit (or unemitted, on a stop). */
	void *(*encode)(const struct sweep *sw, long idx,
			const struct scenario *sc, const struct sim *r,
			const struct err *e);
	/* Called on the calling thread, strictly in index order.  Returns
	 * non-zero to stop the run at once. */
	int (*emit)(void *ud, long idx, void *item);
	void *ud;
};

/* Run points [start, total) on ctx->workers threads into sink.  Progress
 * (done = points emitted including the first `start`, planned = total,
 * elapsed and ETA from this run's own rate) is reported through ctx after
 * every emitted point: runners throttle it.  Cancellation is polled on
 * the calling thread; a cancelled run still emits the points already
 * being computed, in order, so output stays a prefix of the grid.
 * *emitted gets the number of points emitted by this call.
 * 0 when every point was emitted; -1 with e->status ERR_CANCELLED when
 * cancelled or stopped by emit. */
int sweep_run(const struct sweep *sw, long start, const struct sweep_sink *sink,
	      const struct study_ctx *ctx, long *emitted, struct err *e);

/* As sweep_run for points [start, end) only (a shard); progress counts
 * against end. */
int sweep_run_range(const struct sweep *sw, long start, long end,
		    const struct sweep_sink *sink, const struct study_ctx *ctx,
		    long *emitted, struct err *e);

/* Shard k of n (0 <= k < n) of a grid of total points: the points
 * [*start, *end).  Shards are contiguous, in grid order, cover the grid
 * once and differ in size by at most one point. */
void sweep_shard_range(long total, int k, int n, long *start, long *end);

#endif
