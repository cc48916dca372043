/*
 * This file contains db_job_import (import.h): a finished job and its
 * sweep rows stored in one transaction, so a merge that fails half-way
 * (a cut shard, a full disk) leaves the store as it was, and a daemon
 * started on the file afterwards never sees a job that is done with
 * only some of its rows.
 */
#include <sqlite3.h>
#include <sys/time.h>
#include "import.h"

static double wall_now(void)
{
	struct timeval tv;
	gettimeofday(&tv, NULL);
	return tv.tv_sec + tv.tv_usec / 1e6;
}

/* The job row, done; any old row of the id goes (with its rows: ON
 * DELETE CASCADE). */
static int put_job(sqlite3 *h, const char *id, const char *kind,
		   const char *problem, const char *result)
{
	sqlite3_stmt *st = NULL;
	double t = wall_now();
	int rc = sqlite3_prepare_v2(h, "DELETE FROM jobs WHERE id = ?1", -1, &st, NULL);

	if (rc == SQLITE_OK) {
		sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
		rc = sqlite3_step(st);
	}
	sqlite3_finalize(st);
	if (rc != SQLITE_DONE)
		return rc;
	rc = sqlite3_prepare_v2(h, "INSERT INTO jobs (id, kind, problem, status, result,"
				" created_at, started_at, finished_at, updated_at)"
				" VALUES (?1, ?2, ?3, 'done', ?4, ?5, ?5, ?5, ?5)",
				-1, &st, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 2, kind, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 3, problem, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 4, result, -1, SQLITE_STATIC);
		sqlite3_bind_double(st, 5, t);
		rc = sqlite3_step(st);
	}
	sqlite3_finalize(st);
	return rc;
}

/* Rows 0, 1, ... from next; SQLITE_DONE, an SQLite error, or -1 when
 * next failed (e set by it). */
static int put_rows(sqlite3 *h, const char *id, db_import_next next, void *ud,
		    struct err *e)
{
	sqlite3_stmt *st = NULL;
	const char *line;
	int rc = sqlite3_prepare_v2(h, "INSERT INTO sweep_rows (job, idx, line)"
				    " VALUES (?1, ?2, ?3)", -1, &st, NULL);
	int more = 0;

	for (long idx = 0; rc == SQLITE_OK || rc == SQLITE_DONE; idx++) {
		if ((more = next(ud, &line, e)) <= 0)
			break;
		sqlite3_reset(st);
		sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
		sqlite3_bind_int64(st, 2, idx);
		sqlite3_bind_text(st, 3, line, -1, SQLITE_STATIC);
		rc = sqlite3_step(st);
	}
	sqlite3_finalize(st);
	if (more < 0)
		return -1;
	return rc == SQLITE_OK ? SQLITE_DONE : rc;
}

int db_job_import(struct db *d, const char *id, const char *kind,
		  const char *problem, const char *result, db_import_next next,
		  void *ud, struct err *e)
{
	sqlite3 *h = db_handle(d);
	int rc;

	if (db_writable(e) < 0)
		return -1;
	if (sqlite3_exec(h, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
		return db_write_check(d, sqlite3_errcode(h), e, "begin");
	rc = put_job(h, id, kind, problem, result);
	if (rc == SQLITE_DONE)
		rc = put_rows(h, id, next, ud, e);
	if (rc == SQLITE_DONE && sqlite3_exec(h, "COMMIT", NULL, NULL, NULL) == SQLITE_OK)
		return db_write_check(d, SQLITE_DONE, e, "import");
	if (rc != -1)
		db_write_check(d, sqlite3_errcode(h), e, "importing the job");
	sqlite3_exec(h, "ROLLBACK", NULL, NULL, NULL);
	return -1;
}
