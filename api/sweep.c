/*
 * This file contains the JSON edge of sweeps (sweep.h): parsing and
 * checking a spec, its canonical form, the JSON line of a point and the
 * "sweep" job kind.  The grid and the engine that runs it are
 * study/sweep.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "budget.h"
#include "sweep.h"
#include "../common/clock.h"
#include "../db/db.h"
#include "../study/executor.h"
#include <sys/stat.h>

static const char *const sweep_extra[] = {"grid", NULL};

static int axis_values(json_t *v, const char *name, struct sweep_axis *ax,
		       long max_points, struct err *e)
{
	char field[96];

	snprintf(field, sizeof(field), "grid.%s", name);
	if (json_is_array(v)) {
		size_t n = json_array_size(v);
		if (n == 0 || (long)n > max_points)
			return err_field(e, 400, field, "'%s' must list 1 to %ld values",
					 field, max_points);
		ax->v = xmalloc(sizeof(double) * n);
		for (size_t i = 0; i < n; i++) {
			json_t *x = json_array_get(v, i);
			if (!json_is_number(x))
				return err_field(e, 400, field, "'%s[%zu]' must be a number",
						 field, i);
			ax->v[i] = json_number_value(x);
		}
		ax->n = (int)n;
		return 0;
	}
	if (!json_is_object(v))
		return err_field(e, 400, field, "'%s' must be a list of values or "
				 "{\"from\": a, \"to\": b, \"step\": h}", field);
	json_t *f = json_object_get(v, "from"), *t = json_object_get(v, "to");
	json_t *s = json_object_get(v, "step");
	if (!json_is_number(f) || !json_is_number(t) || !json_is_number(s) ||
	    json_object_size(v) != 3)
		return err_field(e, 400, field, "'%s' must be {\"from\": a, \"to\": b, "
				 "\"step\": h} with three numbers", field);
	double a = json_number_value(f), b = json_number_value(t);
	double h = json_number_value(s);
	if (!(h > 0) || !(b >= a))
		return err_field(e, 400, field, "'%s' needs step > 0 and to >= from "
				 "(got from %g, to %g, step %g)", field, a, b, h);
	double cnt = floor((b - a) / h + 1e-9) + 1;
	if (cnt > (double)max_points)
		return err_field(e, 413, field, "'%s' has %.6g values, at most %ld",
				 field, cnt, max_points);
	ax->n = (int)cnt;
	ax->ranged = 1;
	ax->from = a;
	ax->to = b;
	ax->step = h;
	ax->v = xmalloc(sizeof(double) * (size_t)ax->n);
	for (int i = 0; i < ax->n; i++)
		ax->v[i] = a + i * h; /* from + i*step: no accumulated drift */
	return 0;
}

int sweep_from_json(json_t *spec, long max_points, struct sweep *sw,
		    struct err *e)
{
	const char *key;
	json_t *v, *grid;

	memset(sw, 0, sizeof(*sw));
	if (scenario_from_json(spec, sweep_extra, &sw->base, e))
		return -1;
	grid = json_object_get(spec, "grid");
	if (!json_is_object(grid) || json_object_size(grid) == 0)
		return err_field(e, 400, "grid", "'grid' must be an object mapping "
				 "each swept field to a list or {from, to, step}");
	if (json_object_size(grid) > SWEEP_MAX_AXES)
		return err_field(e, 400, "grid", "'grid' may sweep at most %d fields",
				 SWEEP_MAX_AXES);
	sw->total = 1;
	json_object_foreach(grid, key, v) {
		struct sweep_axis *ax = &sw->axes[sw->n_axes++];
		char field[96];
		double dummy;
		snprintf(ax->name, sizeof(ax->name), "%s", key);
		snprintf(field, sizeof(field), "grid.%s", key);
		if (scenario_get(&sw->base, key, &dummy))
			return err_field(e, 400, field, "'%s': '%s' is not a field of "
					 "model '%s' (speed_kmh, vehicle_mass_kg, end_time_s, "
					 "a design factor or a parameter)", field, key,
					 sw->base.model->id);
		if (axis_values(v, key, ax, max_points, e))
			return -1;
		struct scenario probe = sw->base;
		for (int i = 0; i < ax->n; i++) {
			if (scenario_set(&probe, key, ax->v[i], e)) {
				char msg[sizeof(e->msg)];
				snprintf(msg, sizeof(msg), "%s", e->msg);
				return err_field(e, 400, field, "'%s[%d]': %s", field, i, msg);
			}
		}
		if ((double)sw->total * ax->n > (double)max_points)
			return err_field(e, 413, "grid", "the grid has more than %ld "
					 "points", max_points);
		sw->total *= ax->n;
	}
	return 0;
}

void sweep_release(struct sweep *sw)
{
	sweep_axes_release(sw);
	scenario_release(&sw->base);
	memset(sw, 0, sizeof(*sw));
}

json_t *sweep_canonical(const struct sweep *sw)
{
	json_t *c = scenario_canonical(&sw->base), *g = json_object();
	for (int a = 0; a < sw->n_axes; a++) {
		const struct sweep_axis *ax = &sw->axes[a];
		json_t *l;
		if (ax->ranged) {
			/* a 200k-value axis stays three numbers in the job */
			l = json_pack("{s:f, s:f, s:f}", "from", ax->from, "to", ax->to,
				      "step", ax->step);
		} else {
			l = json_array();
			for (int i = 0; i < ax->n; i++)
				json_array_append_new(l, json_real(ax->v[i]));
		}
		json_object_set_new(g, ax->name, l);
	}
	/* keep the axis order: it is the grid order */
	json_t *order = json_array();
	for (int a = 0; a < sw->n_axes; a++)
		json_array_append_new(order, json_string(sw->axes[a].name));
	json_object_set_new(c, "grid", g);
	json_object_set_new(c, "grid_order", order);
	return c;
}

json_t *sweep_line(const struct sweep *sw, long idx, const struct scenario *sc,
		   const struct sim *r)
{
	char id[65];
	json_t *o = json_object(), *s = json_object();

	scenario_id(sc, id);
	json_object_set_new(o, "index", json_integer(idx));
	json_object_set_new(o, "id", json_string(id));
	json_object_set_new(s, "model", json_string(sc->model->id));
	json_object_set_new(s, "speed_kmh", json_real(sc->speed_kmh));
	for (int a = 0; a < sw->n_axes; a++) {
		double v = 0;
		scenario_get(sc, sw->axes[a].name, &v);
		json_object_set_new(s, sw->axes[a].name, json_real(v));
	}
	json_object_set_new(o, "scenario", s);
	json_object_set_new(o, "metrics", metrics_encode(&r->mi, &r->mx));
	/* a grid reaches the corners of the design box, where runs can be
	 * invalid (models/validity.h): each row says so (a sweep has no
	 * constraints, so no "feasible") */
	json_object_set_new(o, "valid", json_boolean(r->val.valid));
	return o;
}

void *sweep_line_text(const struct sweep *sw, long idx,
		      const struct scenario *sc, const struct sim *r,
		      const struct err *e)
{
	json_t *line;
	char *text;

	if (r)
		line = sweep_line(sw, idx, sc, r);
	else
		line = json_pack("{s:I, s:s, s:s}", "index", (json_int_t)idx,
				 "error", e->msg, "field", e->field);
	text = json_dump_exact(line, 0);
	json_decref(line);
	return text;
}

/* ---- the "sweep" job kind ---- */

#define SWEEP_JOB_MAX_POINTS 200000L

static json_t *sweep_validate(json_t *body, struct err *e)
{
	struct sweep sw;
	json_t *c = NULL;

	if (sweep_from_json(body, SWEEP_JOB_MAX_POINTS, &sw, e) == 0 &&
	    budget_check(BUDGET_SWEEP_SAMPLES, "grid", (double)sw.total *
			 (sw.base.end_time_s * sw.base.sample_rate_hz + 1), e) == 0)
		c = sweep_canonical(&sw);
	sweep_release(&sw);
	return c;
}

int sweep_from_canonical(json_t *c, struct sweep *sw, struct err *e)
{
	json_t *copy = json_deep_copy(c), *order = json_object_get(c, "grid_order");
	json_t *g = json_object_get(c, "grid"), *ordered = json_object();
	int rc;

	for (size_t i = 0; i < json_array_size(order); i++) {
		const char *n = json_string_value(json_array_get(order, i));
		if (n)
			json_object_set(ordered, n, json_object_get(g, n));
	}
	json_object_set_new(copy, "grid", ordered);
	json_object_del(copy, "grid_order");
	rc = sweep_from_json(copy, SWEEP_JOB_MAX_POINTS, sw, e);
	json_decref(copy);
	return rc;
}

int sweep_from_any(json_t *spec, long max_points, struct sweep *sw, struct err *e)
{
	if (json_object_get(spec, "grid_order"))
		return sweep_from_canonical(spec, sw, e);
	return sweep_from_json(spec, max_points, sw, e);
}

static long sweep_cost(json_t *canonical)
{
	json_t *g = json_object_get(canonical, "grid");
	const char *k;
	json_t *v;
	long n = 1;
	json_object_foreach(g, k, v) {
		if (json_is_array(v)) {
			n *= (long)json_array_size(v);
			continue;
		}
		double a = json_number_value(json_object_get(v, "from"));
		double b = json_number_value(json_object_get(v, "to"));
		double h = json_number_value(json_object_get(v, "step"));
		n *= (long)(floor((b - a) / h + 1e-9) + 1);
	}
	return n;
}

/* The job's side of a run.  Rows go to the store (db sweep_rows) in
 * batches, one transaction each, and the next index is checkpointed after
 * every batch, so neither the job nor its document holds the grid:
 * memory is the engine's window plus one batch.  Progress is passed on at
 * most every half second (each one is a database write). */
#define SWEEP_JOB_BATCH 1000
#define SWEEP_JOB_FLUSH_S 0.5
#define SWEEP_JOB_CHECKPOINT 1

struct sweep_job {
	const struct study_ctx *c;
	struct db *d;
	char *batch[SWEEP_JOB_BATCH];
	int n_batch;
	long first;             /* grid index of batch[0] */
	long ok, failed;        /* rows stored before this batch */
	long batch_failed;
	int no_checkpoint;      /* importing shard outputs: keep the array's */
	double last, last_flush;
	struct err store;       /* the first storage failure */
};

/* An item is the line with a leading '0' (ran) or '1' (failed). */
static void *sweep_job_encode(const struct sweep *sw, long idx,
			      const struct scenario *sc, const struct sim *r,
			      const struct err *e)
{
	char *text = sweep_line_text(sw, idx, sc, r, e);
	size_t n = strlen(text);
	char *item = xmalloc(n + 2);
	item[0] = r ? '0' : '1';
	memcpy(item + 1, text, n + 1);
	free(text);
	return item;
}

static void sweep_job_checkpoint(struct sweep_job *sj)
{
	json_t *cp = json_pack("{s:i, s:s, s:I, s:I, s:I}", "checkpoint",
			       SWEEP_JOB_CHECKPOINT, "study", "sweep-rows",
			       "next", (json_int_t)(sj->first),
			       "ok", (json_int_t)sj->ok, "failed", (json_int_t)sj->failed);
	if (sj->c->checkpoint && !sj->no_checkpoint) {
		char *t = json_dumps(cp, JSON_COMPACT);
		sj->c->checkpoint(sj->c->ud, t, strlen(t));
		free(t);
	}
	json_decref(cp);
}

/* Store the batch; 0, or -1 with sj->store set (the run then stops). */
static int sweep_job_flush(struct sweep_job *sj)
{
	int rc = 0;
	if (sj->n_batch && db_sweep_rows_put(sj->d, sj->c->id, sj->first, sj->n_batch,
					     sj->batch, &sj->store) < 0)
		rc = -1;
	for (int i = 0; i < sj->n_batch; i++)
		free(sj->batch[i]);
	if (rc == 0) {
		sj->first += sj->n_batch;
		sj->failed += sj->batch_failed;
		sj->ok += sj->n_batch - sj->batch_failed;
		sweep_job_checkpoint(sj);
	}
	sj->n_batch = 0;
	sj->batch_failed = 0;
	sj->last_flush = clock_mono_s();
	return rc;
}

static int sweep_job_emit(void *ud, long idx, void *item)
{
	struct sweep_job *sj = ud;
	const char *it = item;
	(void)idx;
	sj->batch[sj->n_batch++] = xstrdup(it + 1);
	sj->batch_failed += it[0] == '1';
	if (sj->n_batch == SWEEP_JOB_BATCH ||
	    clock_mono_s() - sj->last_flush >= SWEEP_JOB_FLUSH_S)
		return sweep_job_flush(sj) < 0;
	return 0;
}

static void sweep_job_progress(void *ud, const struct study_progress *p)
{
	struct sweep_job *sj = ud;
	double now = clock_mono_s();

	if (now - sj->last < 0.5 && p->done < p->planned)
		return;
	sj->last = now;
	study_report(sj->c, p);
}

static int sweep_job_cancelled(void *ud)
{
	struct sweep_job *sj = ud;
	return study_cancelled(sj->c);
}

/* Where to start: the checkpoint's next index (its counts with it), the
 * rows after it dropped (stored after the last checkpoint was saved, or
 * by an earlier attempt without one). */
static int sweep_job_start(struct sweep_job *sj, const struct sweep *sw,
			   struct err *e)
{
	json_t *r = sj->c->resume ? json_loadb(sj->c->resume, sj->c->resume_len, 0,
					       NULL) : NULL;
	const char *tag = json_string_value(json_object_get(r, "study"));

	sj->first = sj->ok = sj->failed = 0;
	if (json_integer_value(json_object_get(r, "checkpoint")) == SWEEP_JOB_CHECKPOINT &&
	    tag && strcmp(tag, "sweep-rows") == 0) {
		long next = (long)json_integer_value(json_object_get(r, "next"));
		if (next > 0 && next <= sw->total) {
			sj->first = next;
			sj->ok = (long)json_integer_value(json_object_get(r, "ok"));
			sj->failed = (long)json_integer_value(json_object_get(r, "failed"));
		}
	}
	json_decref(r);
	return db_sweep_rows_cut(sj->d, sj->c->id, sj->first, e);
}

/* ---- a sweep job on Slurm (crashpulsed --executor slurm) ---- */

/* Cancelled by the user (scancel the array), not a daemon shutdown
 * (leave it running: the next start resumes polling it). */
static int sweep_job_stop_only(void *ud)
{
	struct sweep_job *sj = ud;
	struct err e;
	return db_job_cancel_requested(sj->d, sj->c->id, &e) != 1;
}

/* Store one shard output as rows; 0, or -1 with e set. */
static int sweep_job_import(struct sweep_job *sj, const char *dir, int k,
			    struct err *e)
{
	char path[PATH_MAX + 32], *line = NULL;
	size_t cap = 0;
	ssize_t len;
	int rc = 0;

	executor_shard_path(dir, k, path, sizeof path);
	FILE *f = fopen(path, "r");
	if (!f)
		return err_set(e, 500, "slurm: shard output '%s' is gone", path);
	while (rc == 0 && (len = getline(&line, &cap, f)) > 0) {
		if (line[len - 1] == '\n')
			line[len - 1] = 0;
		sj->batch[sj->n_batch++] = xstrdup(line);
		/* a run's line has metrics; a failed one's only error text */
		sj->batch_failed += strstr(line, "\"metrics\":") == NULL;
		if (sj->n_batch == SWEEP_JOB_BATCH && sweep_job_flush(sj) < 0)
			rc = -1;
	}
	free(line);
	fclose(f);
	if (rc == 0 && sweep_job_flush(sj) < 0)
		rc = -1;
	if (rc)
		*e = sj->store;
	return rc;
}

/* The spec in WORK/JOBID/, the array driven to its end (its id is
 * checkpointed, so a restarted daemon polls the same array), then the
 * shard outputs stored as the job's rows in grid order. */
static int sweep_job_slurm(struct sweep_job *sj, const struct sweep *sw,
			   json_t *canonical, struct err *e)
{
	struct executor x = executor_default;
	char spec[PATH_MAX + 16];

	if (snprintf(x.work_dir, sizeof x.work_dir, "%s/%s", executor_default.work_dir,
		     sj->c->id) >= (int)sizeof x.work_dir)
		return err_set(e, 500, "slurm: the work folder's path is too long");
	x.stop_only = sweep_job_stop_only;
	x.stop_ud = sj;
	mkdir(x.work_dir, 0777);
	snprintf(spec, sizeof spec, "%s/spec.json", x.work_dir);
	if (json_dump_file(canonical, spec, JSON_COMPACT) != 0)
		return err_set(e, 500, "slurm: cannot write '%s'", spec);
	int n = executor_shards(&x, sw->total);
	int rc = executor_slurm_run(&x, n, sj->c, e);
	if (rc < 0)
		return -1;
	/* rows are stored afresh; no rows checkpoint, so a restart in the
	 * middle imports again from the finished array */
	sj->no_checkpoint = 1;
	sj->first = sj->ok = sj->failed = 0;
	if (db_sweep_rows_cut(sj->d, sj->c->id, 0, e) < 0)
		return -1;
	for (int k = 0; k < n; k++)
		if (sweep_job_import(sj, x.work_dir, k, e) < 0)
			return -1;
	if (sj->first != sw->total)
		return err_set(e, 500, "slurm: the shards hold %ld rows, the grid %ld",
			       sj->first, sw->total);
	return 0;
}

/* The job document's result: a summary and where the rows are. */
static json_t *sweep_job_summary(const struct sweep *sw, const struct sweep_job *sj,
				 double wall_s)
{
	char jsonl[120], csv[120];
	json_t *fields = json_array();

	for (int a = 0; a < sw->n_axes; a++)
		json_array_append_new(fields, json_string(sw->axes[a].name));
	snprintf(jsonl, sizeof jsonl, "/api/v1/jobs/%s/result.jsonl", sj->c->id);
	snprintf(csv, sizeof csv, "/api/v1/jobs/%s/result.csv", sj->c->id);
	return json_pack("{s:I, s:I, s:I, s:o, s:{s:s, s:s}, s:f}",
			 "count", (json_int_t)sj->first, "done", (json_int_t)sj->ok,
			 "failed", (json_int_t)sj->failed, "fields", fields,
			 "links", "jsonl", jsonl, "csv", csv, "wall_s", wall_s);
}

static void *sweep_job_run(const void *problem, const struct study_ctx *c,
			   struct err *e)
{
	json_t *canonical = (json_t *)problem;
	struct sweep sw;
	struct sweep_job *sj = xcalloc(1, sizeof *sj);
	struct sweep_sink sink = {.encode = sweep_job_encode, .emit = sweep_job_emit,
				  .ud = sj};
	double t0 = clock_mono_s();
	json_t *res = NULL;
	long n;

	sj->c = c;
	err_clear(&sj->store);
	if (!c->id) {
		err_set(e, 500, "a sweep job needs the daemon's store");
		goto out0;
	}
	if (sweep_from_canonical(canonical, &sw, e))
		goto out;
	if (!(sj->d = db_thread(e)))
		goto out;
	if (executor_default.kind == EXECUTOR_SLURM) {
		if (sweep_job_slurm(sj, &sw, canonical, e) == 0)
			res = sweep_job_summary(&sw, sj, clock_mono_s() - t0);
		goto out;
	}
	if (sweep_job_start(sj, &sw, e) < 0)
		goto out;
	struct study_ctx ctx = {.progress = sweep_job_progress,
				.cancelled = sweep_job_cancelled,
				.workers = c->workers, .ud = sj};
	sj->last_flush = clock_mono_s();
	int rc = sweep_run(&sw, sj->first, &sink, &ctx, &n, e);
	if (sweep_job_flush(sj) < 0 || sj->store.status) {
		*e = sj->store;
		rc = -1;
	}
	if (rc == 0)
		res = sweep_job_summary(&sw, sj, clock_mono_s() - t0);
out:
	sweep_release(&sw);
out0:
	free(sj);
	return res;
}

/* The problem and the result are JSON: the canonical spec and the
 * summary (the rows are in the store). */
static void *sweep_job_decode(json_t *canonical, struct err *e)
{
	(void)e;
	return json_incref(canonical);
}

static json_t *sweep_job_result(const void *problem, void *result, struct err *e)
{
	(void)problem, (void)e;
	return json_incref(result);
}

static void sweep_job_free(void *problem, void *result)
{
	json_decref(problem);
	json_decref(result);
}

/* A sweep on Slurm checkpoints its array (study/executor.h), one run
 * here its next row: two formats, kept apart by their tags. */
static const char *sweep_job_tag(const void *problem)
{
	(void)problem;
	return executor_default.kind == EXECUTOR_SLURM ? "sweep-slurm" : "sweep";
}

const struct job_kind job_kind_sweep = {
	.kind = "sweep",
	.validate = sweep_validate,
	.cost = sweep_cost,
	.decode = sweep_job_decode,
	.run = sweep_job_run,
	.encode = sweep_job_result,
	.tag = sweep_job_tag,
	.free = sweep_job_free,
};
