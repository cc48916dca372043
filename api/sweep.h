/*
 * sweep.h - grid runs over scenario fields (SPEC 6, `crashpulse sweep` and
 * POST /api/v1/sweeps).
 *
 * A sweep spec is a scenario with a `grid` object mapping each swept field
 * (speed_kmh, a design factor, a parameter; see scenario_set) to a list of
 * values or to {"from": a, "to": b, "step": h}.  Points are numbered in
 * grid order: the first key of `grid` varies slowest.
 */
#ifndef CRASHPULSE_SWEEP_H
#define CRASHPULSE_SWEEP_H

#include "scenario.h"
#include "job.h"

enum { SWEEP_MAX_AXES = 8 };
#define SWEEP_MAX_POINTS 10000000L

struct sweep_axis {
	char name[64];
	int n;
	double *v;
};

struct sweep {
	struct scenario base;
	int n_axes;
	struct sweep_axis axes[SWEEP_MAX_AXES];
	long total;
};

/* Parse and check a spec (every grid value range-checked up front);
 * max_points bounds the grid.  0 ok, -1 with e naming the field. */
int sweep_from_json(json_t *spec, long max_points, struct sweep *sw,
		    struct err *e);
void sweep_release(struct sweep *sw);
/* The canonical spec: the base scenario's canonical form plus the grid
 * with every axis as an explicit list, new reference. */
json_t *sweep_canonical(const struct sweep *sw);

/* Point idx as a scenario (shares the base's model data). */
void sweep_point(const struct sweep *sw, long idx, struct scenario *sc);

/* One run's line: {"index", "id", "scenario": {model, speed_kmh and the
 * swept fields}, "metrics"}.  New reference. */
json_t *sweep_line(const struct sweep *sw, long idx, const struct scenario *sc,
		   const struct sim *r);

/* Run points [start, total) on `workers` threads; emit(ud, idx, line) is
 * called from the calling thread strictly in index order (line: compact
 * JSON text without newline; emit returns non-zero to stop).  A failing
 * run emits {"index", "error"} instead.  Stops early when *stop becomes
 * non-zero.  progress(ud, done, total) is called after each emitted line.
 * Returns the number of points emitted. */
long sweep_run(const struct sweep *sw, long start, int workers,
	       int (*emit)(void *ud, long idx, const char *line),
	       void (*progress)(void *ud, long done, long total),
	       void *ud, volatile int *stop);

/* A sweep result (the job's result: {"count", "runs": [lines]}) as CSV with
 * a header (index, id, swept fields, scalar metrics), or as JSON Lines;
 * malloc'd. */
char *sweep_result_csv(json_t *result);
char *sweep_result_jsonl(json_t *result);

extern const struct job_kind job_kind_sweep;

#endif
