/*
 * test_sqlite.h - raw SQL on a database file, for the test programs that
 * build or inspect a store behind db/'s back (old schema versions, rows
 * as stored).  Include after test.h.
 */
#ifndef CRASHPULSE_TEST_SQLITE_H
#define CRASHPULSE_TEST_SQLITE_H

#include <sqlite3.h>
#include <stdio.h>

/* Run sql on the file at path; the sqlite status, its message on stderr. */
static int exec(const char *path, const char *sql)
{
	sqlite3 *h;
	char *msg = NULL;
	int rc = sqlite3_open(path, &h);
	if (rc == SQLITE_OK)
		rc = sqlite3_exec(h, sql, NULL, NULL, &msg);
	if (msg)
		fprintf(stderr, "sqlite: %s\n", msg);
	sqlite3_free(msg);
	sqlite3_close(h);
	return rc;
}

/* The first column of the first row of sql as an int, -1 if none. */
static int int_query(const char *path, const char *sql)
{
	sqlite3 *h;
	sqlite3_stmt *st;
	int v = -1;
	sqlite3_open(path, &h);
	if (sqlite3_prepare_v2(h, sql, -1, &st, NULL) == SQLITE_OK &&
	    sqlite3_step(st) == SQLITE_ROW)
		v = sqlite3_column_int(st, 0);
	sqlite3_finalize(st);
	sqlite3_close(h);
	return v;
}

#endif
