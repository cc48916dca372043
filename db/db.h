/*
 * db.h - the SQLite store: simulations (the content-addressed cache of
 * results) and jobs (the queue of long computations and their results).
 *
 * One `struct db` is one connection with its prepared statements; it must
 * be used by one thread only.  db_thread() hands each thread its own
 * connection to the path set with db_global_init(), opened on first use
 * and closed by db_global_close().  Every write is one transaction, so a
 * crash never leaves half a row.  Functions return 0 / -1 with e set
 * (status 500 for SQLite failures, 404 for a missing row, 507 when the
 * disk is full, 503 when the store is read-only) unless noted.
 */
#ifndef CRASHPULSE_DB_H
#define CRASHPULSE_DB_H

#include <stddef.h>
#include "../common/err.h"

struct db;

/* Open path (created if missing) in WAL mode with busy_timeout and
 * foreign keys on, migrate the schema to the newest version.  NULL with e
 * set on failure. */
struct db *db_open(const char *path, struct err *e);
void db_close(struct db *d);

/* The per-thread connection to the global path; NULL with e set. */
int db_global_init(const char *path, struct err *e);
struct db *db_thread(struct err *e);
/* Close every connection db_thread opened (at shutdown, after the
 * threads that used them have stopped). */
void db_global_close(void);

/* Checkpoint the WAL from a thread of its own every interval_s seconds
 * instead of in whichever writer crosses the threshold; connections
 * opened afterwards do not checkpoint.  Stop it after the writers (it
 * ends with a TRUNCATE checkpoint). */
int db_checkpointer_start(double interval_s, struct err *e);
/* -1 with e set when the last checkpoint could not truncate the WAL. */
int db_checkpointer_stop(struct err *e);

/* Hold an exclusive lock on the database file for the life of the
 * process: a second daemon on the same file gets 409 ("in use"). */
int db_lock_exclusive(const char *path, struct err *e);
/* The store at path (created and migrated when missing) with the lock
 * above held: a writer that must be the only one (crashpulse merge --db).
 * NULL with e set (409 while a daemon holds the file). */
struct db *db_open_exclusive(const char *path, struct err *e);
/* 0 if the store takes writes now; -1 with e set (507 disk full, 503
 * read-only) otherwise.  After a failed write it tries one small write,
 * so it turns 0 again once space is back. */
int db_store_state(struct db *d, struct err *e);

/* 0 when the database answers a trivial query. */
int db_ping(struct db *d, struct err *e);
/* PRAGMA integrity_check; 0 when "ok". */
int db_integrity(struct db *d, struct err *e);

/* A stored simulation.  Strings are malloc'd and owned by the struct. */
struct db_sim {
	char id[65];
	char *model;
	double speed_kmh;
	char *scenario;     /* canonical scenario JSON */
	char *metrics;      /* metrics JSON */
	char *result;       /* the whole result JSON (SPEC 5) */
	char *pulse_csv;    /* NULL until first asked for */
	size_t result_len, pulse_len;
	char *version;
	double created_at;  /* unix seconds */
	char *source;       /* who asked for it first ("api", "optimizer",
			     * ...); NULL: not recorded (stored before
			     * schema 5) */
};
void db_sim_release(struct db_sim *s);

/* Insert unless the id exists (then nothing changes, the source too: a
 * row keeps the source of its first request).  *inserted is 1 if this
 * call stored the row. */
int db_sim_put(struct db *d, const struct db_sim *s, int *inserted,
	       struct err *e);
/* Look up by id.  want: DB_SIM_RESULT for the result text only (the
 * fast path), DB_SIM_ALL for every column.  1 found, 0 not found, -1. */
enum { DB_SIM_RESULT = 1, DB_SIM_ALL = 2 };
int db_sim_get(struct db *d, const char *id, int want, struct db_sim *s,
	       struct err *e);
/* Store the pulse CSV of an existing row. */
int db_sim_set_pulse(struct db *d, const char *id, const char *csv,
		     size_t len, struct err *e);
/* Rows newest first, filtered by model (NULL: any) and speed (speed < 0:
 * any); *total is the filtered count.  *out is an array of *n rows
 * (result and pulse not loaded), free with db_sim_list_free. */
int db_sim_list(struct db *d, const char *model, double speed_kmh,
		long limit, long offset, struct db_sim **out, int *n,
		long *total, struct err *e);
void db_sim_list_free(struct db_sim *rows, int n);
long db_sim_count(struct db *d);

/* Jobs.  A job's status is a job_status; the table stores its name
 * (db_job_statuses[status]), and struct db_job carries both. */
enum job_status { JOB_QUEUED, JOB_RUNNING, JOB_DONE, JOB_FAILED, JOB_CANCELLED,
		  JOB_N_STATUS };
/* The status of a name, or -1. */
int job_status_parse(const char *name);
struct db_job {
	char id[65];
	char kind[32];
	char status[16];          /* its name */
	enum job_status state;
	char *problem;      /* canonical problem JSON */
	char *progress;     /* JSON or NULL */
	char *checkpoint;   /* JSON or NULL */
	char *result;       /* JSON or NULL */
	char *error;        /* problem+json text or NULL */
	int cancel;
	double created_at, started_at, finished_at, updated_at;
};
void db_job_release(struct db_job *j);

/* Insert a queued job, or re-queue a failed/cancelled one with the same
 * id.  *state is set to the status the row has afterwards. */
int db_job_submit(struct db *d, const char *id, const char *kind,
		  const char *problem, char state[16], struct err *e);
/* want_heavy: load problem, checkpoint and result too.  1 / 0 / -1. */
int db_job_get(struct db *d, const char *id, int want_heavy,
	       struct db_job *j, struct err *e);
int db_job_list(struct db *d, const char *status, long limit, long offset,
		struct db_job **out, int *n, long *total, struct err *e);
void db_job_list_free(struct db_job *rows, int n);
/* Ask a job to stop: a queued job becomes cancelled at once, a running
 * one gets its cancel flag.  1 changed, 0 no such job or already
 * finished, -1. */
int db_job_cancel(struct db *d, const char *id, struct err *e);
/* Take the oldest queued job and mark it running.  1 claimed (j filled,
 * heavy fields loaded), 0 none, -1. */
int db_job_claim(struct db *d, struct db_job *j, struct err *e);
/* Jobs left running by a previous process go back to the queue with
 * their checkpoint; returns how many, or -1. */
int db_job_requeue_running(struct db *d, struct err *e);
int db_job_progress(struct db *d, const char *id, const char *progress,
		    const char *checkpoint, struct err *e);
/* 1 if the job's cancel flag is set, 0 if not, -1. */
int db_job_cancel_requested(struct db *d, const char *id, struct err *e);
/* Final state: status "done" with result, or "failed"/"cancelled" with
 * error (either may be NULL). */
int db_job_finish(struct db *d, const char *id, enum job_status status,
		  const char *result, const char *error, struct err *e);
/* Counts by status for /metrics, in the order of db_job_statuses. */
extern const char *const db_job_statuses[JOB_N_STATUS];
int db_job_counts(struct db *d, long counts[JOB_N_STATUS], struct err *e);

/* Measured tests (db/tests_db.c): content-addressed like simulations. */
struct db_test {
	char id[65];
	char *name;
	char *format;       /* "csv" | "isomme" */
	char *analysis;     /* the analysis JSON (header, channels, figures) */
	char *data;         /* the upload as received */
	size_t data_len;
	double created_at;
};
void db_test_release(struct db_test *t);
/* Insert unless the id exists; *inserted 1 if this call stored it. */
int db_test_put(struct db *d, const struct db_test *t, int *inserted, struct err *e);
/* want_data: load the upload too.  1 found, 0 not, -1. */
int db_test_get(struct db *d, const char *id, int want_data, struct db_test *t,
		struct err *e);
/* Newest first, without the uploads; *total all rows. */
int db_test_list(struct db *d, long limit, long offset, struct db_test **out, int *n,
		 long *total, struct err *e);
void db_test_list_free(struct db_test *rows, int n);

/* One decoded channel of a stored test (crash_test_channels). */
struct db_test_channel {
	char code[17];
	char raw_unit[32];
	double scale, dt_s, t0_s;
	int n;
	double *values;     /* n, SI; malloc'd by db_test_channel_get */
};
/* Store the n channels of test id in one transaction (rows there kept). */
int db_test_channels_put(struct db *d, const char *id, const struct db_test_channel *ch,
			 int n, struct err *e);
/* Channel code of test id: 1 found (ch filled, ch->values the caller's
 * to free), 0 not, -1.  *any (if not NULL): 1 when the test has channel
 * rows at all (0: stored before they were kept). */
int db_test_channel_get(struct db *d, const char *id, const char *code,
			struct db_test_channel *ch, int *any, struct err *e);

/* For the store's other files (db/tests_db.c): the connection, the end
 * of a write (status mapped as for every write), the writability check. */
struct sqlite3;
struct sqlite3 *db_handle(struct db *d);
int db_write_check(struct db *d, int rc, struct err *e, const char *what);
int db_writable(struct err *e);

/* Sweep rows (the table sweep_rows): the JSON line of each run of a sweep
 * job, stored while the job runs so neither the job nor a reader ever
 * holds the whole result.  A job's rows are kept as the prefix 0..n-1
 * of its grid. */
/* Store lines[0..n-1] as rows first..first+n-1 of job, in one
 * transaction (a row already there is replaced).  Lines are borrowed. */
int db_sweep_rows_put(struct db *d, const char *job, long first, int n,
		      char *const *lines, struct err *e);
/* *next = one past the highest stored index of job (0: none). */
int db_sweep_rows_next(struct db *d, const char *job, long *next, struct err *e);
/* Call fn for up to limit rows of job with idx >= from, in index order;
 * fn returns non-zero to stop.  line is valid during the call only.
 * Returns the number of rows visited, or -1.  The statement is finished
 * before returning: no read transaction stays open between pages. */
int db_sweep_rows_page(struct db *d, const char *job, long from, long limit,
		       int (*fn)(void *ud, long idx, const char *line, size_t len),
		       void *ud, struct err *e);
/* Drop the rows of job with idx >= from (a sweep started afresh). */
int db_sweep_rows_cut(struct db *d, const char *job, long from, struct err *e);

/* Internal: schema migrations (db/migrate.c). */
struct sqlite3;
int db_migrate(struct sqlite3 *h, struct err *e);

#endif
