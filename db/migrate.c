/*
 * This file contains the schema migrations of the store.  The schema
 * version is PRAGMA user_version; migration i brings version i to i + 1
 * and runs in one transaction with the version bump, so a crash leaves
 * either the old or the new schema.  Append new migrations at the end;
 * never edit one that has shipped.
 */
#include <stdio.h>
#include <sqlite3.h>
#include "db.h"

static const char *const migrations[] = {
	/* 0 -> 1: simulations (the cache) and jobs (the queue). */
	"CREATE TABLE simulations ("
	" id TEXT PRIMARY KEY,"            /* hex SHA-256 of the scenario */
	" model TEXT NOT NULL,"
	" speed_kmh REAL NOT NULL,"
	" scenario TEXT NOT NULL,"         /* canonical scenario JSON */
	" metrics TEXT NOT NULL,"
	" result TEXT NOT NULL,"           /* the whole result, served as is */
	" pulse_csv BLOB,"                 /* filled on first pulse.csv */
	" model_version TEXT NOT NULL,"
	" created_at REAL NOT NULL"
	") WITHOUT ROWID;"
	"CREATE INDEX simulations_created ON simulations(created_at DESC, id);"
	"CREATE INDEX simulations_model ON simulations(model, speed_kmh,"
	" created_at DESC);"
	"CREATE TABLE jobs ("
	" id TEXT PRIMARY KEY,"
	" kind TEXT NOT NULL,"
	" problem TEXT NOT NULL,"
	" status TEXT NOT NULL CHECK (status IN"
	"  ('queued','running','done','failed','cancelled')),"
	" progress TEXT,"
	" checkpoint TEXT,"
	" result TEXT,"
	" error TEXT,"
	" cancel INTEGER NOT NULL DEFAULT 0,"
	" created_at REAL NOT NULL,"
	" started_at REAL,"
	" finished_at REAL,"
	" updated_at REAL NOT NULL"
	");"
	"CREATE INDEX jobs_status ON jobs(status, created_at);"
	"CREATE INDEX jobs_created ON jobs(created_at DESC);",

	/* 1 -> 2: simulations as a rowid table.  Results are kilobytes, too
	 * large for WITHOUT ROWID; appending at the end of the rowid order
	 * also gives "newest first" without an index on the time. */
	"CREATE TABLE simulations_v2 ("
	" seq INTEGER PRIMARY KEY,"        /* insertion order */
	" id TEXT NOT NULL UNIQUE,"
	" model TEXT NOT NULL,"
	" speed_kmh REAL NOT NULL,"
	" scenario TEXT NOT NULL,"
	" metrics TEXT NOT NULL,"
	" result TEXT NOT NULL,"
	" pulse_csv BLOB,"
	" model_version TEXT NOT NULL,"
	" created_at REAL NOT NULL"
	");"
	"INSERT INTO simulations_v2 (id, model, speed_kmh, scenario, metrics,"
	" result, pulse_csv, model_version, created_at)"
	" SELECT id, model, speed_kmh, scenario, metrics, result, pulse_csv,"
	" model_version, created_at FROM simulations ORDER BY created_at, id;"
	"DROP TABLE simulations;"
	"ALTER TABLE simulations_v2 RENAME TO simulations;"
	"CREATE INDEX simulations_model ON simulations(model, speed_kmh);",

	/* 2 -> 3: the rows of a sweep job, stored as they are computed
	 * instead of as one array in jobs.result (a 200k-point sweep made
	 * that row 200 MB).  A job's rows are the prefix 0..n-1 of its grid;
	 * the line is the run's JSON line as `crashpulse sweep` prints it. */
	"CREATE TABLE sweep_rows ("
	" job TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,"
	" idx INTEGER NOT NULL,"           /* grid index of the point */
	" line TEXT NOT NULL,"             /* compact JSON, no newline */
	" PRIMARY KEY (job, idx)"
	") WITHOUT ROWID;",

	/* 3 -> 4: measured crash tests (POST /api/v1/tests), content-
	 * addressed: the id is the SHA-256 of the upload. */
	"CREATE TABLE crash_tests ("
	" seq INTEGER PRIMARY KEY,"        /* insertion order */
	" id TEXT NOT NULL UNIQUE,"
	" name TEXT NOT NULL,"
	" format TEXT NOT NULL,"           /* csv | isomme */
	" analysis TEXT NOT NULL,"         /* header, channels, figures (JSON) */
	" data BLOB NOT NULL,"             /* the upload as received */
	" created_at REAL NOT NULL"
	");",

	/* 4 -> 5: where a stored simulation came from (api, web, optimizer,
	 * ...; api/simulations.c names them).  Rows stored before are NULL:
	 * their source was not recorded. */
	"ALTER TABLE simulations ADD COLUMN source TEXT;",

	/* 5 -> 6: the channels of a stored test, decoded once when it is
	 * uploaded, so a channel is read back from its row, never by
	 * unpacking and parsing the upload again.  Tests stored before have
	 * none (they are read from the upload). */
	"CREATE TABLE crash_test_channels ("
	" test TEXT NOT NULL,"             /* crash_tests.id */
	" code TEXT NOT NULL,"
	" raw_unit TEXT NOT NULL,"
	" scale REAL NOT NULL,"            /* SI value = scale * raw sample */
	" dt_s REAL NOT NULL,"
	" t0_s REAL NOT NULL,"
	" n INTEGER NOT NULL,"
	" samples BLOB NOT NULL,"          /* n doubles (SI), little-endian */
	" PRIMARY KEY (test, code)"
	") WITHOUT ROWID;",
};

#define N_MIGRATIONS ((int)(sizeof(migrations) / sizeof(migrations[0])))

static int user_version(sqlite3 *h, int *v, struct err *e)
{
	sqlite3_stmt *st = NULL;
	int rc = sqlite3_prepare_v2(h, "PRAGMA user_version", -1, &st, NULL);
	if (rc != SQLITE_OK || sqlite3_step(st) != SQLITE_ROW) {
		sqlite3_finalize(st);
		return err_set(e, ERR_INTERNAL, "db: reading user_version: %s",
			       sqlite3_errmsg(h));
	}
	*v = sqlite3_column_int(st, 0);
	sqlite3_finalize(st);
	return 0;
}

int db_migrate(struct sqlite3 *h, struct err *e)
{
	int v;
	char *msg = NULL;

	if (user_version(h, &v, e) < 0)
		return -1;
	if (v > N_MIGRATIONS)
		return err_set(e, ERR_INTERNAL, "db: schema version %d is newer than this "
			       "program (%d)", v, N_MIGRATIONS);
	for (; v < N_MIGRATIONS; v++) {
		char bump[64];
		/* IMMEDIATE: two processes opening a fresh file at once must
		 * not both run the same migration. */
		if (sqlite3_exec(h, "BEGIN IMMEDIATE", NULL, NULL, &msg) != SQLITE_OK)
			goto fail;
		int now;
		if (user_version(h, &now, e) < 0) {
			sqlite3_exec(h, "ROLLBACK", NULL, NULL, NULL);
			return -1;
		}
		if (now != v) {         /* someone else migrated meanwhile */
			sqlite3_exec(h, "COMMIT", NULL, NULL, NULL);
			v = now - 1;
			continue;
		}
		snprintf(bump, sizeof bump, "PRAGMA user_version = %d", v + 1);
		if (sqlite3_exec(h, migrations[v], NULL, NULL, &msg) != SQLITE_OK ||
		    sqlite3_exec(h, bump, NULL, NULL, &msg) != SQLITE_OK ||
		    sqlite3_exec(h, "COMMIT", NULL, NULL, &msg) != SQLITE_OK) {
			sqlite3_exec(h, "ROLLBACK", NULL, NULL, NULL);
			goto fail;
		}
	}
	return 0;
fail:
	err_set(e, ERR_INTERNAL, "db: migration %d: %s", v + 1, msg ? msg : sqlite3_errmsg(h));
	sqlite3_free(msg);
	return -1;
}
