/*
 * This file contains the operations endpoints: /healthz (the database
 * answers), /metrics (Prometheus text) and /openapi.json.
 */
#include <stdio.h>
#include <string.h>
#include "api.h"
#include "../api/scenario.h"
#include "daemon.h"
#include "stats.h"
#include "../db/db.h"

void ops_healthz(const struct api_req *rq, struct api_resp *rs)
{
	struct err e;
	struct db *d;
	(void)rq;
	err_clear(&e);
	rs->cache_control = "no-store";
	if (!(d = db_thread(&e)) || db_ping(d, &e) < 0) {
		api_problem(rs, ERR_UNAVAILABLE, "database", "database unreachable: %s", e.msg);
		return;
	}
	if (db_store_state(d, &e) < 0) {
		/* a full disk's message says so already (db/db.c) */
		api_problem(rs, ERR_UNAVAILABLE, "database", "the store takes no writes: %s%s", e.msg,
			    strstr(e.msg, "reads still work") ? "" : " (reads still work)");
		return;
	}
	static const char ok[] = "{\"status\":\"ok\",\"database\":\"ok\","
		"\"version\":\"" CRASHPULSE_VERSION "\"}";
	api_text(rs, HTTP_OK, "application/json", xstrdup(ok), sizeof ok - 1);
}

void ops_metrics(const struct api_req *rq, struct api_resp *rs)
{
	struct strbuf sb = STRBUF_INIT;
	size_t len;
	long counts[JOB_N_STATUS];
	struct err e;
	struct db *d;
	struct simpool *pool = api_daemon.pool;
	(void)rq;

	err_clear(&e);
	stats_render(&sb);
	strbuf_addf(&sb,
		    "# HELP crashpulse_simulations_computed_total Simulations run "
		    "by the worker pool.\n"
		    "# TYPE crashpulse_simulations_computed_total counter\n"
		    "crashpulse_simulations_computed_total %ld\n"
		    "# HELP crashpulse_simulation_queue_depth Simulations waiting "
		    "or running.\n"
		    "# TYPE crashpulse_simulation_queue_depth gauge\n"
		    "crashpulse_simulation_queue_depth %d\n"
		    "# HELP crashpulse_simulation_workers Simulation worker threads.\n"
		    "# TYPE crashpulse_simulation_workers gauge\n"
		    "crashpulse_simulation_workers %d\n",
		    simpool_computed(pool), simpool_depth(pool), simpool_workers(pool));
	if ((d = db_thread(&e)) && db_job_counts(d, counts, &e) == 0) {
		strbuf_addstr(&sb,
			      "# HELP crashpulse_jobs Jobs in the store by status.\n"
			      "# TYPE crashpulse_jobs gauge\n");
		for (int i = 0; i < JOB_N_STATUS; i++)
			strbuf_addf(&sb,
				    "crashpulse_jobs{status=\"%s\"} %ld\n",
				    db_job_statuses[i], counts[i]);
		strbuf_addf(&sb,
			    "# HELP crashpulse_job_queue_depth Jobs waiting.\n"
			    "# TYPE crashpulse_job_queue_depth gauge\n"
			    "crashpulse_job_queue_depth %ld\n"
			    "# HELP crashpulse_simulations_stored Results in the store.\n"
			    "# TYPE crashpulse_simulations_stored gauge\n"
			    "crashpulse_simulations_stored %ld\n",
			    counts[0], db_sim_count(d));
	}
	char *buf = strbuf_detach(&sb, &len);
	api_text(rs, HTTP_OK, "text/plain; version=0.0.4; charset=utf-8", buf, len);
	rs->cache_control = "no-store";
}

/* Built per request: it is asked for rarely, and a cache would need a
 * lock (threads are not the JSON edge's). */
void ops_openapi(const struct api_req *rq, struct api_resp *rs)
{
	json_t *j = openapi_doc();
	char *text = json_dumps(j, JSON_INDENT(1) | JSON_SORT_KEYS);

	(void)rq;
	json_decref(j);
	api_text(rs, HTTP_OK, "application/json", text, strlen(text));
	rs->cache_control = "public, max-age=300";
}
