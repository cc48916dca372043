/*
 * This file contains the JSON side of surrogate studies on the executor
 * (surrogate_slurm.h): the task's lines of one shard of the points, the
 * study's remote hook handing study/surrogate_slurm.c the spec and the
 * reader of those lines.
 */
#include <stdlib.h>
#include <string.h>
#include "surrogate_slurm.h"
#include "../study/surrogate_slurm.h"
#include "../study/sweep.h"

/* ---- the task: one shard of the points ---- */

/* One point's line, with its newline, handed to put. */
static int put_line(int (*put)(void *, const char *, size_t), void *ud, int index,
		    int ok, const double *raw, int nr, const char *why)
{
	json_t *o = json_object(), *r = json_array();
	char hex[40];

	for (int k = 0; k < nr; k++) {
		snprintf(hex, sizeof hex, "%a", raw[k]);
		json_array_append_new(r, json_string(hex));
	}
	json_object_set_new(o, "index", json_integer(index));
	json_object_set_new(o, "ok", json_boolean(ok));
	json_object_set_new(o, "raw", r);
	if (why)
		json_object_set_new(o, "why", json_string(why));
	char *text = json_dumps(o, JSON_COMPACT);
	size_t len = strlen(text);
	json_decref(o);
	text = xrealloc(text, len + 2);
	text[len] = '\n';
	text[len + 1] = 0;
	int rc = put(ud, text, len + 1);
	free(text);
	return rc;
}

int surrogate_shard_write(json_t *spec, int k, int n, int workers,
			  int (*put)(void *ud, const char *line, size_t len), void *ud,
			  struct err *e)
{
	struct surr_job *j = surrogate_problem_new(spec, e);
	long first, end;
	int rc = -1;

	if (!j)
		return -1;
	const struct surr_problem *p = surrogate_problem_of(j);
	int nr = surr_raw_count(p->opt);
	sweep_shard_range(surr_points(p), k, n, &first, &end);
	int m = (int)(end - first);
	double *raw = xcalloc((size_t)(m ? m : 1) * nr, sizeof *raw);
	int *ok = xcalloc(m ? m : 1, sizeof *ok);
	char **why = xcalloc(m ? m : 1, sizeof *why);
	if (surr_eval_range(p, (int)first, (int)end, workers, raw, ok, why, e) == 0) {
		rc = 0;
		for (int i = 0; i < m && rc == 0; i++)
			rc = put_line(put, ud, (int)first + i, ok[i], raw + (size_t)i * nr, nr,
				      why[i]);
		if (rc)
			rc = err_set(e, ERR_INTERNAL, "cannot write the shard output");
	}
	for (int i = 0; i < m; i++)
		free(why[i]);
	free(why);
	free(ok);
	free(raw);
	surrogate_problem_free(j);
	return rc;
}

/* ---- the study's side (study/surrogate_slurm.c): reading a line ---- */

/* One line of shard output into point idx of res. */
static int take_line(const char *line, size_t len, int idx, struct surr_result *res)
{
	json_t *o = json_loadb(line, len, 0, NULL), *r = json_object_get(o, "raw");
	json_t *ix = json_object_get(o, "index"), *why = json_object_get(o, "why");
	int good = json_is_integer(ix) && json_integer_value(ix) == idx &&
		   json_is_boolean(json_object_get(o, "ok")) &&
		   json_array_size(r) == (size_t)res->nr;

	for (int k = 0; good && k < res->nr; k++) {
		const char *t = json_string_value(json_array_get(r, k));
		char *end;
		res->raw[(size_t)idx * res->nr + k] = t ? strtod(t, &end) : 0;
		good = t && *t && !*end;
	}
	if (good) {
		res->ok[idx] = json_is_true(json_object_get(o, "ok"));
		free(res->why[idx]);
		res->why[idx] = json_is_string(why) ? xstrdup(json_string_value(why)) : NULL;
	}
	json_decref(o);
	return good ? 0 : -1;
}

/* The task's problem for iteration p->iteration of a sequential study:
 * the canonical problem as one single stage over the iteration's region
 * (the design in coded units is the same in every region, so the tasks
 * compute the same points as p does). */
static json_t *iteration_spec(json_t *canonical, const struct surr_problem *p)
{
	json_t *c = json_deep_copy(canonical), *v = json_object();
	json_t *sg = json_object_get(c, "surrogate");

	/* the design variables (scattered fields keep their range) */
	for (int i = 0; i < (p->n_design ? p->n_design : p->opt->n_var); i++)
		json_object_set_new(v, p->opt->var[i], json_pack("[ff]", p->opt->lo[i],
								 p->opt->hi[i]));
	json_object_set_new(c, "variables", v);
	json_object_set_new(c, "strategy", json_string("surrogate"));
	json_object_del(sg, "iterations");
	json_object_del(sg, "initial_range_pct");
	return c;
}

static int remote_run(void *ud, const struct surr_problem *p, struct surr_result *res,
		      const struct study_ctx *c, struct err *e)
{
	struct surrogate_slurm *s = ud;
	json_t *sj = p->iteration ? iteration_spec(s->canonical, p) : json_incref(s->canonical);
	char *spec = json_dumps(sj, JSON_COMPACT);
	struct surr_slurm sl = {.x = &s->x, .job = c->id, .store = c->store,
				.spec = spec, .take_line = take_line};
	int rc = surr_slurm_run(&sl, p, res, c, e);

	free(spec);
	json_decref(sj);
	return rc;
}

void surrogate_slurm_attach(struct surrogate_slurm *s, struct surr_problem *p,
			    json_t *canonical)
{
	if (executor_default.kind != EXECUTOR_SLURM)
		return;
	memset(s, 0, sizeof *s);
	s->x = executor_default;
	s->canonical = canonical;
	s->remote = (struct surr_remote){remote_run, s};
	p->remote = &s->remote;
}
