/*
 * This file contains the /api/v1/jobs handlers and the POST routes that
 * create jobs (optimizations, sweeps, calibrations, sensitivities).  A
 * job's id is the SHA-256 of its kind and canonical problem, so the same
 * problem submitted twice is one job: answered 202 while it runs and 200
 * with the stored result once done.  The job workers (server/jobs.c)
 * take queued rows from the table.
 *
 * Result points: the points of a result that carry their canonical
 * scenario (an optimisation's best and front points) are numbered in
 * result order -- per speed in the order of "speeds" (or the one
 * result), its "best", then its "front" in order -- and GET
 * /api/v1/jobs/{id}/points/{k} re-simulates point k (with its pulse)
 * through the simulation pool and answers 303 See Other to the stored
 * simulation (with ?test=ID[&channel][&cfc]: to its report rated against
 * that stored test).  A calibration's points are its cases' fitted runs,
 * k the case's index.  A served job names each such point's route in its
 * "href", and a calibration target read off a stored test the rated
 * route beside its residual.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "../api/budget.h"
#include "api.h"
#include "daemon.h"
#include "../api/optimization.h"
#include "../api/surrogate_predict.h"
#include "../api/job.h"
#include "../api/scenario.h"
#include "../common/csv.h"
#include "../api/sweep_csv.h"
#include "../db/db.h"
#include "../study/simpool.h"

void (*api_jobs_notify)(void);


static json_t *time_or_null(double t)
{
	return t <= 0 ? json_null() : api_time_json(t, 3);
}

static json_t *parse_or_null(const char *s)
{
	json_t *j = s ? json_loads(s, JSON_DECODE_ANY, NULL) : NULL;
	return j ? j : json_null();
}

/* ---- result points ---- */

/* Called for each point with a scenario, in the numbering above; a
 * non-zero return stops the walk. */
typedef int point_fn(void *ud, long k, json_t *pt);

static int walk_one(json_t *r, long *k, point_fn *fn, void *ud)
{
	json_t *b = json_object_get(r, "best"), *f = json_object_get(r, "front"), *pt;
	size_t i;

	if (json_object_get(b, "scenario") && fn(ud, (*k)++, b))
		return 1;
	json_array_foreach(f, i, pt)
		if (json_object_get(pt, "scenario") && fn(ud, (*k)++, pt))
			return 1;
	return 0;
}

/* A calibration's points: its cases' fitted runs, k the case's index. */
static void walk_cases(json_t *res, point_fn *fn, void *ud)
{
	json_t *c;
	size_t i;

	json_array_foreach(json_object_get(res, "cases"), i, c)
		if (json_object_get(c, "scenario") && fn(ud, (long)i, c))
			return;
}

static void walk_points(const char *kind, json_t *res, point_fn *fn, void *ud)
{
	json_t *speeds = json_object_get(res, "speeds"), *r;
	long k = 0;
	size_t i;

	if (!strcmp(kind, "calibration")) {
		walk_cases(res, fn, ud);
		return;
	}
	if (!json_is_array(speeds)) {
		walk_one(res, &k, fn, ud);
		return;
	}
	json_array_foreach(speeds, i, r)
		if (walk_one(r, &k, fn, ud))
			return;
}

static int set_href(void *ud, long k, json_t *pt)
{
	char href[160];

	snprintf(href, sizeof href, "/api/v1/jobs/%s/points/%ld", (const char *)ud, k);
	json_object_set_new(pt, "href", json_string(href));
	return 0;
}

/* A calibration's targets read off a stored test (the canonical
 * problem's cases[c].targets[t].test) name, beside their residual, the
 * route of the case's fitted run rated against that test: its channel,
 * and its CFC ("cfc", default 60 as the fit took it). */
static void set_rated_hrefs(const char *job, json_t *problem, json_t *res)
{
	json_t *c, *tg;
	size_t i, t;

	json_array_foreach(json_object_get(res, "cases"), i, c) {
		json_t *pc = json_array_get(json_object_get(problem, "cases"), i);
		if (!json_object_get(c, "scenario"))
			continue;
		json_array_foreach(json_object_get(c, "residuals"), t, tg) {
			json_t *pt = json_array_get(json_object_get(pc, "targets"), t);
			const char *test = json_string_value(json_object_get(pt, "test"));
			json_t *cfc = json_object_get(pt, "cfc");
			const char *ch = json_string_value(json_object_get(pt, "channel"));
			char href[512], esc[256];
			if (!test || !api_is_id(test) || (ch && api_url_escape(ch, esc, sizeof esc)))
				continue;
			snprintf(href, sizeof href, "/api/v1/jobs/%s/points/%zu?test=%s&cfc=%d%s%s",
				 job, i, test, json_is_number(cfc) ?
				 (int)json_number_value(cfc) : 60, ch ? "&channel=" : "",
				 ch ? esc : "");
			json_object_set_new(tg, "href", json_string(href));
		}
	}
}

struct point_find {
	long want;
	json_t *pt;      /* borrowed */
};

static int find_point(void *ud, long k, json_t *pt)
{
	struct point_find *f = ud;

	if (k != f->want)
		return 0;
	f->pt = pt;
	return 1;
}

static json_t *job_json(const struct db_job *j, int heavy)
{
	char href[120];
	snprintf(href, sizeof href, "/api/v1/jobs/%s", j->id);
	json_t *o = json_pack("{s:s, s:s, s:s, s:s, s:b, s:o, s:o, s:o, s:o, s:o}",
			      "id", j->id, "kind", j->kind, "status", j->status,
			      "href", href, "cancel_requested", j->cancel,
			      "progress", parse_or_null(j->progress),
			      "created_at", time_or_null(j->created_at),
			      "started_at", time_or_null(j->started_at),
			      "finished_at", time_or_null(j->finished_at),
			      "updated_at", time_or_null(j->updated_at));
	if (j->error)
		json_object_set_new(o, "error", parse_or_null(j->error));
	if (heavy) {
		json_object_set_new(o, "problem", parse_or_null(j->problem));
		json_t *res = parse_or_null(j->result);
		walk_points(j->kind, res, set_href, (void *)j->id);
		if (!strcmp(j->kind, "calibration"))
			set_rated_hrefs(j->id, json_object_get(o, "problem"), res);
		json_object_set_new(o, "result", res);
	}
	return o;
}

/* The queue budget: as many queued jobs as the limit already wait.  A
 * full queue is 429 (try again later), not the 413 of a request too
 * large in itself.  0, or -1 with e. */
static int queue_full(struct db *d, struct err *e)
{
	long counts[JOB_N_STATUS] = {0};

	if (db_job_counts(d, counts, e) < 0)
		return -1;
	if (budget_check(BUDGET_QUEUE, "queue", counts[0] + 1.0, e) == 0)
		return 0;
	e->status = ERR_BUSY;
	return -1;
}

static void job_post(const struct api_req *rq, struct api_resp *rs,
		     const char *kind_name)
{
	const struct job_kind *k;
	json_t *body = NULL, *canon = NULL;
	char *text = NULL, id[65], state[16];
	struct db_job j;
	struct err e;
	struct db *d;

	err_clear(&e);
	memset(&j, 0, sizeof j);
	if (api_require_json(rq, rs) < 0 || api_query_only(rq, rs, NULL) < 0)
		goto out;
	if (!(k = daemon_kind_find(kind_name))) {
		api_problem(rs, ERR_NOT_IMPLEMENTED, NULL, "job kind '%s' is not available in this "
			    "build", kind_name);
		goto out;
	}
	if (!(body = api_body_object(rq, rs)))
		goto out;
	if (!(canon = k->validate(body, &e))) {
		if (e.status < ERR_BAD_INPUT || e.status >= ERR_INTERNAL)
			e.status = ERR_BAD_INPUT;
		api_problem_err(rs, &e);
		goto out;
	}
	long cost = k->cost ? k->cost(canon) : 0;
	if (cost > budget_get(BUDGET_JOB_EVALUATIONS)) {
		api_problem(rs, ERR_TOO_LARGE, "budget", "the problem plans %ld simulations, more "
			    "than the %ld one job may run", cost,
			    budget_get(BUDGET_JOB_EVALUATIONS));
		goto out;
	}
	text = json_dump_exact(canon, JSON_COMPACT);
	api_job_id(kind_name, text, id);
	if (!(d = db_thread(&e)) || queue_full(d, &e) ||
	    db_job_submit(d, id, kind_name, text, state, &e) < 0) {
		api_problem_err(rs, &e);
		goto out;
	}
	snprintf(rs->location, sizeof rs->location, "/api/v1/jobs/%s", id);
	rs->cache_control = "no-store";
	if (strcmp(state, "done") == 0) {
		if (db_job_get(d, id, 1, &j, &e) != 1) {
			api_problem_err(rs, &e);
			goto out;
		}
		api_json(rs, HTTP_OK, job_json(&j, 1));
		rs->cache = 1;
		goto out;
	}
	if (db_job_get(d, id, 0, &j, &e) != 1) {
		api_problem_err(rs, &e);
		goto out;
	}
	if (api_jobs_notify)
		api_jobs_notify();
	api_json(rs, HTTP_ACCEPTED, job_json(&j, 0));
	rs->cache = 0;
out:
	db_job_release(&j);
	free(text);
	json_decref(canon);
	json_decref(body);
}

void jobs_post_optimization(const struct api_req *rq, struct api_resp *rs)
{
	job_post(rq, rs, "optimization");
}

void jobs_post_sweep(const struct api_req *rq, struct api_resp *rs)
{
	job_post(rq, rs, "sweep");
}

void jobs_post_calibration(const struct api_req *rq, struct api_resp *rs)
{
	job_post(rq, rs, "calibration");
}

void jobs_post_sensitivity(const struct api_req *rq, struct api_resp *rs)
{
	job_post(rq, rs, "sensitivity");
}

void jobs_post_robustness(const struct api_req *rq, struct api_resp *rs)
{
	job_post(rq, rs, "robustness");
}

void jobs_list(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"status", "limit", "offset", NULL};
	const char *status = api_query(rq, "status");
	long limit, offset, total;
	struct db_job *rows;
	int n;
	struct err e;
	struct db *d;

	err_clear(&e);
	if (api_query_page(rq, rs, allowed, &limit, &offset) < 0)
		return;
	if (status) {
		if (job_status_parse(status) < 0) {
			api_problem(rs, ERR_BAD_INPUT, "status", "'status' must be queued, running, "
				    "done, failed or cancelled");
			return;
		}
	}
	if (!(d = db_thread(&e)) ||
	    db_job_list(d, status, limit, offset, &rows, &n, &total, &e) < 0) {
		api_problem_err(rs, &e);
		return;
	}
	json_t *items = json_array();
	for (int i = 0; i < n; i++)
		json_array_append_new(items, job_json(&rows[i], 0));
	db_job_list_free(rows, n);
	api_page(rs, items, total, limit, offset);
}

/* 1 found (j filled), else rs filled. */
static int load(const struct api_req *rq, struct api_resp *rs, struct db_job *j,
		int heavy)
{
	const char *id = rq->params[0];
	struct err e;
	struct db *d;
	err_clear(&e);
	memset(j, 0, sizeof *j);
	if (!api_is_id(id)) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no job '%s' (ids are 64 hex digits)", id);
		return 0;
	}
	int rc = (d = db_thread(&e)) ? db_job_get(d, id, heavy, j, &e) : -1;
	if (rc < 0)
		api_problem_err(rs, &e);
	else if (rc == 0)
		api_problem(rs, ERR_NOT_FOUND, "id", "no job '%s'", id);
	return rc == 1;
}

void jobs_get(const struct api_req *rq, struct api_resp *rs)
{
	struct db_job j;
	if (!load(rq, rs, &j, 1))
		return;
	api_json(rs, HTTP_OK, job_json(&j, 1));
	rs->cache_control = "no-cache";
	db_job_release(&j);
}

/* Point k of a finished job's result: its canonical scenario, run with
 * the pulse (so the simulation one request reaches holds it), stored
 * with source "optimizer", answered 303 to /api/v1/simulations/{id} --
 * or, with report.html's ?test=ID[&channel=SEL][&cfc=N], to its report
 * rated against that stored test. */
void jobs_point(const struct api_req *rq, struct api_resp *rs)
{
	struct db_job j;
	struct point_find f = {.want = -1, .pt = NULL};
	struct simpool_rating rt;
	struct scenario sc;
	struct err e;
	json_t *res = NULL, *scj = NULL;
	char *end;

	if (sims_report_query(rq, rs, &rt) < 0 || !load(rq, rs, &j, 1))
		return;
	scenario_init(&sc);
	f.want = strtol(rq->params[1], &end, 10);
	if (strcmp(j.status, "done") != 0 || !j.result) {
		api_problem(rs, ERR_CONFLICT, "status", "job '%s' is %s, not done", j.id, j.status);
		goto out;
	}
	res = json_loads(j.result, JSON_DECODE_ANY, NULL);
	if (*rq->params[1] && !*end && f.want >= 0)
		walk_points(j.kind, res, find_point, &f);
	if (!f.pt) {
		api_problem(rs, ERR_NOT_FOUND, "k", "job '%.12s' has no result point '%.20s' "
			    "(the points' \"href\" name them)", j.id, rq->params[1]);
		goto out;
	}
	scj = json_deep_copy(json_object_get(f.pt, "scenario"));
	json_object_set_new(scj, "pulse", json_true());
	if (scenario_from_json(scj, NULL, &sc, &e) < 0) {
		e.status = ERR_INTERNAL;
		api_problem_err(rs, &e);
		goto out;
	}
	if (rt.test)
		sims_see_rated(rq, rs, &sc, "optimizer", &rt);
	else
		sims_see_scenario(rq, rs, &sc, "optimizer");
out:
	scenario_release(&sc);
	json_decref(scj);
	json_decref(res);
	db_job_release(&j);
}

/* A finished surrogate study's kriging or RBF surface at the points of
 * the body (api/surrogate_predict.h): computed in the request, bounded
 * by the predict-points budget. */
void jobs_predict(const struct api_req *rq, struct api_resp *rs)
{
	struct db_job j;
	struct err e;
	json_t *res = NULL, *body = NULL, *o;

	err_clear(&e);
	if (api_require_json(rq, rs) < 0 || api_query_only(rq, rs, NULL) < 0)
		return;
	if (!load(rq, rs, &j, 1))
		return;
	if (strcmp(j.status, "done") != 0 || !j.result) {
		api_problem(rs, ERR_CONFLICT, "status", "job '%s' is %s, not done", j.id, j.status);
		goto out;
	}
	if (!(body = api_body_object(rq, rs)))
		goto out;
	res = json_loads(j.result, JSON_DECODE_ANY, NULL);
	if (!(o = surrogate_predict(res, body, &e))) {
		api_problem_err(rs, &e);
		goto out;
	}
	api_json(rs, HTTP_OK, o);
	rs->cache_control = "no-store";
out:
	json_decref(res);
	json_decref(body);
	db_job_release(&j);
}

void jobs_delete(const struct api_req *rq, struct api_resp *rs)
{
	struct db_job j;
	struct err e;
	struct db *d;
	err_clear(&e);
	if (!load(rq, rs, &j, 0))
		return;
	db_job_release(&j);
	if (!(d = db_thread(&e)) || db_job_cancel(d, rq->params[0], &e) < 0 ||
	    db_job_get(d, rq->params[0], 0, &j, &e) != 1) {
		api_problem_err(rs, &e);
		return;
	}
	/* 202: a running job stops at its next cancellation check. */
	api_json(rs, strcmp(j.status, "running") == 0 ? HTTP_ACCEPTED : HTTP_OK, job_json(&j, 0));
	rs->cache_control = "no-store";
	db_job_release(&j);
}

/* The rows of a finished job: the result itself if it is an array, else
 * its first array member among the usual names. */
static json_t *result_rows(json_t *res)
{
	static const char *const keys[] = {"runs", "rows", "results", "items",
		"points", "front", NULL};
	if (json_is_array(res))
		return res;
	for (int i = 0; keys[i]; i++) {
		json_t *a = json_object_get(res, keys[i]);
		if (json_is_array(a))
			return a;
	}
	return NULL;
}

/* A finished job's result, loaded for export: the rows are either in
 * the document (rows, a borrowed array inside res) or, for a sweep, in
 * the store (streamed = 1, count of them; res is its summary). */
struct job_result {
	char id[65], kind[32];
	json_t *res;
	json_t *rows;
	int streamed;
	long count, failed;
};

/* 0 with r filled, else -1 with rs filled.  An optimisation's own CSV
 * knows the front / best / per-speed layouts: its r->rows may be NULL. */
static int load_result(const struct api_req *rq, struct api_resp *rs,
		       struct job_result *r)
{
	struct db_job j;
	memset(r, 0, sizeof *r);
	if (!load(rq, rs, &j, 1))
		return -1;
	if (strcmp(j.status, "done") != 0 || !j.result) {
		api_problem(rs, ERR_CONFLICT, "status", "job '%s' is %s, not done", j.id, j.status);
		db_job_release(&j);
		return -1;
	}
	r->res = json_loads(j.result, JSON_DECODE_ANY, NULL);
	snprintf(r->id, sizeof r->id, "%s", j.id);
	snprintf(r->kind, sizeof r->kind, "%s", j.kind);
	db_job_release(&j);
	if (r->res && strcmp(r->kind, "sweep") == 0 &&
	    json_is_object(json_object_get(r->res, "links"))) {
		r->streamed = 1;
		r->count = (long)json_integer_value(json_object_get(r->res, "count"));
		r->failed = (long)json_integer_value(json_object_get(r->res, "failed"));
		return 0;
	}
	if (r->res && strcmp(r->kind, "optimization") == 0)
		return 0;
	if (!r->res || !(r->rows = result_rows(r->res))) {
		api_problem(rs, ERR_CONFLICT, NULL, "this job's result has no rows to export");
		json_decref(r->res);
		r->res = NULL;
		return -1;
	}
	return 0;
}

/* ?offset=&limit= of an export (rows offset .. offset+limit-1 of n). */
static int export_range(const struct api_req *rq, struct api_resp *rs, long n,
			long *from, long *to)
{
	static const char *const allowed[] = {"limit", "offset", NULL};
	long off, lim;
	if (api_query_only(rq, rs, allowed) < 0 ||
	    api_query_long(rq, rs, "offset", 0, 0, LONG_MAX, &off) < 0 ||
	    api_query_long(rq, rs, "limit", LONG_MAX, 0, LONG_MAX, &lim) < 0)
		return -1;
	*from = off < n ? off : n;
	*to = lim < n - *from ? *from + lim : n;
	return 0;
}

/* The rows as CSV under a header of their columns (the union of their
 * leaves, first seen first); malloc'd. */
static char *rows_csv(json_t *rows, size_t from, size_t to, size_t *len)
{
	struct strbuf sb = STRBUF_INIT;
	json_t *cols = json_array(), *seen = json_object(), *v;
	size_t i;

	json_array_foreach(rows, i, v)
		sweep_csv_columns_add(v, cols, seen);
	json_decref(seen);
	sweep_csv_header(&sb, cols);
	for (i = from; i < to; i++)
		sweep_csv_row_tree(&sb, cols, json_array_get(rows, i));
	json_decref(cols);
	return strbuf_detach(&sb, len);
}

/* ---- rows streamed from the store (sweep jobs) ----
 * The answer is produced a page at a time on the connection's thread as
 * the client reads it: at most EXPORT_PAGE rows in memory, and no read
 * transaction held between pages. */
#define EXPORT_PAGE 512

struct rows_stream {
	char job[65];
	long next, end;         /* rows still to send: next .. end-1 */
	json_t *cols;           /* CSV columns, NULL for JSON Lines */
	struct strbuf page;
	size_t sent;            /* bytes of page already sent */
	struct err e;
};

static int stream_line(void *ud, long idx, const char *line, size_t len)
{
	struct rows_stream *s = ud;
	s->next = idx + 1;
	if (idx >= s->end)
		return 1;
	if (!s->cols) {
		strbuf_add(&s->page, line, len);
		strbuf_addch(&s->page, '\n');
		return 0;
	}
	/* the streaming row: no tree per line (api/sweep_csv.h) */
	sweep_csv_row_line(&s->page, s->cols, line, len);
	return 0;
}

/* Refill the page from the store; -1 on a store error. */
static int stream_refill(struct rows_stream *s)
{
	struct db *d;
	strbuf_setlen(&s->page, 0);
	s->sent = 0;
	while (s->page.len == 0 && s->next < s->end) {
		long want = s->end - s->next < EXPORT_PAGE ? s->end - s->next : EXPORT_PAGE;
		int n = (d = db_thread(&s->e))
			? db_sweep_rows_page(d, s->job, s->next, want, stream_line, s, &s->e)
			: -1;
		if (n < 0) {
			fprintf(stderr, "crashpulsed: job %.12s export: %s\n", s->job, s->e.msg);
			return -1;
		}
		if (n == 0)
			s->end = s->next;
	}
	return 0;
}

static long stream_read(void *ud, char *buf, size_t max)
{
	struct rows_stream *s = ud;
	if (s->sent == s->page.len && stream_refill(s) < 0)
		return -1;
	size_t n = s->page.len - s->sent < max ? s->page.len - s->sent : max;
	memcpy(buf, s->page.buf + s->sent, n);
	s->sent += n;
	return (long)n;
}

static void stream_free(void *ud)
{
	struct rows_stream *s = ud;
	strbuf_release(&s->page);
	json_decref(s->cols);
	free(s);
}

static struct rows_stream *stream_new(const char *job, long from, long to)
{
	struct rows_stream *s = xcalloc(1, sizeof *s);
	snprintf(s->job, sizeof s->job, "%s", job);
	s->next = from;
	s->end = to;
	strbuf_init(&s->page, 0);
	return s;
}

/* The columns of the leading rows, up to the first one that ran (every
 * run of a sweep has the same leaves; a failed row has index, error and
 * field). */
struct columns_acc {
	json_t *cols, *seen;
	int found;
};

static int first_columns(void *ud, long idx, const char *line, size_t len)
{
	struct columns_acc *acc = ud;
	json_t *v = json_loadb(line, len, 0, NULL);
	(void)idx;
	sweep_csv_columns_add(v, acc->cols, acc->seen);
	acc->found = json_object_get(v, "metrics") != NULL;
	json_decref(v);
	return acc->found;
}

/* The CSV columns of a stored sweep: the same union, first seen first,
 * that rows_csv gives for rows in a document.  NULL on a store error. */
static json_t *stream_columns(const struct job_result *r, struct err *e)
{
	struct columns_acc acc = {json_array(), json_object(), 0};
	struct db *d = db_thread(e);
	long from = 0;
	int n = 0;

	while (d && !acc.found && from < r->count &&
	       (n = db_sweep_rows_page(d, r->id, from, EXPORT_PAGE, first_columns,
				       &acc, e)) > 0)
		from += n;
	if (!d || n < 0) {
		json_decref(acc.cols);
		json_decref(acc.seen);
		return NULL;
	}
	if (r->failed > 0) {
		static const char *const errcols[] = {"index", "error", "field", NULL};
		for (int i = 0; errcols[i]; i++)
			if (!json_object_get(acc.seen, errcols[i]))
				json_array_append_new(acc.cols, json_string(errcols[i]));
	}
	json_decref(acc.seen);
	return acc.cols;
}

void jobs_result_jsonl(const struct api_req *rq, struct api_resp *rs)
{
	struct job_result r;
	struct strbuf sb = STRBUF_INIT;
	long from, to;
	size_t len;

	if (load_result(rq, rs, &r) < 0)
		return;
	long n = r.streamed ? r.count : r.rows ? (long)json_array_size(r.rows) : 0;
	if (export_range(rq, rs, n, &from, &to) < 0)
		goto out;
	if (r.streamed) {
		api_stream(rs, HTTP_OK, "application/jsonl", stream_read, stream_free,
			   stream_new(r.id, from, to));
		goto out;
	}
	if (!r.rows) {
		api_problem(rs, ERR_CONFLICT, NULL, "this job's result has no rows to export");
		goto out;
	}
	for (long i = from; i < to; i++) {
		char *line = json_dump_exact(json_array_get(r.rows, i),
					     JSON_COMPACT | JSON_ENCODE_ANY);
		strbuf_addstr(&sb, line);
		strbuf_addch(&sb, '\n');
		free(line);
	}
	char *buf = strbuf_detach(&sb, &len);
	api_text(rs, HTTP_OK, "application/jsonl", buf, len);
out:
	json_decref(r.res);
}

void jobs_result_csv(const struct api_req *rq, struct api_resp *rs)
{
	struct job_result r;
	struct err e;
	long from, to;
	char *csv;
	size_t len;

	err_clear(&e);
	if (load_result(rq, rs, &r) < 0)
		return;
	long n = r.streamed ? r.count : r.rows ? (long)json_array_size(r.rows) : 0;
	if (export_range(rq, rs, n, &from, &to) < 0)
		goto out;
	if (r.streamed) {
		struct rows_stream *s = stream_new(r.id, from, to);
		if (!(s->cols = stream_columns(&r, &e))) {
			stream_free(s);
			api_problem_err(rs, &e);
			goto out;
		}
		sweep_csv_header(&s->page, s->cols);
		api_stream(rs, HTTP_OK, "text/csv; charset=utf-8", stream_read, stream_free, s);
		goto out;
	}
	if (!r.rows) { /* an optimisation: its own table */
		csv = optimization_result_csv(r.res);
		len = strlen(csv);
	} else {
		csv = rows_csv(r.rows, (size_t)from, (size_t)to, &len);
	}
	api_text(rs, HTTP_OK, "text/csv; charset=utf-8", csv, len);
out:
	json_decref(r.res);
}
