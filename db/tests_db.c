/*
 * This file contains the rows of measured tests (db.h, struct db_test).
 * The routes are rare next to simulations, so statements are prepared
 * per call rather than kept.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>
#include <sqlite3.h>
#include "db.h"

void db_test_release(struct db_test *t)
{
	free(t->name);
	free(t->format);
	free(t->analysis);
	free(t->data);
	memset(t, 0, sizeof(*t));
}

static char *col(sqlite3_stmt *st, int i, size_t *len)
{
	const void *p = sqlite3_column_blob(st, i);
	size_t n = (size_t)sqlite3_column_bytes(st, i);
	char *s = xmalloc(n + 1);
	if (n)
		memcpy(s, p, n);
	s[n] = 0;
	if (len)
		*len = n;
	return s;
}

int db_test_put(struct db *d, const struct db_test *t, int *inserted, struct err *e)
{
	sqlite3 *h = db_handle(d);
	sqlite3_stmt *st = NULL;
	struct timeval tv;
	int rc;

	if (db_writable(e) < 0)
		return -1;
	gettimeofday(&tv, NULL);
	rc = sqlite3_prepare_v2(h, "INSERT OR IGNORE INTO crash_tests (id, name, format,"
				" analysis, data, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
				-1, &st, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_text(st, 1, t->id, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 2, t->name, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 3, t->format, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 4, t->analysis, -1, SQLITE_STATIC);
		sqlite3_bind_blob(st, 5, t->data, (int)t->data_len, SQLITE_STATIC);
		sqlite3_bind_double(st, 6, tv.tv_sec + tv.tv_usec / 1e6);
		rc = sqlite3_step(st);
	}
	if (inserted)
		*inserted = rc == SQLITE_DONE && sqlite3_changes(h) == 1;
	sqlite3_finalize(st);
	return db_write_check(d, rc, e, "storing a test");
}

static void row(sqlite3_stmt *st, struct db_test *t, int want_data)
{
	snprintf(t->id, sizeof t->id, "%s", (const char *)sqlite3_column_text(st, 0));
	t->name = col(st, 1, NULL);
	t->format = col(st, 2, NULL);
	t->analysis = col(st, 3, NULL);
	t->created_at = sqlite3_column_double(st, 4);
	if (want_data)
		t->data = col(st, 5, &t->data_len);
}

int db_test_get(struct db *d, const char *id, int want_data, struct db_test *t,
		struct err *e)
{
	sqlite3_stmt *st = NULL;
	int rc, found = 0;

	memset(t, 0, sizeof(*t));
	rc = sqlite3_prepare_v2(db_handle(d), want_data ?
		"SELECT id, name, format, analysis, created_at, data FROM crash_tests WHERE id = ?1" :
		"SELECT id, name, format, analysis, created_at FROM crash_tests WHERE id = ?1",
		-1, &st, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
		rc = sqlite3_step(st);
		if (rc == SQLITE_ROW) {
			row(st, t, want_data);
			found = 1;
			rc = SQLITE_DONE;
		}
	}
	sqlite3_finalize(st);
	if (rc != SQLITE_DONE)
		return err_set(e, ERR_INTERNAL, "db: reading a test: %s", sqlite3_errmsg(db_handle(d)));
	return found;
}

int db_test_list(struct db *d, long limit, long offset, struct db_test **out, int *n,
		 long *total, struct err *e)
{
	sqlite3 *h = db_handle(d);
	sqlite3_stmt *st = NULL;
	int rc, cap = 0;

	*out = NULL;
	*n = 0;
	*total = 0;
	if (sqlite3_prepare_v2(h, "SELECT count(*) FROM crash_tests", -1, &st, NULL) == SQLITE_OK &&
	    sqlite3_step(st) == SQLITE_ROW)
		*total = sqlite3_column_int64(st, 0);
	sqlite3_finalize(st);
	rc = sqlite3_prepare_v2(h, "SELECT id, name, format, analysis, created_at FROM crash_tests"
				" ORDER BY seq DESC LIMIT ?1 OFFSET ?2", -1, &st, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_int64(st, 1, limit);
		sqlite3_bind_int64(st, 2, offset);
		while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
			if (*n == cap) {
				cap = cap ? 2 * cap : 16;
				*out = xrealloc(*out, sizeof(**out) * (size_t)cap);
			}
			memset(&(*out)[*n], 0, sizeof(**out));
			row(st, &(*out)[(*n)++], 0);
		}
	}
	sqlite3_finalize(st);
	if (rc != SQLITE_DONE) {
		db_test_list_free(*out, *n);
		*out = NULL;
		*n = 0;
		return err_set(e, ERR_INTERNAL, "db: listing tests: %s", sqlite3_errmsg(h));
	}
	return 0;
}

void db_test_list_free(struct db_test *rows, int n)
{
	for (int i = 0; i < n; i++)
		db_test_release(&rows[i]);
	free(rows);
}

/* Samples as little-endian doubles, whatever the host's order. */
static void put_le(unsigned char *p, double v)
{
	uint64_t u;
	memcpy(&u, &v, sizeof u);
	for (int i = 0; i < 8; i++)
		p[i] = (unsigned char)(u >> (8 * i));
}

static double get_le(const unsigned char *p)
{
	uint64_t u = 0;
	double v;
	for (int i = 0; i < 8; i++)
		u |= (uint64_t)p[i] << (8 * i);
	memcpy(&v, &u, sizeof v);
	return v;
}

int db_test_channels_put(struct db *d, const char *id, const struct db_test_channel *ch,
			 int n, struct err *e)
{
	sqlite3 *h = db_handle(d);
	sqlite3_stmt *st = NULL;
	int rc;

	if (db_writable(e) < 0)
		return -1;
	rc = sqlite3_exec(h, "BEGIN IMMEDIATE", NULL, NULL, NULL);
	if (rc != SQLITE_OK)
		return db_write_check(d, rc, e, "storing a test's channels");
	rc = sqlite3_prepare_v2(h, "INSERT OR IGNORE INTO crash_test_channels (test, code, "
				"raw_unit, scale, dt_s, t0_s, n, samples) VALUES (?1, ?2, ?3, ?4, "
				"?5, ?6, ?7, ?8)", -1, &st, NULL);
	for (int i = 0; i < n && rc == SQLITE_OK; i++) {
		size_t bytes = 8 * (size_t)ch[i].n;
		unsigned char *b = xmalloc(bytes ? bytes : 1);
		for (int k = 0; k < ch[i].n; k++)
			put_le(b + 8 * (size_t)k, ch[i].values[k]);
		sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 2, ch[i].code, -1, SQLITE_STATIC);
		sqlite3_bind_text(st, 3, ch[i].raw_unit, -1, SQLITE_STATIC);
		sqlite3_bind_double(st, 4, ch[i].scale);
		sqlite3_bind_double(st, 5, ch[i].dt_s);
		sqlite3_bind_double(st, 6, ch[i].t0_s);
		sqlite3_bind_int(st, 7, ch[i].n);
		sqlite3_bind_blob64(st, 8, b, bytes, SQLITE_STATIC);
		rc = sqlite3_step(st);
		rc = rc == SQLITE_DONE ? SQLITE_OK : rc;
		sqlite3_reset(st);
		free(b);
	}
	sqlite3_finalize(st);
	if (rc == SQLITE_OK)
		rc = sqlite3_exec(h, "COMMIT", NULL, NULL, NULL);
	if (rc != SQLITE_OK) {
		db_write_check(d, rc, e, "storing a test's channels");
		sqlite3_exec(h, "ROLLBACK", NULL, NULL, NULL);
		return -1;
	}
	return db_write_check(d, SQLITE_DONE, e, "storing a test's channels");
}

int db_test_channel_get(struct db *d, const char *id, const char *code,
			struct db_test_channel *ch, int *any, struct err *e)
{
	sqlite3 *h = db_handle(d);
	sqlite3_stmt *st = NULL;
	int rc, found = 0;

	memset(ch, 0, sizeof(*ch));
	if (any)
		*any = 0;
	rc = sqlite3_prepare_v2(h, "SELECT raw_unit, scale, dt_s, t0_s, n, samples FROM "
				"crash_test_channels WHERE test = ?1 AND code = ?2", -1, &st, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
		sqlite3_bind_text(st, 2, code, -1, SQLITE_TRANSIENT);
		rc = sqlite3_step(st);
		if (rc == SQLITE_ROW) {
			const unsigned char *b = sqlite3_column_blob(st, 5);
			size_t bytes = (size_t)sqlite3_column_bytes(st, 5);
			int n = sqlite3_column_int(st, 4);
			if (n < 0 || bytes != 8 * (size_t)n) {
				sqlite3_finalize(st);
				return err_set(e, ERR_INTERNAL, "db: the stored channel '%s' of test '%s' is "
					       "damaged", code, id);
			}
			snprintf(ch->code, sizeof ch->code, "%s", code);
			snprintf(ch->raw_unit, sizeof ch->raw_unit, "%s",
				 (const char *)sqlite3_column_text(st, 0));
			ch->scale = sqlite3_column_double(st, 1);
			ch->dt_s = sqlite3_column_double(st, 2);
			ch->t0_s = sqlite3_column_double(st, 3);
			ch->n = n;
			ch->values = xmalloc(sizeof(double) * (size_t)(n ? n : 1));
			for (int k = 0; k < n; k++)
				ch->values[k] = get_le(b + 8 * (size_t)k);
			found = 1;
			rc = SQLITE_DONE;
		}
	}
	sqlite3_finalize(st);
	if (rc == SQLITE_DONE && !found && any) {
		rc = sqlite3_prepare_v2(h, "SELECT 1 FROM crash_test_channels WHERE test = ?1 "
					"LIMIT 1", -1, &st, NULL);
		if (rc == SQLITE_OK) {
			sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
			rc = sqlite3_step(st);
			*any = rc == SQLITE_ROW;
			rc = rc == SQLITE_ROW ? SQLITE_DONE : rc;
		}
		sqlite3_finalize(st);
	}
	if (rc != SQLITE_DONE) {
		free(ch->values);
		ch->values = NULL;
		return err_set(e, ERR_INTERNAL, "db: reading a test's channel: %s", sqlite3_errmsg(h));
	}
	return found;
}
