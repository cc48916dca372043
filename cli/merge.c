/*
 * This file contains `crashpulse merge [-o OUT] [--db FILE --spec SPEC]
 * SHARD...` (SPEC 11): shard outputs of `crashpulse sweep --shard K/N`,
 * given in any order, joined into the one JSON Lines output a whole run
 * gives.  Each file must be a run of consecutive indices; together they
 * must cover 0..n-1 exactly once, so a missing, repeated or cut shard is
 * an error, never a silent gap.
 *
 * With --db the joined rows go into a daemon's store instead (or as
 * well, with -o): a finished sweep job whose id is the one POST
 * /api/v1/sweeps gives SPEC, with its rows in sweep_rows, so a daemon
 * started on the file serves it (and answers a POST of SPEC with it).
 * The rows must be the daemon's: each shard's first row is run again
 * from the job's canonical problem and compared, every row's id is
 * recomputed from the problem's scenario of its index (a forged id is
 * refused), and `--canonical SPEC` prints that problem for `crashpulse
 * sweep CANON --shard K/N`.
 *
 * Every row is checked for its shape whatever the mode: an object with
 * an integer "index", an "id" of 64 hex digits, and "metrics" whose
 * every value is a number ("stops_reached" holds booleans), or a failed
 * run's "error".  A row that breaks a rule is an error naming the file,
 * the line and the field.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "../common/file.h"
#include "../api/sweep.h"
#include "../api/sweep_import.h"

struct part {
	const char *path;
	long first, n;          /* indices first .. first+n-1 */
	long ok;                /* lines with metrics (a failed run has none) */
};

struct merge_args {
	const char *out, *db, *spec, *canonical;
};

/* The leaves of metrics object m (at field name `at`) are numbers, the
 * flags under stops_reached booleans: 0, or -1 with e naming the first
 * that is not. */
static int check_metrics(json_t *m, const char *at, int flags, const char *where,
			 struct err *e)
{
	const char *k;
	json_t *v;
	char f[160];

	json_object_foreach(m, k, v) {
		snprintf(f, sizeof f, "%s.%s", at, k);
		if (json_is_object(v)) {
			if (check_metrics(v, f, !strcmp(k, "stops_reached"), where, e))
				return -1;
		} else if (!(json_is_number(v) && isfinite(json_number_value(v))) &&
			   !(flags && json_is_boolean(v))) {
			return err_field(e, ERR_BAD_INPUT, f, "%s: '%s' must be a number, got %s",
					 where, f, json_is_string(v) ? "a string" :
					 json_is_null(v) ? "null" : json_is_boolean(v) ?
					 "a boolean" : "an array");
		}
	}
	return 0;
}

static int is_hex64(const char *s)
{
	int n = 0;

	for (; *s; s++, n++)
		if (!((*s >= '0' && *s <= '9') || (*s >= 'a' && *s <= 'f')))
			return 0;
	return n == 64;
}

/* Row j (where: its file and line) has the shape of a sweep row: a run's
 * id and numeric metrics, or a failed run's error.  0, or -1 with e. */
static int check_row(json_t *j, const char *where, struct err *e)
{
	json_t *id = json_object_get(j, "id"), *m = json_object_get(j, "metrics");

	if (!m) {
		if (!json_is_string(json_object_get(j, "error")))
			return err_field(e, ERR_BAD_INPUT, "metrics", "%s: a row needs 'metrics' (a "
					 "run) or 'error' (a failed run)", where);
		return 0;
	}
	if (!json_is_object(m))
		return err_field(e, ERR_BAD_INPUT, "metrics", "%s: 'metrics' must be an object",
				 where);
	if (!json_is_string(id) || !is_hex64(json_string_value(id)))
		return err_field(e, ERR_BAD_INPUT, "id", "%s: 'id' must be the run's id (64 "
				 "hex digits)", where);
	return check_metrics(m, "metrics", 0, where, e);
}

/* Check that path holds consecutive indices; fill p.  0, or -1 with e. */
static int scan(const char *path, struct part *p, struct err *e)
{
	const char *why = "";
	FILE *f = file_open_regular(path, &why);
	char *line = NULL;
	size_t cap = 0;
	ssize_t len;

	*p = (struct part){.path = path, .first = -1};
	if (!f)
		return err_set(e, ERR_BAD_INPUT, "cannot read '%s': %s", path, why);
	while ((len = getline(&line, &cap, f)) > 0) {
		json_t *j = line[len - 1] == '\n' ? json_loads(line, 0, NULL) : NULL;
		json_t *ix = json_object_get(j, "index");
		long idx = json_is_integer(ix) ? (long)json_integer_value(ix) : -1;
		char where[600];
		p->ok += json_object_get(j, "metrics") != NULL;
		snprintf(where, sizeof where, "'%.500s' line %ld (index %ld)", path,
			 p->n + 1, idx);
		if (idx < 0 || (p->first >= 0 && idx != p->first + p->n) ||
		    check_row(j, where, e)) {
			json_decref(j);
			free(line);
			fclose(f);
			if (idx < 0 || (p->first >= 0 && idx != p->first + p->n))
				return err_set(e, ERR_BAD_INPUT, "'%s' line %ld: not the next index "
					       "of the shard (a cut or foreign file?)",
					       path, p->n + 1);
			return -1;
		}
		json_decref(j);
		if (p->first < 0)
			p->first = idx;
		p->n++;
	}
	free(line);
	fclose(f);
	return 0;
}

static int by_first(const void *a, const void *b)
{
	const struct part *x = a, *y = b;
	return (x->first > y->first) - (x->first < y->first);
}

/* ---- --db: the merged rows as a daemon's finished sweep job ---- */

/* The lines of the parts in order, for db_job_import. */
struct line_reader {
	const struct part *parts;
	int n, i;
	FILE *f;
	char *line;
	size_t cap;
};

static int next_line(void *ud, const char **line, struct err *e)
{
	struct line_reader *r = ud;
	ssize_t len;

	while (r->i < r->n) {
		const char *why = "";
		if (!r->f && !(r->f = file_open_regular(r->parts[r->i].path, &why)))
			return err_set(e, ERR_BAD_INPUT, "cannot read '%s': %s",
				       r->parts[r->i].path, why);
		if ((len = getline(&r->line, &r->cap, r->f)) > 0) {
			if (r->line[len - 1] == '\n')
				r->line[len - 1] = 0;
			*line = r->line;
			return 1;
		}
		fclose(r->f);
		r->f = NULL;
		r->i++;
	}
	return 0;
}

/* The spec's canonical text and job id; sw filled.  0, or -1 with e. */
static int job_of_spec(const char *spec_path, struct sweep *sw, char **canon_text,
		       char id[65], struct err *e)
{
	json_t *body = cli_read_json(spec_path, e), *canon = NULL;
	int rc = -1;

	if (body && (canon = job_kind_sweep.validate(body, e)) &&
	    sweep_from_canonical(canon, sw, e) == 0) {
		*canon_text = json_dump_exact(canon, JSON_COMPACT);
		api_job_id(job_kind_sweep.kind, *canon_text, id);
		rc = 0;
	}
	json_decref(canon);
	json_decref(body);
	return rc;
}

/* The first line of part p as the daemon would compute it from the
 * canonical spec sw equals the part's own: the shards are of this spec
 * and were run with the job's semantics (a canonical problem fixes what
 * a spec leaves to each run, e.g. the default ΔErr target that the CLI
 * picks per run's speed).  One run per shard.  0, or -1 with e. */
static int spot_check(const struct sweep *sw, const struct part *p, struct err *e)
{
	char *want = NULL, *have = NULL;
	size_t wcap = 0, hcap = 0;
	const char *why;
	FILE *w = open_memstream(&want, &wcap), *f = file_open_regular(p->path, &why);
	int same = 0;

	if (w && cli_sweep_write(sw, p->first, p->first + 1, 1, w) == EXIT_OK &&
	    fflush(w) == 0 && f && getline(&have, &hcap, f) > 0)
		same = strcmp(want, have) == 0;
	if (w)
		fclose(w);
	if (f)
		fclose(f);
	free(want);
	free(have);
	if (same)
		return 0;
	return err_set(e, ERR_BAD_INPUT, "'%s' row %ld is not the daemon's run of the spec: "
		       "run the shards from the job's canonical problem (crashpulse merge "
		       "--canonical SPEC prints it)", p->path, p->first);
}

/* Every row of part p carries the id of its index's scenario in the
 * canonical problem sw, and that scenario's swept values: a row forged or
 * of another spec is refused.  0, or -1 with e naming the row. */
static int check_ids(const struct sweep *sw, const struct part *p, struct err *e)
{
	const char *why;
	FILE *f = file_open_regular(p->path, &why);
	char *line = NULL, id[65], where[600];
	size_t cap = 0;
	long ln = 0;
	int rc = 0;

	if (!f)
		return err_set(e, ERR_BAD_INPUT, "cannot read '%s'", p->path);
	while (!rc && getline(&line, &cap, f) > 0) {
		json_t *j = json_loads(line, 0, NULL), *s;
		long idx = p->first + ln++;
		struct scenario sc;
		snprintf(where, sizeof where, "'%.500s' line %ld (index %ld)", p->path,
			 ln, idx);
		if (!json_object_get(j, "metrics")) {
			json_decref(j);
			continue;
		}
		sweep_point(sw, idx, &sc);
		scenario_id(&sc, id);
		if (strcmp(json_string_value(json_object_get(j, "id")), id))
			rc = err_field(e, ERR_BAD_INPUT, "id", "%s: 'id' is not the id of the spec's "
				       "scenario at that index (a forged row, or one of "
				       "another spec)", where);
		s = json_object_get(j, "scenario");
		if (!rc && (!json_is_number(json_object_get(s, "speed_kmh")) ||
			    json_number_value(json_object_get(s, "speed_kmh")) != sc.speed_kmh))
			rc = err_field(e, ERR_BAD_INPUT, "scenario", "%s: 'scenario.speed_kmh' is not "
				       "the spec's value at that index (%.6g)", where,
				       sc.speed_kmh);
		for (int a = 0; !rc && a < sw->n_axes; a++) {
			double want = 0;
			json_t *v = sweep_line_axis(s, sc.model, sw->axes[a].name);
			scenario_get(&sc, sw->axes[a].name, &want);
			if (!json_is_number(v) || json_number_value(v) != want)
				rc = err_field(e, ERR_BAD_INPUT, "scenario", "%s: 'scenario.%s' is not "
					       "the spec's value at that index (%.6g)",
					       where, sw->axes[a].name, want);
		}
		json_decref(j);
	}
	free(line);
	fclose(f);
	return rc;
}

/* The joined rows into a->db as the spec's finished job. */
static int import_db(const struct merge_args *a, const struct part *parts, int n,
		     struct err *e)
{
	struct sweep sw;
	struct line_reader lr = {.parts = parts, .n = n};
	char *canon = NULL, id[65];
	long ok = 0, failed = 0;
	int rc = -1;

	memset(&sw, 0, sizeof sw);
	for (int i = 0; i < n; i++)
		ok += parts[i].ok, failed += parts[i].n - parts[i].ok;
	if (job_of_spec(a->spec, &sw, &canon, id, e) < 0)
		goto out;
	if (ok + failed != sw.total) {
		err_set(e, ERR_BAD_INPUT, "the shards hold %ld rows, the spec's grid %ld: not the "
			"shards of '%s'", ok + failed, sw.total, a->spec);
		goto out;
	}
	for (int i = 0; i < n; i++)
		if (spot_check(&sw, &parts[i], e) < 0 || check_ids(&sw, &parts[i], e) < 0)
			goto out;
	struct sweep_import im = {.sw = &sw, .canonical = canon, .id = id, .ok = ok,
				  .failed = failed, .next = next_line, .ud = &lr};
	rc = sweep_import_store(a->db, &im, e);
	if (rc == 0)
		fprintf(stderr, "merge: %ld rows stored as job %s in '%s'\n", ok + failed,
			id, a->db);
out:
	if (lr.f)
		fclose(lr.f);
	free(lr.line);
	free(canon);
	sweep_release(&sw);
	return rc;
}

/* The options into a, the shards scanned into parts (*n of them). */
static int parse_args(int argc, char **argv, struct merge_args *a,
		      struct part *parts, int *n, struct err *e)
{
	for (int i = 1; i < argc; i++) {
		const char **opt = !strcmp(argv[i], "-o") ? &a->out :
				   !strcmp(argv[i], "--db") ? &a->db :
				   !strcmp(argv[i], "--spec") ? &a->spec :
				   !strcmp(argv[i], "--canonical") ? &a->canonical : NULL;
		if (opt && i + 1 < argc)
			*opt = argv[++i];
		else if (opt || (argv[i][0] == '-' && argv[i][1]))
			return err_set(e, ERR_BAD_INPUT, "merge: '%s' needs a value or is unknown",
				       argv[i]);
		else if (scan(argv[i], &parts[*n], e) < 0)
			return -1;
		else if (parts[*n].n > 0)
			++*n;
	}
	if (!!a->db != !!a->spec)
		return err_set(e, ERR_BAD_INPUT, "merge: --db FILE needs --spec SPEC (the sweep the "
			       "shards are of: it names the job) and --spec needs --db");
	return 0;
}

static int write_out(const struct merge_args *a, const struct part *parts, int n)
{
	int rc = EXIT_OK;
	const char *why = "";
	FILE *out = a->out ? file_create_regular(a->out, &why) : stdout;

	if (!out) {
		struct err e;
		err_set(&e, ERR_BAD_INPUT, "cannot write the output '%s': %s", a->out, why);
		return cli_fail(&e);
	}
	for (int i = 0; rc == EXIT_OK && i < n; i++)
		if (cli_copy_file(parts[i].path, out) < 0)
			rc = cli_fail(&(struct err){.status = ERR_INTERNAL, .msg = "write error"});
	if ((a->out ? fclose(out) : fflush(out)) != 0 && rc == EXIT_OK)
		rc = cli_fail(&(struct err){.status = ERR_INTERNAL, .msg = "write error"});
	return rc;
}

/* --canonical SPEC: the job's problem, to run the shards from. */
static int print_canonical(const char *path)
{
	struct err e;
	json_t *body = cli_read_json(path, &e), *canon;

	err_clear(&e);
	if (!body || !(canon = job_kind_sweep.validate(body, &e))) {
		json_decref(body);
		return cli_fail(&e);
	}
	cli_print_json(canon, 0);
	json_decref(canon);
	json_decref(body);
	return fflush(stdout) == 0 ? EXIT_OK : EXIT_FAIL;
}

int cmd_merge(int argc, char **argv)
{
	struct merge_args a = {0};
	struct part *parts = xcalloc((size_t)argc, sizeof *parts);
	struct err e;
	int n = 0, rc = EXIT_OK;

	err_clear(&e);
	if (parse_args(argc, argv, &a, parts, &n, &e) < 0)
		rc = cli_fail(&e);
	else if (a.canonical) {
		free(parts);
		return print_canonical(a.canonical);
	}
	if (rc == EXIT_OK && argc < 2) {
		fprintf(stderr, "usage: crashpulse merge [-o OUT.jsonl] [--db FILE --spec "
			"SPEC] SHARD.jsonl...   |   crashpulse merge --canonical SPEC\n");
		rc = EXIT_BAD_INPUT;
	}
	qsort(parts, (size_t)n, sizeof *parts, by_first);
	for (long next = 0, i = 0; rc == EXIT_OK && i < n; next += parts[i++].n)
		if (parts[i].first != next)
			rc = cli_fail(&(struct err){.status = ERR_BAD_INPUT, .msg = "the shards do not "
				"join up: an index is missing or repeated"});
	if (rc == EXIT_OK && a.db && import_db(&a, parts, n, &e) < 0)
		rc = cli_fail(&e);
	if (rc == EXIT_OK && (!a.db || a.out))
		rc = write_out(&a, parts, n);
	free(parts);
	return rc;
}
