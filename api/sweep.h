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
#include "../study/sweep.h"

/* The CLI's bound on a grid (a job's is smaller, api/sweep.c). */
#define SWEEP_MAX_POINTS 10000000L

/* Parse and check a spec (every grid value range-checked up front);
 * max_points bounds the grid.  0 ok, -1 with e naming the field. */
int sweep_from_json(json_t *spec, long max_points, struct sweep *sw,
		    struct err *e);
/* Free the axes and the base scenario (also after a failed parse). */
void sweep_release(struct sweep *sw);
/* The canonical spec: the base scenario's canonical form plus the grid
 * (each axis as its explicit list, or as {from, to, step} when given so)
 * and grid_order; new reference. */
json_t *sweep_canonical(const struct sweep *sw);

/* A canonical spec (sweep_canonical, e.g. a job's problem) read back
 * into sw, the axes in grid_order.  0, or -1 with e set. */
int sweep_from_canonical(json_t *c, struct sweep *sw, struct err *e);
/* Either form: canonical when it has grid_order, else a spec as the
 * user wrote it (bounded by max_points). */
int sweep_from_any(json_t *spec, long max_points, struct sweep *sw, struct err *e);

/* The value of axis name in a line's "scenario" (model m's): under
 * "design" for a design factor, "params" for a parameter, else at the top
 * (issue 25: as in every other result).  Borrowed, or NULL. */
json_t *sweep_line_axis(json_t *scenario, const struct model *m, const char *name);
/* One run's line: {"index", "id", "scenario": {model, speed_kmh, the swept
 * scenario fields, "design": {swept factors}, "params": {swept
 * parameters}}, "metrics" (those of the sweep's "metrics" list when it
 * has one), "valid"}.  New reference. */
json_t *sweep_line(const struct sweep *sw, long idx, const struct scenario *sc,
		   const struct sim *r);

/* The encode step of a struct sweep_sink (study/sweep.h): point idx's
 * JSON Lines text (sweep_line, or {"index", "error", "field"} when the run
 * failed with e), compact, without newline; a malloc'd char *.  Written
 * by the streaming writer (sweep_line_write).  Thread-safe. */
void *sweep_line_text(const struct sweep *sw, long idx,
		      const struct scenario *sc, const struct sim *r,
		      const struct err *e);

/* sweep_line_text's text appended to b: the streaming writer (no JSON
 * tree), byte for byte what sweep_line_text_tree gives. */
void sweep_line_write(struct strbuf *b, const struct sweep *sw, long idx,
		      const struct scenario *sc, const struct sim *r,
		      const struct err *e);
/* The same text through jansson (sweep_line, or the failed run's object,
 * dumped with json_dump_exact): the reference the writer is tested
 * against; malloc'd. */
char *sweep_line_text_tree(const struct sweep *sw, long idx,
			   const struct scenario *sc, const struct sim *r,
			   const struct err *e);

/* A sweep job's result document: count rows, of them done ran and failed
 * failed, the swept fields and the links to the rows of job id.  New
 * reference. */
json_t *sweep_summary(const struct sweep *sw, const char *id, long count, long done,
		      long failed, double wall_s);

extern const struct job_kind job_kind_sweep;

#endif
