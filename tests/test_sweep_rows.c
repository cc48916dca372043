/*
 * This file contains the tests of the sweep_rows store (db/db.h) and of
 * its migration: a database at schema version 2 (before sweep rows) with
 * a job in it is opened by this program, upgraded to version 3 in place
 * with the job kept, and the rows of a job are stored in batches, paged in
 * index order, cut back for a restart, and deleted with their job.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sqlite3.h>
#include "test.h"
#include "../db/db.h"
#include "test_sqlite.h"

static const char job_id[] =
	"00000000000000000000000000000000000000000000000000000000000000aa";

/* A version-2 file: the current schema without sweep_rows, as version 2
 * shipped it (simulations and jobs only), holding one job. */
static void make_v2(const char *path)
{
	struct err e;
	struct db *d = db_open(path, &e);
	char state[16];
	CHECK(d && db_job_submit(d, job_id, "sweep", "{}", state, &e) == 0,
	      "fresh database with a job: %s", e.msg);
	db_close(d);
	CHECK(exec(path, "DROP TABLE sweep_rows; DROP TABLE crash_tests; "
		   "DROP TABLE crash_test_channels; "
		   "ALTER TABLE simulations DROP COLUMN source; "
		   "PRAGMA user_version = 2;") == SQLITE_OK, "downgrade to version 2");
	CHECK(int_query(path, "SELECT count(*) FROM sqlite_master WHERE name = 'sweep_rows'") == 0,
	      "version 2 has no sweep_rows");
}

struct seen {
	long idx[16];
	char line[16][32];
	int n;
};

static int collect(void *ud, long idx, const char *line, size_t len)
{
	struct seen *s = ud;
	s->idx[s->n] = idx;
	snprintf(s->line[s->n], sizeof s->line[0], "%.*s", (int)len, line);
	return ++s->n == 16;
}

static void test_rows(struct db *d)
{
	struct err e;
	struct seen s = {.n = 0};
	char *b1[] = {"{\"index\":0}", "{\"index\":1}", "{\"index\":2}"};
	char *b2[] = {"{\"index\":3}", "{\"index\":4}"};
	long next = -1;

	CHECK(db_sweep_rows_next(d, job_id, &next, &e) == 0 && next == 0,
	      "no rows: next 0 (got %ld)", next);
	CHECK(db_sweep_rows_put(d, job_id, 0, 3, b1, &e) == 0, "batch 1: %s", e.msg);
	CHECK(db_sweep_rows_put(d, job_id, 3, 2, b2, &e) == 0, "batch 2: %s", e.msg);
	CHECK(db_sweep_rows_next(d, job_id, &next, &e) == 0 && next == 5,
	      "five rows: next 5 (got %ld)", next);
	int n = db_sweep_rows_page(d, job_id, 1, 3, collect, &s, &e);
	CHECK(n == 3 && s.idx[0] == 1 && s.idx[2] == 3 &&
	      strcmp(s.line[1], "{\"index\":2}") == 0,
	      "page from 1, limit 3: rows 1..3 in order (n %d)", n);
	CHECK(db_sweep_rows_cut(d, job_id, 2, &e) == 0 &&
	      db_sweep_rows_next(d, job_id, &next, &e) == 0 && next == 2,
	      "cut at 2: next 2 (got %ld)", next);
	/* a row of no job breaks the foreign key: the batch is refused whole */
	char *orphan[] = {"{}"};
	CHECK(db_sweep_rows_put(d, "ff", 0, 1, orphan, &e) < 0, "row of an unknown job refused");
}

int main(void)
{
	char path[] = "/tmp/test_sweep_rows_XXXXXX";
	int fd = mkstemp(path);
	struct err e;
	char wal[64], shm[64];

	close(fd);
	unlink(path);
	make_v2(path);
	struct db *d = db_open(path, &e);
	CHECK(d != NULL, "reopen upgrades: %s", d ? "" : e.msg);
	db_close(d);
	/* 3 the sweep rows, 4 the measured tests, 5 the simulations' source,
	 * 6 the tests' decoded channels (db/migrate.c) */
	CHECK(int_query(path, "PRAGMA user_version") == 6, "user_version 6 after the upgrade");
	CHECK(int_query(path, "SELECT count(*) FROM jobs") == 1, "the job survives the upgrade");
	d = db_open(path, &e);
	if (d) {
		test_rows(d);
		db_close(d);
	}
	CHECK(exec(path, "PRAGMA foreign_keys = ON; DELETE FROM jobs;") == SQLITE_OK &&
	      int_query(path, "SELECT count(*) FROM sweep_rows") == 0,
	      "a job's rows go with it");
	snprintf(wal, sizeof wal, "%s-wal", path);
	snprintf(shm, sizeof shm, "%s-shm", path);
	unlink(path);
	unlink(wal);
	unlink(shm);
	TEST_MAIN_END();
}
