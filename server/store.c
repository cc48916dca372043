/*
 * This file contains the daemon's study store (study/store.h) over db/:
 * each call uses the calling thread's own connection (db_thread), so any
 * worker may call it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "store.h"
#include "../db/db.h"

static int sim_put(void *ud, const struct store_sim *s, int *inserted, struct err *e)
{
	struct db *d = db_thread(e);
	struct db_sim r = {0};

	(void)ud;
	if (!d)
		return -1;
	snprintf(r.id, sizeof r.id, "%s", s->id);
	r.model = (char *)s->model;
	r.speed_kmh = s->speed_kmh;
	r.scenario = (char *)s->scenario;
	r.metrics = (char *)s->metrics;
	r.result = (char *)s->result;
	r.result_len = s->result_len;
	r.source = (char *)s->source;
	r.version = (char *)s->version;
	return db_sim_put(d, &r, inserted, e);
}

static int sim_result(void *ud, const char *id, char **text, size_t *len, struct err *e)
{
	struct db *d = db_thread(e);
	struct db_sim r = {0};
	int rc;

	(void)ud;
	if (!d)
		return -1;
	rc = db_sim_get(d, id, DB_SIM_RESULT, &r, e);
	if (rc == 1) {
		*text = r.result;
		*len = r.result_len;
		r.result = NULL;
	}
	db_sim_release(&r);
	return rc;
}

static int rows_put(void *ud, const char *job, long first, int n, char *const *lines,
		    struct err *e)
{
	struct db *d = db_thread(e);

	(void)ud;
	return d ? db_sweep_rows_put(d, job, first, n, lines, e) : -1;
}

static int rows_next(void *ud, const char *job, long *next, struct err *e)
{
	struct db *d = db_thread(e);

	(void)ud;
	return d ? db_sweep_rows_next(d, job, next, e) : -1;
}

static int rows_cut(void *ud, const char *job, long from, struct err *e)
{
	struct db *d = db_thread(e);

	(void)ud;
	return d ? db_sweep_rows_cut(d, job, from, e) : -1;
}

static int test_get(void *ud, const char *id, struct store_test *t, struct err *e)
{
	struct db *d = db_thread(e);
	struct db_test r = {0};
	int rc;

	(void)ud;
	if (!d)
		return -1;
	rc = db_test_get(d, id, 1, &r, e);
	if (rc == 1) {
		t->name = r.name;
		t->format = r.format;
		t->data = r.data;
		t->data_len = r.data_len;
		r.name = r.format = r.data = NULL;
	}
	db_test_release(&r);
	return rc;
}

static int cancel_requested(void *ud, const char *job, struct err *e)
{
	struct db *d = db_thread(e);

	(void)ud;
	return d ? db_job_cancel_requested(d, job, e) : -1;
}

const struct study_store server_store = {
	.sim_put = sim_put,
	.sim_result = sim_result,
	.rows_put = rows_put,
	.rows_next = rows_next,
	.rows_cut = rows_cut,
	.test_get = test_get,
	.cancel_requested = cancel_requested,
};
