/*
 * This file contains the tests of migration 5 (db/migrate.c): the source
 * of a stored simulation.  A version-4 file (the simulations table as it
 * shipped, without source) holding one result is opened by this program
 * and upgraded in place: the result is kept with no source (NULL: not
 * recorded), a result stored afterwards keeps the source it was stored
 * with, a second put of the same id does not change it (the first
 * request's source stays), and the list returns each.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sqlite3.h>
#include "test.h"
#include "../db/db.h"
#include "test_sqlite.h"

static const char old_id[] =
	"00000000000000000000000000000000000000000000000000000000000000a1";
static const char new_id[] =
	"00000000000000000000000000000000000000000000000000000000000000a2";

static int put(struct db *d, const char *id, const char *source)
{
	struct db_sim s;
	struct err e;
	int inserted = 0;

	memset(&s, 0, sizeof s);
	snprintf(s.id, sizeof s.id, "%s", id);
	s.model = "bl";
	s.speed_kmh = 50;
	s.scenario = "{}";
	s.metrics = "{}";
	s.result = "{}";
	s.version = "v";
	s.source = (char *)source;
	CHECK(db_sim_put(d, &s, &inserted, &e) == 0, "put %s: %s", source, e.msg);
	return inserted;
}

/* A version-4 file: the simulations table without source, one row. */
static void make_v4(const char *path)
{
	struct err e;
	struct db *d = db_open(path, &e);
	CHECK(d != NULL, "fresh database: %s", d ? "" : e.msg);
	db_close(d);
	CHECK(exec(path, "ALTER TABLE simulations DROP COLUMN source; "
		   "DROP TABLE crash_test_channels; PRAGMA user_version = 4;") == SQLITE_OK, "downgrade to version 4");
	CHECK(exec(path, "INSERT INTO simulations (id, model, speed_kmh, scenario, "
		   "metrics, result, model_version, created_at) VALUES ("
		   "'00000000000000000000000000000000000000000000000000000000000000a1', "
		   "'bl', 50, '{}', '{}', '{}', 'v', 1);") == SQLITE_OK,
	      "a result stored at version 4");
}

/* The source the list gives for id ("(null)" when NULL). */
static void listed(struct db *d, const char *id, char *out, size_t cap)
{
	struct db_sim *rows;
	int n;
	long total;
	struct err e;

	snprintf(out, cap, "(missing)");
	if (db_sim_list(d, NULL, -1, 10, 0, &rows, &n, &total, &e) < 0)
		return;
	for (int i = 0; i < n; i++)
		if (!strcmp(rows[i].id, id))
			snprintf(out, cap, "%s", rows[i].source ? rows[i].source : "(null)");
	db_sim_list_free(rows, n);
}

int main(void)
{
	char path[] = "/tmp/test_db_source_XXXXXX";
	int fd = mkstemp(path);
	char wal[64], shm[64], src[32];
	struct err e;

	close(fd);
	unlink(path);
	make_v4(path);
	struct db *d = db_open(path, &e);
	CHECK(d != NULL, "reopen upgrades: %s", d ? "" : e.msg);
	CHECK(int_query(path, "PRAGMA user_version") == 6, "user_version 6 after the upgrade");
	if (d) {
		listed(d, old_id, src, sizeof src);
		CHECK(!strcmp(src, "(null)"), "the old result is kept, source not recorded (%s)", src);
		CHECK(put(d, new_id, "optimizer") == 1, "a new result is stored");
		listed(d, new_id, src, sizeof src);
		CHECK(!strcmp(src, "optimizer"), "with its source (%s)", src);
		CHECK(put(d, new_id, "web") == 0, "the same id again stores nothing");
		listed(d, new_id, src, sizeof src);
		CHECK(!strcmp(src, "optimizer"), "and keeps the first source (%s)", src);
		db_close(d);
	}
	snprintf(wal, sizeof wal, "%s-wal", path);
	snprintf(shm, sizeof shm, "%s-shm", path);
	unlink(path);
	unlink(wal);
	unlink(shm);
	TEST_MAIN_END();
}
