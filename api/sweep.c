/*
 * This file contains the sweep engine (sweep.h): grid parsing, the point
 * enumeration, a thread pool that runs points out of order and hands the
 * lines back strictly in order, the CSV / JSON Lines renderings and the
 * "sweep" job kind.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "sweep.h"
#include "../common/clock.h"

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
		return err_field(e, 413, field, "'%s' has %.0f values, at most %ld",
				 field, cnt, max_points);
	ax->n = (int)cnt;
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
	for (int a = 0; a < sw->n_axes; a++)
		free(sw->axes[a].v);
	scenario_release(&sw->base);
	memset(sw, 0, sizeof(*sw));
}

json_t *sweep_canonical(const struct sweep *sw)
{
	json_t *c = scenario_canonical(&sw->base), *g = json_object();
	for (int a = 0; a < sw->n_axes; a++) {
		json_t *l = json_array();
		for (int i = 0; i < sw->axes[a].n; i++)
			json_array_append_new(l, json_real(sw->axes[a].v[i]));
		json_object_set_new(g, sw->axes[a].name, l);
	}
	/* keep the axis order: it is the grid order */
	json_t *order = json_array();
	for (int a = 0; a < sw->n_axes; a++)
		json_array_append_new(order, json_string(sw->axes[a].name));
	json_object_set_new(c, "grid", g);
	json_object_set_new(c, "grid_order", order);
	return c;
}

void sweep_point(const struct sweep *sw, long idx, struct scenario *sc)
{
	*sc = sw->base;
	for (int a = sw->n_axes - 1; a >= 0; a--) {
		const struct sweep_axis *ax = &sw->axes[a];
		/* values were checked in sweep_from_json */
		scenario_set(sc, ax->name, ax->v[idx % ax->n], NULL);
		idx /= ax->n;
	}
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
	return o;
}

/* ---- the pool: workers take indices, the caller emits in order ---- */

enum { SWEEP_WINDOW = 4096 };

struct pool {
	const struct sweep *sw;
	long next, end, emitted;
	char *slot[SWEEP_WINDOW];
	volatile int *stop;
	int quit;
	pthread_mutex_t mu;
	pthread_cond_t done_cv, room_cv;
};

static char *run_point(const struct sweep *sw, long idx, struct solver *s,
		       struct sim *r)
{
	struct scenario sc;
	struct err e;
	json_t *line;
	char *text;

	err_clear(&e);
	sweep_point(sw, idx, &sc);
	if (sim_run(&sc, s, r, &e)) {
		line = json_pack("{s:I, s:s, s:s}", "index", (json_int_t)idx,
				 "error", e.msg, "field", e.field);
	} else {
		line = sweep_line(sw, idx, &sc, r);
	}
	text = json_dump_exact(line, 0);
	json_decref(line);
	return text;
}

static void *worker(void *arg)
{
	struct pool *p = arg;
	struct solver *s = solver_new();
	struct sim r;

	sim_init(&r);
	pthread_mutex_lock(&p->mu);
	for (;;) {
		while (!p->quit && p->next < p->end &&
		       p->next >= p->emitted + SWEEP_WINDOW)
			pthread_cond_wait(&p->room_cv, &p->mu);
		if (p->quit || p->next >= p->end || (p->stop && *p->stop))
			break;
		long idx = p->next++;
		pthread_mutex_unlock(&p->mu);
		char *text = run_point(p->sw, idx, s, &r);
		pthread_mutex_lock(&p->mu);
		p->slot[idx % SWEEP_WINDOW] = text;
		pthread_cond_broadcast(&p->done_cv);
	}
	pthread_mutex_unlock(&p->mu);
	sim_release(&r);
	solver_free(s);
	return NULL;
}

long sweep_run(const struct sweep *sw, long start, int workers,
	       int (*emit)(void *ud, long idx, const char *line),
	       void (*progress)(void *ud, long done, long total),
	       void *ud, volatile int *stop)
{
	struct pool p = {.sw = sw, .next = start, .end = sw->total,
			 .emitted = start, .stop = stop};
	pthread_t th[64];
	int nth = workers < 1 ? 1 : workers > 64 ? 64 : workers;
	long count = 0;

	pthread_mutex_init(&p.mu, NULL);
	pthread_cond_init(&p.done_cv, NULL);
	pthread_cond_init(&p.room_cv, NULL);
	for (int i = 0; i < nth; i++)
		pthread_create(&th[i], NULL, worker, &p);
	pthread_mutex_lock(&p.mu);
	while (p.emitted < p.end) {
		char *text;
		while (!(text = p.slot[p.emitted % SWEEP_WINDOW])) {
			if ((stop && *stop) && p.next <= p.emitted)
				goto done;
			struct timespec ts;
			clock_gettime(CLOCK_REALTIME, &ts);
			ts.tv_nsec += 100000000;
			if (ts.tv_nsec >= 1000000000) {
				ts.tv_sec++;
				ts.tv_nsec -= 1000000000;
			}
			pthread_cond_timedwait(&p.done_cv, &p.mu, &ts);
		}
		p.slot[p.emitted % SWEEP_WINDOW] = NULL;
		long idx = p.emitted++;
		pthread_cond_broadcast(&p.room_cv);
		pthread_mutex_unlock(&p.mu);
		int halt = emit(ud, idx, text);
		free(text);
		count++;
		if (progress)
			progress(ud, idx + 1, sw->total);
		pthread_mutex_lock(&p.mu);
		if (halt)
			break;
	}
done:
	p.quit = 1;
	pthread_cond_broadcast(&p.room_cv);
	pthread_mutex_unlock(&p.mu);
	for (int i = 0; i < nth; i++)
		pthread_join(th[i], NULL);
	for (int i = 0; i < SWEEP_WINDOW; i++)
		free(p.slot[i]);
	pthread_mutex_destroy(&p.mu);
	pthread_cond_destroy(&p.done_cv);
	pthread_cond_destroy(&p.room_cv);
	return count;
}

/* ---- renderings of a sweep result ---- */

char *sweep_result_jsonl(json_t *result)
{
	json_t *runs = json_object_get(result, "runs");
	size_t cap = 4096, len = 0;
	char *out = xmalloc(cap);

	out[0] = 0;
	for (size_t i = 0; i < json_array_size(runs); i++) {
		char *t = json_dump_exact(json_array_get(runs, i), 0);
		size_t n = strlen(t);
		while (len + n + 2 > cap)
			out = xrealloc(out, cap *= 2);
		memcpy(out + len, t, n);
		len += n;
		out[len++] = '\n';
		out[len] = 0;
		free(t);
	}
	return out;
}

static void csv_num(char **out, size_t *len, size_t *cap, json_t *v)
{
	char tmp[48] = "";
	if (json_is_number(v))
		snprintf(tmp, sizeof(tmp), "%.10g", json_number_value(v));
	else if (json_is_boolean(v))
		snprintf(tmp, sizeof(tmp), "%d", json_is_true(v));
	size_t n = strlen(tmp);
	while (*len + n + 2 > *cap)
		*out = xrealloc(*out, *cap *= 2);
	memcpy(*out + *len, tmp, n + 1);
	*len += n;
}

static void csv_put(char **out, size_t *len, size_t *cap, const char *s)
{
	size_t n = strlen(s);
	while (*len + n + 2 > *cap)
		*out = xrealloc(*out, *cap *= 2);
	memcpy(*out + *len, s, n + 1);
	*len += n;
}

char *sweep_result_csv(json_t *result)
{
	json_t *runs = json_object_get(result, "runs");
	json_t *axes = json_object_get(result, "fields");
	size_t cap = 4096, len = 0;
	char *out = xmalloc(cap);

	out[0] = 0;
	csv_put(&out, &len, &cap, "index,id,model,speed_kmh");
	for (size_t a = 0; a < json_array_size(axes); a++) {
		const char *n = json_string_value(json_array_get(axes, a));
		if (n && strcmp(n, "speed_kmh")) {
			csv_put(&out, &len, &cap, ",");
			csv_put(&out, &len, &cap, n);
		}
	}
	for (int k = 0; metric_names[k]; k++) {
		csv_put(&out, &len, &cap, ",");
		csv_put(&out, &len, &cap, metric_names[k]);
	}
	csv_put(&out, &len, &cap, ",error\n");
	for (size_t i = 0; i < json_array_size(runs); i++) {
		json_t *r = json_array_get(runs, i), *s = json_object_get(r, "scenario");
		json_t *m = json_object_get(r, "metrics"), *err = json_object_get(r, "error");
		csv_num(&out, &len, &cap, json_object_get(r, "index"));
		csv_put(&out, &len, &cap, ",");
		csv_put(&out, &len, &cap, json_string_value(json_object_get(r, "id")) ?
			json_string_value(json_object_get(r, "id")) : "");
		csv_put(&out, &len, &cap, ",");
		csv_put(&out, &len, &cap, json_string_value(json_object_get(s, "model")) ?
			json_string_value(json_object_get(s, "model")) : "");
		csv_put(&out, &len, &cap, ",");
		csv_num(&out, &len, &cap, json_object_get(s, "speed_kmh"));
		for (size_t a = 0; a < json_array_size(axes); a++) {
			const char *n = json_string_value(json_array_get(axes, a));
			if (n && strcmp(n, "speed_kmh")) {
				csv_put(&out, &len, &cap, ",");
				csv_num(&out, &len, &cap, json_object_get(s, n));
			}
		}
		for (int k = 0; metric_names[k]; k++) {
			csv_put(&out, &len, &cap, ",");
			csv_num(&out, &len, &cap, json_object_get(m, metric_names[k]));
		}
		csv_put(&out, &len, &cap, ",");
		if (json_is_string(err)) {
			/* quote the message: it may hold commas */
			csv_put(&out, &len, &cap, "\"");
			for (const char *c = json_string_value(err); *c; c++) {
				char b[3] = {*c, 0, 0};
				if (*c == '"')
					b[1] = '"';
				csv_put(&out, &len, &cap, *c == '\n' ? " " : b);
			}
			csv_put(&out, &len, &cap, "\"");
		}
		csv_put(&out, &len, &cap, "\n");
	}
	return out;
}

/* ---- the "sweep" job kind ---- */

#define SWEEP_JOB_MAX_POINTS 200000L

static json_t *sweep_validate(json_t *body, struct err *e)
{
	struct sweep sw;
	json_t *c = NULL;

	if (sweep_from_json(body, SWEEP_JOB_MAX_POINTS, &sw, e) == 0)
		c = sweep_canonical(&sw);
	sweep_release(&sw);
	return c;
}

/* The canonical spec read back: grid lists in grid_order. */
static int sweep_from_canonical(json_t *c, struct sweep *sw, struct err *e)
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

static long sweep_cost(json_t *canonical)
{
	json_t *g = json_object_get(canonical, "grid");
	const char *k;
	json_t *v;
	long n = 1;
	json_object_foreach(g, k, v)
		n *= (long)json_array_size(v);
	return n;
}

struct job_emit {
	json_t *runs;
	struct job_ctx *c;
	double t0, last;
	long total;
};

static int job_emit_line(void *ud, long idx, const char *line)
{
	struct job_emit *je = ud;
	json_error_t jerr;
	(void)idx;
	json_array_append_new(je->runs, json_loads(line, 0, &jerr));
	return je->c->cancelled && je->c->cancelled(je->c);
}

static void job_progress_cb(void *ud, long done, long total)
{
	struct job_emit *je = ud;
	double now = clock_mono_s();
	if (!je->c->progress || (now - je->last < 0.5 && done < total))
		return;
	je->last = now;
	double el = now - je->t0;
	struct job_progress p = {.done = done, .planned = total,
				 .elapsed_s = el,
				 .eta_s = done ? el * (double)(total - done) / (double)done : -1};
	je->c->progress(je->c, &p);
}

static json_t *sweep_job_run(json_t *canonical, struct job_ctx *c, struct err *e)
{
	struct sweep sw;
	struct job_emit je = {.c = c, .t0 = clock_mono_s()};
	volatile int stop = 0;

	if (sweep_from_canonical(canonical, &sw, e)) {
		sweep_release(&sw);
		return NULL;
	}
	je.runs = json_array();
	je.total = sw.total;
	long n = sweep_run(&sw, 0, c->workers > 0 ? c->workers : 1, job_emit_line,
			   job_progress_cb, &je, &stop);
	json_t *fields = json_array();
	for (int a = 0; a < sw.n_axes; a++)
		json_array_append_new(fields, json_string(sw.axes[a].name));
	long total = sw.total;
	sweep_release(&sw);
	if (n < total) {
		json_decref(je.runs);
		json_decref(fields);
		err_set(e, 499, "sweep cancelled after %ld of %ld runs", n, total);
		return NULL;
	}
	return json_pack("{s:I, s:o, s:o, s:f}", "count", (json_int_t)n, "fields",
			 fields, "runs", je.runs, "wall_s", clock_mono_s() - je.t0);
}

const struct job_kind job_kind_sweep = {
	.kind = "sweep",
	.validate = sweep_validate,
	.cost = sweep_cost,
	.run = sweep_job_run,
};
