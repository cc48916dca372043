/*
 * This file contains the design points of surrogate studies on the
 * executor (surrogate_slurm.h): the study's remote hook that writes the
 * work folder, drives the job array and reads the shards back, and the
 * task's side that evaluates one shard of the points.
 *
 * The task recomputes the design from the canonical problem (the design
 * is deterministic in it: same binary, same points), so only the
 * problem travels.  An external solver's runs default to one task per
 * point (an FE run takes hours); the built-in model's to one per 10,000
 * points, as a sweep's.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "surrogate_slurm.h"
#include "../db/db.h"
#include "../study/sweep.h"

/* ---- the task: one shard of the points ---- */

static void put_line(FILE *f, int index, int ok, const double *raw, int nr,
		     const char *why)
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
	json_dumpf(o, f, JSON_COMPACT);
	fputc('\n', f);
	json_decref(o);
}

int surrogate_shard_write(json_t *spec, int k, int n, int workers, FILE *f,
			  struct err *e)
{
	struct surr_job *j = surrogate_problem_new(spec, e);
	long first, end;
	int rc = -1;

	if (!j)
		return -1;
	const struct surr_problem *p = surrogate_problem_of(j);
	int nr = surr_n_raw();
	sweep_shard_range(surr_points(p), k, n, &first, &end);
	int m = (int)(end - first);
	double *raw = xcalloc((size_t)(m ? m : 1) * nr, sizeof *raw);
	int *ok = xcalloc(m ? m : 1, sizeof *ok);
	char **why = xcalloc(m ? m : 1, sizeof *why);
	if (surr_eval_range(p, (int)first, (int)end, workers, raw, ok, why, e) == 0) {
		for (int i = 0; i < m; i++)
			put_line(f, (int)first + i, ok[i], raw + (size_t)i * nr, nr, why[i]);
		rc = ferror(f) ? err_set(e, 500, "cannot write the shard output") : 0;
	}
	for (int i = 0; i < m; i++)
		free(why[i]);
	free(why);
	free(ok);
	free(raw);
	surrogate_problem_free(j);
	return rc;
}

/* ---- the study's side: submit, poll, read back ---- */

/* One line of shard output into point idx of res. */
static int take_line(const char *line, int idx, struct surr_result *res)
{
	json_t *o = json_loads(line, 0, NULL), *r = json_object_get(o, "raw");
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

/* Shard k's points (first..end-1) from its output file. */
static int read_shard(const char *dir, int k, long first, long end,
		      struct surr_result *res, struct err *e)
{
	char path[PATH_MAX + 32], *line = NULL;
	size_t cap = 0;
	long idx = first;

	executor_shard_path(dir, k, path, sizeof path);
	FILE *f = fopen(path, "r");
	if (!f)
		return err_set(e, 500, "slurm: shard output '%s' is gone", path);
	while (idx <= end && getline(&line, &cap, f) > 0)
		if (idx == end || take_line(line, (int)idx++, res) < 0) {
			idx = -1;
			break;
		}
	free(line);
	fclose(f);
	if (idx != end)
		return err_set(e, 500, "slurm: '%s' is not points %ld..%ld of the design",
			       path, first, end - 1);
	return 0;
}

/* Cancelled by the user, not a daemon shutdown (see api/sweep.c). */
static int stop_only(void *ud)
{
	struct surrogate_slurm *s = ud;
	struct err e;
	struct db *d;

	if (!s->id || !(d = db_thread(&e)))
		return 0;
	return db_job_cancel_requested(d, s->id, &e) != 1;
}

/* The work folder and its spec.json. */
static int write_folder(struct surrogate_slurm *s, struct err *e)
{
	char spec[PATH_MAX + 16];
	const char *id = s->id;

	if (!executor_default.work_dir[0])
		return err_set(e, 400, "slurm: --executor slurm needs --work-dir DIR "
			       "(a folder every node sees at the same path)");
	if (snprintf(s->x.work_dir, sizeof s->x.work_dir, "%s%s%s",
		     executor_default.work_dir, id ? "/" : "", id ? id : "") >=
	    (int)sizeof s->x.work_dir)
		return err_set(e, 500, "slurm: the work folder's path is too long");
	mkdir(s->x.work_dir, 0777);
	snprintf(spec, sizeof spec, "%s/spec.json", s->x.work_dir);
	if (json_dump_file(s->canonical, spec, JSON_COMPACT) != 0)
		return err_set(e, 400, "slurm: cannot write '%s' (the work folder must "
			       "exist or be creatable): %s", spec, strerror(errno));
	return 0;
}

static int remote_run(void *ud, const struct surr_problem *p, struct surr_result *res,
		      const struct study_ctx *c, struct err *e)
{
	struct surrogate_slurm *s = ud;
	const char *allow = getenv("CRASHPULSE_ALLOW_EXTERNAL");
	long first, end;

	s->id = c->id;
	if (write_folder(s, e) < 0)
		return -1;
	s->x.work = p->ext ? WORK_EXTERNAL_RUNS : WORK_DESIGN_POINTS;
	s->x.pass_external = p->ext && allow && !strcmp(allow, "1");
	s->x.stop_only = stop_only;
	s->x.stop_ud = s;
	if (p->ext && s->x.shards <= 0)
		s->x.shards = res->N;
	int n = executor_shards(&s->x, res->N);
	if (executor_slurm_run(&s->x, n, c, e) < 0)
		return -1;
	for (int k = 0; k < n; k++) {
		sweep_shard_range(res->N, k, n, &first, &end);
		if (read_shard(s->x.work_dir, k, first, end, res, e) < 0)
			return -1;
	}
	return 0;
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
