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
#include "../study/sweep_job.h"

static const char *const sweep_extra[] = {"grid", "metrics", NULL};

static int axis_values(json_t *v, const char *name, struct sweep_axis *ax,
		       long max_points, struct err *e)
{
	char field[96];

	snprintf(field, sizeof(field), "grid.%s", name);
	if (json_is_array(v)) {
		size_t n = json_array_size(v);
		if (n == 0 || (long)n > max_points)
			return err_field(e, ERR_BAD_INPUT, field, "'%s' must list 1 to %ld values",
					 field, max_points);
		ax->v = xmalloc(sizeof(double) * n);
		for (size_t i = 0; i < n; i++) {
			json_t *x = json_array_get(v, i);
			if (!json_is_number(x))
				return err_field(e, ERR_BAD_INPUT, field, "'%s[%zu]' must be a number",
						 field, i);
			ax->v[i] = json_number_value(x);
		}
		ax->n = (int)n;
		return 0;
	}
	if (!json_is_object(v))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a list of values or "
				 "{\"from\": a, \"to\": b, \"step\": h}", field);
	json_t *f = json_object_get(v, "from"), *t = json_object_get(v, "to");
	json_t *s = json_object_get(v, "step");
	if (!json_is_number(f) || !json_is_number(t) || !json_is_number(s) ||
	    json_object_size(v) != 3)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be {\"from\": a, \"to\": b, "
				 "\"step\": h} with three numbers", field);
	double a = json_number_value(f), b = json_number_value(t);
	double h = json_number_value(s);
	if (!(h > 0) || !(b >= a))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' needs step > 0 and to >= from "
				 "(got from %g, to %g, step %g)", field, a, b, h);
	double cnt = floor((b - a) / h + 1e-9) + 1;
	if (cnt > (double)max_points)
		return err_field(e, ERR_TOO_LARGE, field, "'%s' has %.6g values, at most %ld",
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
	if (metric_list_from_json(json_object_get(spec, "metrics"), "metrics",
				  &sw->metrics, e))
		return -1;
	sw->metrics_skip = metric_list_skip(&sw->metrics);
	grid = json_object_get(spec, "grid");
	if (!json_is_object(grid) || json_object_size(grid) == 0)
		return err_field(e, ERR_BAD_INPUT, "grid", "'grid' must be an object mapping "
				 "each swept field to a list or {from, to, step}");
	if (json_object_size(grid) > SWEEP_MAX_AXES)
		return err_field(e, ERR_BAD_INPUT, "grid", "'grid' may sweep at most %d fields",
				 SWEEP_MAX_AXES);
	sw->total = 1;
	json_object_foreach(grid, key, v) {
		struct sweep_axis *ax = &sw->axes[sw->n_axes++];
		char field[96];
		double dummy;
		snprintf(ax->name, sizeof(ax->name), "%s", key);
		snprintf(field, sizeof(field), "grid.%s", key);
		if (strcmp(key, SWEEP_LOAD_CASES) == 0) {
			/* the load cases (SPEC 12): each sets speed and partner */
			if (json_object_get(grid, "speed_kmh"))
				return err_field(e, ERR_BAD_INPUT, field, "'%s' and "
						 "'grid.speed_kmh' together: each case has its "
						 "speed", field);
			if (load_cases_from_json(v, field, sw->cases, SWEEP_MAX_CASES,
						 &sw->n_case, e))
				return -1;
			ax->n = sw->n_case;
			ax->v = xmalloc(sizeof(double) * (size_t)ax->n);
			for (int i = 0; i < ax->n; i++)
				ax->v[i] = i;
			sw->total *= ax->n;
			continue;
		}
		if (scenario_get(&sw->base, key, &dummy))
			return err_field(e, ERR_BAD_INPUT, field, "'%s': '%s' is not a field of "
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
				return err_field(e, ERR_BAD_INPUT, field, "'%s[%d]': %s", field, i, msg);
			}
		}
		if ((double)sw->total * ax->n > (double)max_points)
			return err_field(e, ERR_TOO_LARGE, "grid", "the grid has more than %ld "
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
		if (strcmp(ax->name, SWEEP_LOAD_CASES) == 0) {
			l = load_cases_canonical(sw->cases, sw->n_case);
		} else if (ax->ranged) {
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
	if (sw->metrics.n)
		json_object_set_new(c, "metrics", metric_list_canonical(&sw->metrics));
	return c;
}

/* Where a line keeps axis name of model m: "design" for a design factor,
 * "params" for a parameter, NULL for a field of the scenario itself;
 * *bare the key inside it. */
static const char *axis_group(const struct model *m, const char *name, const char **bare)
{
	const char *dot = strchr(name, '.');

	*bare = dot ? dot + 1 : name;
	if (strncmp(name, "params.", 7) && model_design_index(m, *bare) >= 0)
		return "design";
	if (strncmp(name, "design.", 7) && model_param_index(m, *bare) >= 0)
		return "params";
	*bare = name;
	return NULL;
}

json_t *sweep_line_axis(json_t *scenario, const struct model *m, const char *name)
{
	const char *bare, *g = axis_group(m, name, &bare);

	return json_object_get(g ? json_object_get(scenario, g) : scenario, bare);
}

json_t *sweep_line(const struct sweep *sw, long idx, const struct scenario *sc,
		   const struct sim *r)
{
	char id[65];
	json_t *o = json_object(), *s = json_object(), *des = json_object(), *par = json_object();

	scenario_id(sc, id);
	json_object_set_new(o, "index", json_integer(idx));
	json_object_set_new(o, "id", json_string(id));
	json_object_set_new(s, "model", json_string(sc->model->id));
	json_object_set_new(s, "speed_kmh", json_real(sc->speed_kmh));
	/* the axes where every other result has them: design factors under
	 * "design", parameters under "params" (bare names), the scenario's
	 * own fields at the top */
	for (int a = 0; a < sw->n_axes; a++) {
		const char *bare, *g = axis_group(sc->model, sw->axes[a].name, &bare);
		double v = 0;
		if (strcmp(sw->axes[a].name, SWEEP_LOAD_CASES) == 0) {
			/* the case's name (the index's axis digit) */
			long k = idx;
			for (int b = sw->n_axes - 1; b > a; b--)
				k /= sw->axes[b].n;
			json_object_set_new(s, "load_case", json_string(
				sw->cases[(int)sw->axes[a].v[k % sw->axes[a].n]].name));
			continue;
		}
		scenario_get(sc, sw->axes[a].name, &v);
		json_object_set_new(!g ? s : g[0] == 'd' ? des : par, bare, json_real(v));
	}
	if (json_object_size(des))
		json_object_set(s, "design", des);
	if (json_object_size(par))
		json_object_set(s, "params", par);
	json_decref(des);
	json_decref(par);
	json_object_set_new(o, "scenario", s);
	json_object_set_new(o, "metrics", metrics_encode_list(&r->mi, &r->mx, &sw->metrics));
	/* a grid reaches the corners of the design box, where runs can be
	 * invalid (models/validity.h): each row says so (a sweep has no
	 * constraints, so no "feasible") */
	json_object_set_new(o, "valid", json_boolean(r->val.valid));
	return o;
}

/* ---- the streaming writer of a line (issue 24) ----
 * The bytes json_dump_exact gives for sweep_line's tree, written
 * straight into a buffer: objects with their keys in strcmp order (a key
 * set twice keeps one value: an axis named twice, as "alpha" and
 * "design.alpha", reads the same field), numbers in the one format.
 * tests/test_sweep_stream.c holds it to the tree over every model. */

/* One key of a line's scenario object (or of its design / params). */
struct line_key {
	const char *key;
	int kind;           /* 0 a number, 1 a string, 2 design, 3 params */
	double v;
	const char *s;
};

static int line_key_cmp(const void *a, const void *b)
{
	return strcmp(((const struct line_key *)a)->key, ((const struct line_key *)b)->key);
}

/* Sort keys[0..n) and drop repeats; returns how many are left. */
static int line_keys_sort(struct line_key *k, int n)
{
	int m = 0;

	qsort(k, (size_t)n, sizeof(*k), line_key_cmp);
	for (int i = 0; i < n; i++)
		if (!m || strcmp(k[m - 1].key, k[i].key))
			k[m++] = k[i];
	return m;
}

static void line_key_put(struct strbuf *b, const struct line_key *k)
{
	json_put_string(b, k->key);
	strbuf_addch(b, ':');
	if (k->kind == 1)
		json_put_string(b, k->s);
	else
		json_put_real(b, k->v);
}

/* An object of number keys ("design" or "params"). */
static void line_group_put(struct strbuf *b, struct line_key *k, int n)
{
	n = line_keys_sort(k, n);
	strbuf_addch(b, '{');
	for (int i = 0; i < n; i++) {
		if (i)
			strbuf_addch(b, ',');
		line_key_put(b, &k[i]);
	}
	strbuf_addch(b, '}');
}

static void line_scenario_write(struct strbuf *b, const struct sweep *sw, long idx,
				const struct scenario *sc)
{
	struct line_key top[SWEEP_MAX_AXES + 4], des[SWEEP_MAX_AXES], par[SWEEP_MAX_AXES];
	int nt = 0, nd = 0, np = 0;

	top[nt++] = (struct line_key){"model", 1, 0, sc->model->id};
	top[nt++] = (struct line_key){"speed_kmh", 0, sc->speed_kmh, NULL};
	for (int a = 0; a < sw->n_axes; a++) {
		const char *bare, *g = axis_group(sc->model, sw->axes[a].name, &bare);
		double v = 0;
		if (strcmp(sw->axes[a].name, SWEEP_LOAD_CASES) == 0) {
			long k = idx;
			for (int c = sw->n_axes - 1; c > a; c--)
				k /= sw->axes[c].n;
			top[nt++] = (struct line_key){"load_case", 1, 0,
				sw->cases[(int)sw->axes[a].v[k % sw->axes[a].n]].name};
			continue;
		}
		scenario_get(sc, sw->axes[a].name, &v);
		if (!g)
			top[nt++] = (struct line_key){bare, 0, v, NULL};
		else if (g[0] == 'd')
			des[nd++] = (struct line_key){bare, 0, v, NULL};
		else
			par[np++] = (struct line_key){bare, 0, v, NULL};
	}
	if (nd)
		top[nt++] = (struct line_key){"design", 2, 0, NULL};
	if (np)
		top[nt++] = (struct line_key){"params", 3, 0, NULL};
	nt = line_keys_sort(top, nt);
	strbuf_addch(b, '{');
	for (int i = 0; i < nt; i++) {
		if (i)
			strbuf_addch(b, ',');
		if (top[i].kind < 2) {
			line_key_put(b, &top[i]);
			continue;
		}
		json_put_string(b, top[i].key);
		strbuf_addch(b, ':');
		if (top[i].kind == 2)
			line_group_put(b, des, nd);
		else
			line_group_put(b, par, np);
	}
	strbuf_addch(b, '}');
}

void sweep_line_write(struct strbuf *b, const struct sweep *sw, long idx,
		      const struct scenario *sc, const struct sim *r,
		      const struct err *e)
{
	char id[65];

	if (!r) {
		strbuf_addstr(b, "{\"error\":");
		json_put_string(b, e->msg);
		strbuf_addstr(b, ",\"field\":");
		json_put_string(b, e->field);
		strbuf_addf(b, ",\"index\":%" JSON_INTEGER_FORMAT "}", (json_int_t)idx);
		return;
	}
	scenario_id(sc, id);
	strbuf_addstr(b, "{\"id\":");
	json_put_string(b, id);
	strbuf_addf(b, ",\"index\":%" JSON_INTEGER_FORMAT ",\"metrics\":", (json_int_t)idx);
	metrics_write(b, &r->mi, &r->mx, &sw->metrics);
	strbuf_addstr(b, ",\"scenario\":");
	line_scenario_write(b, sw, idx, sc);
	strbuf_addstr(b, r->val.valid ? ",\"valid\":true}" : ",\"valid\":false}");
}

void *sweep_line_text(const struct sweep *sw, long idx,
		      const struct scenario *sc, const struct sim *r,
		      const struct err *e)
{
	struct strbuf b;

	strbuf_init(&b, 1536);
	sweep_line_write(&b, sw, idx, sc, r, e);
	return strbuf_detach(&b, NULL);
}

char *sweep_line_text_tree(const struct sweep *sw, long idx,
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

static json_t *sweep_validate(json_t *body, struct err *e)
{
	struct sweep sw;
	json_t *c = NULL;

	if (sweep_from_json(body, budget_get(BUDGET_SWEEP_POINTS), &sw, e) == 0 &&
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
	rc = sweep_from_json(copy, budget_get(BUDGET_SWEEP_POINTS), sw, e);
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

/* The job's side of a run is study/sweep_job.c's: an item for it is the
 * line with a leading '0' (ran) or '1' (failed). */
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

/* A shard output's line is a failed run's when it has no metrics (only
 * the error's text). */
static int sweep_job_failed(const char *row)
{
	return strstr(row, "\"metrics\":") == NULL;
}

json_t *sweep_summary(const struct sweep *sw, const char *id, long count, long done,
		      long failed, double wall_s)
{
	char jsonl[120], csv[120];
	json_t *fields = json_array();

	for (int a = 0; a < sw->n_axes; a++)
		json_array_append_new(fields, json_string(sw->axes[a].name));
	snprintf(jsonl, sizeof jsonl, "/api/v1/jobs/%s/result.jsonl", id);
	snprintf(csv, sizeof csv, "/api/v1/jobs/%s/result.csv", id);
	return json_pack("{s:I, s:I, s:I, s:o, s:{s:s, s:s}, s:f}",
			 "count", (json_int_t)count, "done", (json_int_t)done,
			 "failed", (json_int_t)failed, "fields", fields,
			 "links", "jsonl", jsonl, "csv", csv, "wall_s", wall_s);
}

static void *sweep_job_run(const void *problem, const struct study_ctx *c,
			   struct err *e)
{
	json_t *canonical = (json_t *)problem;
	struct sweep sw;
	struct sweep_job_result r;
	const struct executor *x = &executor_default;
	int slurm = x->kind == EXECUTOR_SLURM;
	double t0 = clock_mono_s();
	json_t *res = NULL;

	if (!c->id || !c->store) {
		err_set(e, ERR_INTERNAL, "a sweep job needs the daemon's store");
		return NULL;
	}
	if (sweep_from_canonical(canonical, &sw, e) == 0) {
		char *spec = slurm ? json_dumps(canonical, JSON_COMPACT) : NULL;
		struct sweep_job job = {.id = c->id, .encode = sweep_job_encode,
					.failed = sweep_job_failed, .spec = spec, .x = x};
		if (sweep_job_run_rows(&sw, &job, c, c->store, &r, e) == 0)
			res = sweep_summary(&sw, c->id, r.count, r.done, r.failed,
					    clock_mono_s() - t0);
		free(spec);
	}
	sweep_release(&sw);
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
 * here its next row (study/sweep_job.c): two formats, kept apart by
 * their tags. */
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
