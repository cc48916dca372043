/*
 * This file contains the /api/v1/simulations handlers.  The store is the
 * cache: a POSTed scenario is canonicalised and hashed (scenario_id) and
 * a stored result is answered as it is, without simulating; otherwise
 * the scenario goes to the worker pool, which runs, encodes and stores
 * it.  Stored results are served from their JSON text, never re-encoded.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "../api/budget.h"
#include "api.h"
#include "../api/report.h"
#include "../api/scenario.h"
#include "daemon.h"
#include "../db/db.h"
#include "../signal/j211.h"
#include "../signal/select.h"
#include <nettle/sha2.h>

/* Splice "cached" in front of the stored object's members. */
static char *with_cached(const char *text, size_t len, int cached, size_t *out_len)
{
	const char *tag = cached ? "{\"cached\":true" : "{\"cached\":false";
	size_t tl = strlen(tag);
	/* text is "{...}" as json_dump_exact wrote it */
	int empty = len < 3;
	char *s = xmalloc(tl + len + 2);
	memcpy(s, tag, tl);
	if (empty) {
		s[tl] = '}';
		*out_len = tl + 1;
	} else {
		s[tl] = ',';
		memcpy(s + tl + 1, text + 1, len - 1);
		*out_len = tl + len;
	}
	s[*out_len] = 0;
	return s;
}

static void set_result_headers(struct api_resp *rs, const char *id)
{
	snprintf(rs->location, sizeof rs->location, "/api/v1/simulations/%s", id);
	snprintf(rs->etag, sizeof rs->etag, "\"%s\"", id);
	/* Content-addressed: the same id always names the same result. */
	rs->cache_control = "public, max-age=86400";
}

/* A problem from the simulation pool: a full queue (429) or a shutdown
 * (503) tells the client when to retry. */
static void pool_problem(struct api_resp *rs, const struct err *e)
{
	api_problem_err(rs, e);
	if (e->status == ERR_BUSY || e->status == ERR_UNAVAILABLE)
		rs->retry_after = 1;
}

/* The answer to a POST that simulated. */
static void post_answer(struct api_resp *rs, const char *id, const char *then,
			struct simpool_out *out)
{
	size_t n;

	(void)then;
	if (out->e.status) {
		pool_problem(rs, &out->e);
		return;
	}
	/* A concurrent identical POST may have stored it first: the text is
	 * the same either way, and this request did simulate. */
	char *s = with_cached(out->text, out->len, out->shared, &n);
	free(out->text);
	out->text = NULL;
	api_text(rs, HTTP_OK, "application/json", s, n);
	rs->cache = out->shared;
	set_result_headers(rs, id);
}

/* The answer to a request that wants the stored result's address: 303
 * See Other to it (a client following it GETs the result), or with then
 * (not "") to that route of it ("/report.html?test=..."). */
static void see_other_answer(struct api_resp *rs, const char *id, const char *then,
			     struct simpool_out *out)
{
	char href[sizeof rs->location];

	if (out->e.status) {
		pool_problem(rs, &out->e);
		return;
	}
	snprintf(href, sizeof href, "/api/v1/simulations/%s%s", id, then ? then : "");
	api_json(rs, HTTP_SEE_OTHER, json_pack("{s:s, s:s}", "id", id, "href", href));
	snprintf(rs->location, sizeof rs->location, "%s", href);
	rs->cache_control = "no-cache";
	rs->cache = out->shared;
}

/* How a request answers once the pool has run its scenario. */
typedef void pool_answer(struct api_resp *rs, const char *id, const char *then,
			 struct simpool_out *out);

struct pending {
	struct simpool_task *t;
	char id[65];
	pool_answer *answer;
	char then[sizeof ((struct api_resp *)0)->location]; /* see_other_answer's */
};

/* A parked request's answer, on its network thread (api_resp.finish). */
static void pending_finish(void *p, struct api_resp *rs)
{
	struct pending *pp = p;
	struct simpool_out out;
	simpool_task_result(pp->t, &out);
	pp->answer(rs, pp->id, pp->then, &out);
	free(out.text);
	simpool_task_free(pp->t);
	free(pp);
}

/* Run sc on the pool: parked (rs->pending) when the server can wait
 * without blocking, else waiting here.  0 when rs->pending was set or the
 * outcome is in *out, -1 with rs filled. */
static int run_on_pool(const struct api_req *rq, struct api_resp *rs,
		       const struct scenario *sc, int what, const char *source,
		       const struct simpool_rating *rt, const char *id, const char *then,
		       pool_answer *answer, struct simpool_out *out)
{
	struct err e;
	err_clear(&e);
	if (rq->wake) {
		struct pending *pp = xcalloc(1, sizeof *pp);
		snprintf(pp->id, sizeof pp->id, "%s", id);
		snprintf(pp->then, sizeof pp->then, "%s", then ? then : "");
		pp->answer = answer;
		pp->t = rt ? simpool_submit_rated(api_daemon.pool, sc, rt, id, rq->wake,
						  rq->wake_ud, &e)
			   : simpool_submit(api_daemon.pool, sc, what, source, id, rq->wake,
					    rq->wake_ud, &e);
		if (!pp->t) {
			free(pp);
			pool_problem(rs, &e);
			return -1;
		}
		rs->pending = pp;
		rs->finish = pending_finish;
		return 0;
	}
	if ((rt ? simpool_run_rated(api_daemon.pool, sc, rt, out)
		: simpool_run(api_daemon.pool, sc, what, source, out)) < 0) {
		pool_problem(rs, &out->e);
		return -1;
	}
	return 0;
}

/* Who a stored simulation came from (db_sim.source): POST's ?source=
 * takes one of these; a result point's route (jobs_api.c) says
 * "optimizer". */
static const char *const sim_sources[] = {"api", "web", "cli", "optimizer", NULL};

/* The stored result of sc, or sc run on the pool and stored with source
 * (a static string): answered as POST does (200 with the result), or
 * with see_other as a 303 to it (to its route then, when not NULL). */
static void sims_answer(const struct api_req *rq, struct api_resp *rs,
			const struct scenario *sc, const char *source, int see_other,
			const char *then)
{
	struct err e;
	struct db_sim row;
	struct simpool_out out;
	struct db *d;
	char id[65];
	size_t n;

	err_clear(&e);
	memset(&out, 0, sizeof out);
	scenario_id(sc, id);
	int found = (d = db_thread(&e)) ? db_sim_get(d, id, DB_SIM_RESULT, &row, &e) : -1;
	if (found < 0) {
		api_problem_err(rs, &e);
		return;
	}
	if (found && see_other) {
		db_sim_release(&row);
		out.shared = 1;
		see_other_answer(rs, id, then, &out);
	} else if (found) {
		char *s = with_cached(row.result, row.result_len, 1, &n);
		db_sim_release(&row);
		api_text(rs, HTTP_OK, "application/json", s, n);
		rs->cache = 1;
		set_result_headers(rs, id);
	} else {
		pool_answer *answer = see_other ? see_other_answer : post_answer;
		if (run_on_pool(rq, rs, sc, SIMPOOL_RESULT, source, NULL, id, then, answer,
				&out) == 0 && !rs->pending)
			answer(rs, id, then, &out);
	}
	free(out.text);
}

void sims_see_scenario(const struct api_req *rq, struct api_resp *rs,
		       const struct scenario *sc, const char *source)
{
	sims_answer(rq, rs, sc, source, 1, NULL);
}

void sims_see_rated(const struct api_req *rq, struct api_resp *rs,
		    const struct scenario *sc, const char *source,
		    const struct simpool_rating *rt)
{
	char then[sizeof rs->location], ch[sizeof rs->location / 2];
	int n = snprintf(then, sizeof then, "/report.html?test=%s&cfc=%d", rt->test, rt->cfc);

	if (rt->channel && (api_url_escape(rt->channel, ch, sizeof ch) ||
			    n + 9 + strlen(ch) + 84 >= sizeof then)) {
		api_problem(rs, ERR_BAD_INPUT, "channel", "'channel' must be a selector of at "
			    "most %zu characters", sizeof ch / 3 - 1);
		return;
	}
	if (rt->channel)
		snprintf(then + n, sizeof then - (size_t)n, "&channel=%s", ch);
	sims_answer(rq, rs, sc, source, 1, then);
}

void sims_post(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"source", NULL};
	const char *src = api_query(rq, "source");
	const char *source = sim_sources[0];
	struct scenario sc;
	struct err e;
	json_t *body = NULL;

	scenario_init(&sc);
	err_clear(&e);
	if (api_require_json(rq, rs) < 0 || api_query_only(rq, rs, allowed) < 0)
		goto out;
	for (int i = 0; src && sim_sources[i]; i++)
		if (!strcmp(src, sim_sources[i]))
			source = sim_sources[i];
	if (src && strcmp(src, source)) {
		api_problem(rs, ERR_BAD_INPUT, "source", "'source' must be api, web, cli or "
			    "optimizer, got '%.40s'", src);
		goto out;
	}
	if (!(body = api_body_object(rq, rs)))
		goto out;
	if (scenario_from_json(body, NULL, &sc, &e) < 0) {
		if (e.status < ERR_BAD_INPUT || e.status >= ERR_INTERNAL)
			e.status = ERR_BAD_INPUT;
		api_problem_err(rs, &e);
		goto out;
	}
	sims_answer(rq, rs, &sc, source, 0, NULL);
out:
	json_decref(body);
	scenario_release(&sc);
}

void sims_get(const struct api_req *rq, struct api_resp *rs)
{
	const char *id = rq->params[0];
	struct db_sim row;
	struct err e;
	struct db *d;

	err_clear(&e);
	if (!api_is_id(id)) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no simulation '%s' (ids are 64 hex digits)", id);
		return;
	}
	set_result_headers(rs, id);
	if (api_etag_match(rq, rs->etag)) {
		rs->status = HTTP_NOT_MODIFIED;
		rs->cache = 1;
		return;
	}
	if (!(d = db_thread(&e))) {
		api_problem_err(rs, &e);
		return;
	}
	int found = db_sim_get(d, id, DB_SIM_RESULT, &row, &e);
	if (found < 0) {
		api_problem_err(rs, &e);
		return;
	}
	if (!found) {
		rs->location[0] = rs->etag[0] = 0;
		rs->cache_control = NULL;
		api_problem(rs, ERR_NOT_FOUND, "id", "no simulation '%s'", id);
		return;
	}
	api_text(rs, HTTP_OK, "application/json", row.result, row.result_len);
	row.result = NULL;
	db_sim_release(&row);
	rs->cache = 1;
}

static void pulse_answer(struct api_resp *rs, const char *id, const char *then,
			 struct simpool_out *out)
{
	struct err e;
	struct db *d;
	(void)then;
	err_clear(&e);
	rs->etag[0] = 0;
	if (out->e.status) {
		pool_problem(rs, &out->e);
		return;
	}
	/* A pulse beyond the stored-bytes budget is served but not kept:
	 * recomputing it costs less than holding it for good (issue 10:
	 * 47 MB per 100 kHz kamal run). */
	if (budget_check(BUDGET_RESULT_BYTES, "pulse.csv", (double)out->len, &e) == 0 &&
	    (!(d = db_thread(&e)) || db_sim_set_pulse(d, id, out->text, out->len, &e) < 0)) {
		api_problem_err(rs, &e);
		return;
	}
	api_text(rs, HTTP_OK, "text/csv; charset=utf-8", out->text, out->len);
	out->text = NULL;
	rs->cache = 0;
	snprintf(rs->etag, sizeof rs->etag, "\"%s.csv\"", id);
	rs->cache_control = "public, max-age=86400";
}

/* The report page the pool drew from its run of the stored scenario. */
static void report_answer(struct api_resp *rs, const char *id, const char *then,
			  struct simpool_out *out)
{
	(void)then;
	rs->etag[0] = 0;
	rs->cache = 0;
	if (out->e.status) {
		pool_problem(rs, &out->e);
		return;
	}
	api_text(rs, HTTP_OK, "text/html; charset=utf-8", out->text, out->len);
	out->text = NULL;
	/* its inline style needs a policy of its own; still no script */
	rs->csp = REPORT_CSP;
	snprintf(rs->etag, sizeof rs->etag, "\"%s.html\"", id);
	rs->cache_control = "public, max-age=86400";
}

/* A route over a stored result's run: its etag suffix, what it answers
 * with a stored pulse (the row's, borrowed; NULL: it needs the run), what
 * the pool makes of the run (SIMPOOL_PULSE, SIMPOOL_REPORT) and the
 * answer with that (the pool's answer function, which may also keep it). */
struct pulse_route {
	const char *ext;
	void (*stored)(struct api_resp *rs, const char *id, struct db_sim *row);
	int what;
	pool_answer *pulsed;
};

/* pulse.csv and report.html: the id, a conditional GET, the stored
 * result, then its stored pulse (pulse.csv) or the stored canonical
 * scenario run again on the pool (the pulse is not stored with the
 * result: it is 100x larger; the report is drawn from the run itself).
 * A report rated against a test (rt) has an etag and a single flight of
 * its own: key, the id of the rating (rated_key); else key is the id. */
static void sims_over_pulse(const struct api_req *rq, struct api_resp *rs,
			    const struct pulse_route *how, const struct simpool_rating *rt,
			    const char *key)
{
	const char *id = rq->params[0];
	struct db_sim row;
	struct scenario sc;
	struct simpool_out out;
	struct err e;
	json_t *j = NULL;
	struct db *d;

	err_clear(&e);
	memset(&row, 0, sizeof row);
	memset(&out, 0, sizeof out);
	scenario_init(&sc);
	if (!api_is_id(id)) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no simulation '%s' (ids are 64 hex digits)", id);
		goto out;
	}
	snprintf(rs->etag, sizeof rs->etag, "\"%s.%s\"", key, how->ext);
	if (api_etag_match(rq, rs->etag)) {
		rs->status = HTTP_NOT_MODIFIED;
		rs->cache = 1;
		goto out;
	}
	if (!(d = db_thread(&e))) {
		api_problem_err(rs, &e);
		goto out;
	}
	int found = db_sim_get(d, id, DB_SIM_ALL, &row, &e);
	if (found <= 0) {
		rs->etag[0] = 0;
		if (found < 0)
			api_problem_err(rs, &e);
		else
			api_problem(rs, ERR_NOT_FOUND, "id", "no simulation '%s'", id);
		goto out;
	}
	if (row.pulse_csv && how->stored) {
		how->stored(rs, id, &row);
		rs->cache = 1;
		goto out;
	}
	if (!(j = json_parse_bounded(row.scenario, strlen(row.scenario),
				     JSON_MAX_DEPTH, &e)) ||
	    scenario_from_json(j, NULL, &sc, &e) < 0) {
		e.status = ERR_INTERNAL;
		rs->etag[0] = 0;
		api_problem_err(rs, &e);
		goto out;
	}
	rs->etag[0] = 0;        /* the answer sets it once it has a page */
	if (run_on_pool(rq, rs, &sc, how->what, NULL, rt, key, NULL, how->pulsed, &out) == 0 &&
	    !rs->pending)
		how->pulsed(rs, key, NULL, &out);
out:
	free(out.text);
	json_decref(j);
	scenario_release(&sc);
	db_sim_release(&row);
}

static void pulse_stored(struct api_resp *rs, const char *id, struct db_sim *row)
{
	(void)id;
	rs->cache_control = "public, max-age=86400";
	api_text(rs, HTTP_OK, "text/csv; charset=utf-8", row->pulse_csv, row->pulse_len);
	row->pulse_csv = NULL;
}

void sims_pulse(const struct api_req *rq, struct api_resp *rs)
{
	static const struct pulse_route how = {"csv", pulse_stored, SIMPOOL_PULSE,
					       pulse_answer};

	sims_over_pulse(rq, rs, &how, NULL, rq->params[0]);
}

/* The id of simulation id's report rated as rt says: the SHA-256 of both
 * ids, the channel and the CFC, so that the rated page is cached (etag,
 * single flight) apart from the plain one and from other ratings. */
static void rated_key(const char *id, const struct simpool_rating *rt, char hex[65])
{
	char text[256];
	struct sha256_ctx h;
	unsigned char dg[SHA256_DIGEST_SIZE];
	int n = snprintf(text, sizeof text, "crashpulse-rated-report\n%s\n%s\n%s\n%d", id,
			 rt->test, rt->channel ? rt->channel : "", rt->cfc);

	sha256_init(&h);
	sha256_update(&h, (size_t)n, (const unsigned char *)text);
	sha256_digest(&h, sizeof dg, dg);
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		snprintf(hex + 2 * i, 3, "%02x", dg[i]);
}

/* ?test=ID[&channel=SEL][&cfc=N] into rt (api.h; rt->test NULL: a
 * plain report). */
int sims_report_query(const struct api_req *rq, struct api_resp *rs,
		      struct simpool_rating *rt)
{
	static const char *const allowed[] = {"test", "channel", "cfc", NULL};
	struct db_test row;
	struct err e;
	struct db *d;
	long cfc;
	int found;

	err_clear(&e);
	rt->test = api_query(rq, "test");
	rt->channel = api_query(rq, "channel");
	if (api_query_only(rq, rs, allowed) < 0 ||
	    api_query_long(rq, rs, "cfc", 0, 0, 1000, &cfc) < 0)
		return -1;
	if (cfc && !j211_valid_cfc((int)cfc))
		return api_problem(rs, ERR_BAD_INPUT, "cfc", "'cfc' must be 60, 180, 600 or 1000 "
				   "(0: unfiltered)"), -1;
	rt->cfc = (int)cfc;
	if (!rt->test && (rt->channel || api_query(rq, "cfc")))
		return api_problem(rs, ERR_BAD_INPUT, "test", "'channel' and 'cfc' choose the "
				   "test's channel: give 'test', a stored test's id"), -1;
	if (rt->channel && select_check(rt->channel, "channel", &e)) {
		snprintf(e.field, sizeof e.field, "channel");
		return api_problem_err(rs, &e), -1;
	}
	if (!rt->test)
		return 0;
	if (!api_is_id(rt->test))
		return api_problem(rs, ERR_NOT_FOUND, "test", "no test '%.80s' ('test' is a stored "
				   "test's id: 64 hex digits)", rt->test), -1;
	if (!(d = db_thread(&e)) || (found = db_test_get(d, rt->test, 0, &row, &e)) < 0)
		return api_problem_err(rs, &e), -1;
	if (!found)
		return api_problem(rs, ERR_NOT_FOUND, "test", "no test '%s'", rt->test), -1;
	db_test_release(&row);
	return 0;
}

void sims_report(const struct api_req *rq, struct api_resp *rs)
{
	static const struct pulse_route how = {"html", NULL, SIMPOOL_REPORT, report_answer};
	struct simpool_rating rt;
	char key[65];

	if (sims_report_query(rq, rs, &rt) < 0)
		return;
	if (!rt.test) {
		sims_over_pulse(rq, rs, &how, NULL, rq->params[0]);
		return;
	}
	rated_key(rq->params[0], &rt, key);
	sims_over_pulse(rq, rs, &how, &rt, key);
}


/* What sets a stored run apart from the model's defaults at its mass:
 * {"params.NAME" | "design.NAME": value} of the values that differ. */
static json_t *overrides_json(const struct scenario *sc)
{
	const struct model *m = sc->model;
	struct scenario dflt = *sc;
	struct model_inst *a = xmalloc(sizeof(*a)), *b = xmalloc(sizeof(*b));
	json_t *o = json_object();
	char name[96];

	memset(dflt.params_set, 0, sizeof(dflt.params_set));
	scenario_prepare(sc, a);
	scenario_prepare(&dflt, b);
	for (int k = 0; k < m->n_params; k++)
		if (fabs(a->p[k] - b->p[k]) > 1e-12 * fabs(b->p[k])) {
			snprintf(name, sizeof name, "params.%s", m->params[k].name);
			json_object_set_new(o, name, json_real(a->p[k]));
		}
	for (int k = 0; k < m->n_design; k++)
		if (sc->design[k] != m->design[k].def) {
			snprintf(name, sizeof name, "design.%s", m->design[k].name);
			json_object_set_new(o, name, json_real(sc->design[k]));
		}
	free(a);
	free(b);
	return o;
}

/* One row of the list: where it is, what it ran (mass, scaling and the
 * values that differ from the defaults), who asked first, its metrics. */
static json_t *list_item(const struct db_sim *row)
{
	char href[120];
	struct scenario sc;
	struct err e;
	json_t *m = json_loads(row->metrics, JSON_DECODE_ANY, NULL);
	json_t *scj = json_loads(row->scenario, 0, NULL);
	json_t *o;

	snprintf(href, sizeof href, "/api/v1/simulations/%s", row->id);
	o = json_pack("{s:s, s:s, s:f, s:o, s:s, s:s, s:o, s:o}",
		      "id", row->id, "model", row->model, "speed_kmh", row->speed_kmh,
		      "created_at", api_time_json(row->created_at, 6),
		      "model_version", row->version ? row->version : "",
		      "href", href, "metrics", m ? m : json_null(),
		      "source", row->source ? json_string(row->source) : json_null());
	if (scj && scenario_from_json(scj, NULL, &sc, &e) == 0) {
		json_object_set_new(o, "vehicle_mass_kg", json_real(sc.vehicle_mass_kg));
		json_object_set_new(o, "scale_with_mass", json_boolean(sc.scale_with_mass));
		json_object_set_new(o, "overrides", overrides_json(&sc));
	}
	if (scj)
		scenario_release(&sc);
	json_decref(scj);
	return o;
}

void sims_list(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"model", "speed_kmh", "limit",
		"offset", NULL};
	const char *model = api_query(rq, "model");
	const char *sp = api_query(rq, "speed_kmh");
	double speed = -1;
	long limit, offset, total;
	struct db_sim *rows;
	int n;
	struct err e;
	struct db *d;

	err_clear(&e);
	if (api_query_page(rq, rs, allowed, &limit, &offset) < 0)
		return;
	if (model && !model_find(model)) {
		api_problem(rs, ERR_BAD_INPUT, "model", "unknown model '%s'", model);
		return;
	}
	if (sp) {
		char *end;
		speed = strtod(sp, &end);
		if (!*sp || *end || !isfinite(speed) || speed < 0 ||
		    speed > SCENARIO_MAX_SPEED_KMH) {
			api_problem(rs, ERR_BAD_INPUT, "speed_kmh", "'speed_kmh' must be a number "
				    "in [0, %g]", SCENARIO_MAX_SPEED_KMH);
			return;
		}
	}
	if (!(d = db_thread(&e)) ||
	    db_sim_list(d, model, speed, limit, offset, &rows, &n, &total, &e) < 0) {
		api_problem_err(rs, &e);
		return;
	}
	json_t *items = json_array();
	for (int i = 0; i < n; i++)
		json_array_append_new(items, list_item(&rows[i]));
	db_sim_list_free(rows, n);
	api_page(rs, items, total, limit, offset);
}
