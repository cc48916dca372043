/*
 * This file contains the connection handling and the queries of the
 * store (db.h).  Each connection keeps its statements prepared; a thread
 * gets its own connection from db_thread() so no statement is ever shared
 * between threads.  WAL lets readers run beside the one writer;
 * synchronous=NORMAL is durable against a process crash (kill -9): a
 * commit is in the WAL file once sqlite3_step returns.
 */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/time.h>
#include <unistd.h>
#include <time.h>
#include <sqlite3.h>
#include "db.h"

enum {
	ST_SIM_RESULT, ST_SIM_ALL, ST_SIM_PUT, ST_SIM_PULSE, ST_SIM_LIST,
	ST_SIM_COUNT, ST_JOB_INSERT, ST_JOB_REQUEUE, ST_JOB_GET, ST_JOB_LIST,
	ST_JOB_COUNT, ST_JOB_CANCEL_Q, ST_JOB_CANCEL_R, ST_JOB_CLAIM,
	ST_JOB_PROGRESS, ST_JOB_CANCELQ, ST_JOB_FINISH, ST_JOB_COUNTS,
	ST_PING, ST_ROWS_PUT, ST_ROWS_NEXT, ST_ROWS_PAGE, ST_ROWS_CUT, ST_N
};

static const char *const sql[ST_N] = {
	[ST_SIM_RESULT] = "SELECT result FROM simulations WHERE id = ?1",
	[ST_SIM_ALL] = "SELECT id, model, speed_kmh, scenario, metrics, result,"
		" pulse_csv, model_version, created_at FROM simulations"
		" WHERE id = ?1",
	[ST_SIM_PUT] = "INSERT OR IGNORE INTO simulations (id, model,"
		" speed_kmh, scenario, metrics, result, pulse_csv,"
		" model_version, created_at, source)"
		" VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10)",
	[ST_SIM_PULSE] = "UPDATE simulations SET pulse_csv = ?2 WHERE id = ?1",
	[ST_SIM_LIST] = "SELECT id, model, speed_kmh, scenario, metrics,"
		" model_version, created_at, source FROM simulations"
		" WHERE (?1 IS NULL OR model = ?1) AND (?2 IS NULL OR speed_kmh = ?2)"
		" ORDER BY seq DESC LIMIT ?3 OFFSET ?4",
	[ST_SIM_COUNT] = "SELECT count(*) FROM simulations"
		" WHERE (?1 IS NULL OR model = ?1) AND (?2 IS NULL OR speed_kmh = ?2)",
	[ST_JOB_INSERT] = "INSERT OR IGNORE INTO jobs (id, kind, problem, status,"
		" created_at, updated_at) VALUES (?1, ?2, ?3, 'queued', ?4, ?4)",
	[ST_JOB_REQUEUE] = "UPDATE jobs SET status = 'queued', cancel = 0,"
		" error = NULL, result = NULL, progress = NULL, started_at = NULL,"
		" finished_at = NULL, updated_at = ?2"
		" WHERE id = ?1 AND status IN ('failed', 'cancelled')",
	[ST_JOB_GET] = "SELECT id, kind, status, progress, error, cancel,"
		" created_at, started_at, finished_at, updated_at,"
		" problem, checkpoint, result FROM jobs WHERE id = ?1",
	[ST_JOB_LIST] = "SELECT id, kind, status, progress, error, cancel,"
		" created_at, started_at, finished_at, updated_at FROM jobs"
		" WHERE (?1 IS NULL OR status = ?1)"
		" ORDER BY created_at DESC, id LIMIT ?2 OFFSET ?3",
	[ST_JOB_COUNT] = "SELECT count(*) FROM jobs WHERE (?1 IS NULL OR status = ?1)",
	[ST_JOB_CANCEL_Q] = "UPDATE jobs SET status = 'cancelled', cancel = 1,"
		" finished_at = ?2, updated_at = ?2 WHERE id = ?1 AND status = 'queued'",
	[ST_JOB_CANCEL_R] = "UPDATE jobs SET cancel = 1, updated_at = ?2"
		" WHERE id = ?1 AND status = 'running'",
	[ST_JOB_CLAIM] = "UPDATE jobs SET status = 'running', started_at = ?1,"
		" updated_at = ?1 WHERE id = (SELECT id FROM jobs"
		" WHERE status = 'queued' ORDER BY created_at, id LIMIT 1)"
		" RETURNING id",
	[ST_JOB_PROGRESS] = "UPDATE jobs SET progress = coalesce(?2, progress),"
		" checkpoint = coalesce(?3, checkpoint), updated_at = ?4"
		" WHERE id = ?1",
	[ST_JOB_CANCELQ] = "SELECT cancel FROM jobs WHERE id = ?1",
	[ST_JOB_FINISH] = "UPDATE jobs SET status = ?2, result = ?3, error = ?4,"
		" finished_at = ?5, updated_at = ?5 WHERE id = ?1",
	[ST_JOB_COUNTS] = "SELECT status, count(*) FROM jobs GROUP BY status",
	[ST_PING] = "SELECT 1",
	[ST_ROWS_PUT] = "INSERT OR REPLACE INTO sweep_rows (job, idx, line)"
		" VALUES (?1, ?2, ?3)",
	[ST_ROWS_NEXT] = "SELECT coalesce(max(idx) + 1, 0) FROM sweep_rows"
		" WHERE job = ?1",
	[ST_ROWS_PAGE] = "SELECT idx, line FROM sweep_rows WHERE job = ?1"
		" AND idx >= ?2 ORDER BY idx LIMIT ?3",
	[ST_ROWS_CUT] = "DELETE FROM sweep_rows WHERE job = ?1 AND idx >= ?2",
};

struct db {
	sqlite3 *h;
	int store;               /* a connection to the store's own file */
	sqlite3_int64 changes;   /* sqlite3_total_changes64 after its last write */
	sqlite3_stmt *st[ST_N];
	struct db *next;         /* in the list of db_thread connections */
};

const char *const db_job_statuses[JOB_N_STATUS] = {
	"queued", "running", "done", "failed", "cancelled",
};

static double now_s(void)
{
	struct timeval tv;
	gettimeofday(&tv, NULL);
	return tv.tv_sec + tv.tv_usec / 1e6;
}

/* The state of the store for writes: 0 writable, else the last fault,
 * (generation << 16) | the status its write failed with (507 disk full,
 * 503 read-only).  Reads are not affected.  Only a write to the store's
 * own file that changed rows, begun after the fault and succeeded, clears
 * it (or the write probe of db_store_state): a write to another file, one
 * that changed nothing (an INSERT OR IGNORE of a row already there, an
 * empty transaction), or one begun before a newer fault leaves it set. */
static unsigned long long g_write_fault, g_fault_gen;
/* g_write_fault when this thread's current write began (writable()) */
static _Thread_local unsigned long long t_fault_seen;

static void set_fault(int status)
{
	unsigned long long gen = __atomic_add_fetch(&g_fault_gen, 1, __ATOMIC_SEQ_CST);
	__atomic_store_n(&g_write_fault, gen << 16 | (unsigned)status, __ATOMIC_SEQ_CST);
}

/* The fault seen at a write's start goes, unless a newer one came. */
static void clear_fault(unsigned long long seen)
{
	if (seen)
		__atomic_compare_exchange_n(&g_write_fault, &seen, 0, 0,
					    __ATOMIC_SEQ_CST, __ATOMIC_SEQ_CST);
}

/* The rows d changed since its last write ended (and the mark moved). */
static int changed(struct db *d)
{
	sqlite3_int64 n = sqlite3_total_changes64(d->h);
	int c = n != d->changes;
	d->changes = n;
	return c;
}

static int fail(struct db *d, struct err *e, const char *what)
{
	int rc = sqlite3_errcode(d->h);

	changed(d);
	if (rc == SQLITE_FULL) {
		set_fault(ERR_STORAGE_FULL);
		return err_set(e, ERR_STORAGE_FULL, "db: %s: the disk is full (reads still work; "
			       "writes resume once space is freed)", what);
	}
	if (rc == SQLITE_READONLY || rc == SQLITE_PERM || rc == SQLITE_CANTOPEN) {
		set_fault(ERR_UNAVAILABLE);
		return err_set(e, ERR_UNAVAILABLE, "db: %s: the store is read-only: %s", what,
			       sqlite3_errmsg(d->h));
	}
	return err_set(e, ERR_INTERNAL, "db: %s: %s", what, sqlite3_errmsg(d->h));
}

static char *g_path;

/* Before a write: a store whose file (or folder) is not writable
 * answers 503 on every write, whichever connection would take it (an
 * older connection may still hold a writable descriptor). */
static int writable(struct err *e)
{
	t_fault_seen = __atomic_load_n(&g_write_fault, __ATOMIC_SEQ_CST);
	if (g_path && access(g_path, W_OK) != 0) {
		set_fault(ERR_UNAVAILABLE);
		return err_set(e, ERR_UNAVAILABLE, "db: the store '%s' is read-only", g_path);
	}
	return 0;
}

/* The end of a write that succeeded on d. */
static void wrote(struct db *d)
{
	if (changed(d) && d->store)
		clear_fault(t_fault_seen);
}

/* The end of a one-statement write. */
static int write_done(struct db *d, int rc, struct err *e, const char *what)
{
	if (rc != SQLITE_DONE)
		return fail(d, e, what);
	wrote(d);
	return 0;
}

static int g_manual_ckpt;

struct db *db_open(const char *path, struct err *e)
{
	struct db *d = xcalloc(1, sizeof *d);
	char *msg = NULL;

	if (sqlite3_open_v2(path, &d->h, SQLITE_OPEN_READWRITE |
			    SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, NULL) != SQLITE_OK) {
		err_set(e, ERR_INTERNAL, "db: opening '%s': %s", path,
			d->h ? sqlite3_errmsg(d->h) : "out of memory");
		goto bad;
	}
	sqlite3_busy_timeout(d->h, 5000);
	if (sqlite3_exec(d->h, "PRAGMA journal_mode = WAL;"
			 "PRAGMA synchronous = NORMAL;"
			 "PRAGMA foreign_keys = ON;"
			 /* Readers never stop under load, so the WAL may not be
			  * reset for a while: cap what stays on disk after each
			  * checkpoint. */
			 "PRAGMA journal_size_limit = 67108864;",
			 NULL, NULL, &msg) != SQLITE_OK) {
		if (access(path, W_OK) != 0)
			err_set(e, ERR_UNAVAILABLE, "db: '%s' is read-only (the daemon writes it and its "
				"-wal and -shm files beside it)", path);
		else
			err_set(e, ERR_INTERNAL, "db: '%s': %s", path, msg ? msg : "pragma failed");
		sqlite3_free(msg);
		goto bad;
	}
	if (db_migrate(d->h, e) < 0)
		goto bad;
	/* With the checkpointer thread running, writers never checkpoint:
	 * copying the WAL back costs a request ~0.1 ms on average. */
	if (__atomic_load_n(&g_manual_ckpt, __ATOMIC_SEQ_CST))
		sqlite3_wal_autocheckpoint(d->h, 0);
	for (int i = 0; i < ST_N; i++)
		if (sqlite3_prepare_v3(d->h, sql[i], -1, SQLITE_PREPARE_PERSISTENT,
				       &d->st[i], NULL) != SQLITE_OK) {
			fail(d, e, "prepare");
			goto bad;
		}
	d->store = g_path && !strcmp(path, g_path);
	d->changes = sqlite3_total_changes64(d->h);
	return d;
bad:
	db_close(d);
	return NULL;
}

struct sqlite3 *db_handle(struct db *d)
{
	return d->h;
}

int db_write_check(struct db *d, int rc, struct err *e, const char *what)
{
	if (rc == SQLITE_DONE || rc == SQLITE_OK || rc == SQLITE_ROW) {
		wrote(d);
		return 0;
	}
	return fail(d, e, what);
}

int db_writable(struct err *e)
{
	return writable(e);
}

void db_close(struct db *d)
{
	if (!d)
		return;
	for (int i = 0; i < ST_N; i++)
		sqlite3_finalize(d->st[i]);
	sqlite3_close(d->h);
	free(d);
}

static struct db *g_list;
static int g_lock_fd = -1;
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
static _Thread_local struct db *t_db;

int db_global_init(const char *path, struct err *e)
{
	/* Open once here so a bad path or schema fails at start-up; a WAL
	 * left by a process that could not truncate it (disk full, kill -9)
	 * is checkpointed and truncated now. */
	struct db *d = db_open(path, e);
	if (!d)
		return -1;
	if (sqlite3_db_readonly(d->h, "main") == 1) {
		db_close(d);
		return err_set(e, ERR_UNAVAILABLE, "db: '%s' is read-only (the daemon writes it and "
			       "its -wal and -shm files beside it)", path);
	}
	sqlite3_wal_checkpoint_v2(d->h, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
	db_close(d);
	free(g_path);
	g_path = xstrdup(path);
	return 0;
}

int db_lock_exclusive(const char *path, struct err *e)
{
	/* flock(2) on the database file itself: independent of SQLite's
	 * fcntl locks on Linux, released by the kernel when the process
	 * dies, however it dies.  The descriptor stays open until exit
	 * (closing any descriptor of the file would drop SQLite's POSIX
	 * locks of this process). */
	int fd = open(path, O_RDONLY | O_CLOEXEC);

	if (fd < 0)
		return err_set(e, ERR_INTERNAL, "db: '%s': %s", path, strerror(errno));
	if (flock(fd, LOCK_EX | LOCK_NB) < 0) {
		close(fd);
		if (errno == EWOULDBLOCK)
			return err_set(e, ERR_CONFLICT, "db: '%s' is in use by another crashpulsed "
				       "(one daemon per database file)", path);
		return err_set(e, ERR_INTERNAL, "db: locking '%s': %s", path, strerror(errno));
	}
	g_lock_fd = fd;
	return 0;
}

struct db *db_open_exclusive(const char *path, struct err *e)
{
	struct db *d;

	/* the lock is taken on the file itself, so it must exist first */
	if (access(path, F_OK) != 0) {
		if (!(d = db_open(path, e)))
			return NULL;
		db_close(d);
	}
	if (db_lock_exclusive(path, e) < 0)
		return NULL;
	return db_open(path, e);
}

int db_store_state(struct db *d, struct err *e)
{
	unsigned long long fault = __atomic_load_n(&g_write_fault, __ATOMIC_SEQ_CST);

	if (writable(e) < 0)
		return -1;
	if (!fault)
		return 0;
	/* The last write failed: see whether one goes through now (a
	 * write of the header page, the same user_version back). */
	sqlite3_stmt *st = NULL;
	char sql[48];
	int v = 0;
	if (sqlite3_prepare_v2(d->h, "PRAGMA user_version", -1, &st, NULL) == SQLITE_OK &&
	    sqlite3_step(st) == SQLITE_ROW)
		v = sqlite3_column_int(st, 0);
	sqlite3_finalize(st);
	snprintf(sql, sizeof sql, "PRAGMA user_version = %d", v);
	if (sqlite3_exec(d->h, sql, NULL, NULL, NULL) != SQLITE_OK)
		return fail(d, e, "write probe");
	/* a write of the store's own header page, after the fault */
	if (d->store)
		clear_fault(fault);
	return 0;
}

/* A connection opened while the file was read-only stays read-only:
 * once the file is writable again, open a fresh one in its place. */
static void drop_if_stale(void)
{
	if (!t_db || sqlite3_db_readonly(t_db->h, "main") != 1 ||
	    access(g_path, W_OK) != 0)
		return;
	pthread_mutex_lock(&g_lock);
	for (struct db **p = &g_list; *p; p = &(*p)->next)
		if (*p == t_db) {
			*p = t_db->next;
			break;
		}
	pthread_mutex_unlock(&g_lock);
	db_close(t_db);
	t_db = NULL;
}

struct db *db_thread(struct err *e)
{
	drop_if_stale();
	if (t_db)
		return t_db;
	if (!g_path) {
		err_set(e, ERR_INTERNAL, "db: not initialised");
		return NULL;
	}
	struct db *d = db_open(g_path, e);
	if (!d)
		return NULL;
	pthread_mutex_lock(&g_lock);
	d->next = g_list;
	g_list = d;
	pthread_mutex_unlock(&g_lock);
	t_db = d;
	return d;
}

#define DB_WAL_MAX_FRAMES 16384

static pthread_t ckpt_thread;
static pthread_mutex_t ckpt_lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t ckpt_cv = PTHREAD_COND_INITIALIZER;
static int ckpt_stop, ckpt_running;
static char ckpt_error[200];
static double ckpt_interval;

static void *checkpointer(void *arg)
{
	struct db *d = arg;
	pthread_mutex_lock(&ckpt_lock);
	while (!ckpt_stop) {
		struct timespec until;
		clock_gettime(CLOCK_REALTIME, &until);
		long ns = until.tv_nsec + (long)(ckpt_interval * 1e9);
		until.tv_sec += ns / 1000000000L;
		until.tv_nsec = ns % 1000000000L;
		pthread_cond_timedwait(&ckpt_cv, &ckpt_lock, &until);
		if (ckpt_stop)
			break;
		pthread_mutex_unlock(&ckpt_lock);
		/* PASSIVE never waits for readers or blocks writers, but under
		 * a steady stream of writes the log never gets back to its
		 * start; past ~64 MiB, wait for a moment with no readers and
		 * truncate it. */
		int log = 0;
		sqlite3_wal_checkpoint_v2(d->h, NULL, SQLITE_CHECKPOINT_PASSIVE, &log, NULL);
		if (log > DB_WAL_MAX_FRAMES)
			sqlite3_wal_checkpoint_v2(d->h, NULL, SQLITE_CHECKPOINT_TRUNCATE,
						  NULL, NULL);
		pthread_mutex_lock(&ckpt_lock);
	}
	pthread_mutex_unlock(&ckpt_lock);
	int log = 0, done = 0;
	int rc = sqlite3_wal_checkpoint_v2(d->h, NULL, SQLITE_CHECKPOINT_TRUNCATE,
					   &log, &done);
	if (rc != SQLITE_OK || log != done)
		snprintf(ckpt_error, sizeof ckpt_error, "the WAL was not checkpointed at "
			 "stop (%s, %d of %d frames)", rc != SQLITE_OK ?
			 sqlite3_errmsg(d->h) : "busy", done, log);
	db_close(d);
	return NULL;
}

int db_checkpointer_start(double interval_s, struct err *e)
{
	if (!g_path)
		return err_set(e, ERR_INTERNAL, "db: not initialised");
	struct db *d = db_open(g_path, e);
	if (!d)
		return -1;
	ckpt_interval = interval_s;
	ckpt_stop = 0;
	if (pthread_create(&ckpt_thread, NULL, checkpointer, d) != 0) {
		db_close(d);
		return err_set(e, ERR_INTERNAL, "db: cannot start the checkpointer");
	}
	ckpt_running = 1;
	__atomic_store_n(&g_manual_ckpt, 1, __ATOMIC_SEQ_CST);
	return 0;
}

int db_checkpointer_stop(struct err *e)
{
	if (!ckpt_running)
		return 0;
	pthread_mutex_lock(&ckpt_lock);
	ckpt_stop = 1;
	pthread_cond_signal(&ckpt_cv);
	pthread_mutex_unlock(&ckpt_lock);
	pthread_join(ckpt_thread, NULL);
	ckpt_running = 0;
	if (ckpt_error[0])
		return err_set(e, ERR_INTERNAL, "db: %s", ckpt_error);
	return 0;
}

void db_global_close(void)
{
	pthread_mutex_lock(&g_lock);
	while (g_list) {
		struct db *n = g_list->next;
		db_close(g_list);
		g_list = n;
	}
	pthread_mutex_unlock(&g_lock);
	t_db = NULL;
}

/* A statement ready for binding; reset on the way out by done(). */
static sqlite3_stmt *st_get(struct db *d, int i)
{
	sqlite3_stmt *st = d->st[i];
	sqlite3_reset(st);
	sqlite3_clear_bindings(st);
	return st;
}

static void done(sqlite3_stmt *st)
{
	sqlite3_reset(st);
}

static char *col_dup(sqlite3_stmt *st, int i, size_t *len)
{
	const unsigned char *p = sqlite3_column_text(st, i);
	if (!p)
		return NULL;
	size_t n = sqlite3_column_bytes(st, i);
	char *s = xmalloc(n + 1);
	memcpy(s, p, n);
	s[n] = 0;
	if (len)
		*len = n;
	return s;
}

static void col_copy(sqlite3_stmt *st, int i, char *dst, size_t cap)
{
	const unsigned char *p = sqlite3_column_text(st, i);
	snprintf(dst, cap, "%s", p ? (const char *)p : "");
}

static double col_time(sqlite3_stmt *st, int i)
{
	return sqlite3_column_type(st, i) == SQLITE_NULL ? 0
		: sqlite3_column_double(st, i);
}

int db_ping(struct db *d, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_PING);
	int rc = sqlite3_step(st);
	done(st);
	return rc == SQLITE_ROW ? 0 : fail(d, e, "ping");
}

int db_integrity(struct db *d, struct err *e)
{
	sqlite3_stmt *st = NULL;
	int ok = -1;
	if (sqlite3_prepare_v2(d->h, "PRAGMA integrity_check", -1, &st, NULL)
	    != SQLITE_OK)
		return fail(d, e, "integrity_check");
	if (sqlite3_step(st) == SQLITE_ROW) {
		const unsigned char *r = sqlite3_column_text(st, 0);
		if (r && strcmp((const char *)r, "ok") == 0)
			ok = 0;
		else
			err_set(e, ERR_INTERNAL, "db: integrity_check: %s",
				r ? (const char *)r : "?");
	} else {
		fail(d, e, "integrity_check");
	}
	sqlite3_finalize(st);
	return ok;
}

void db_sim_release(struct db_sim *s)
{
	free(s->model);
	free(s->scenario);
	free(s->metrics);
	free(s->result);
	free(s->pulse_csv);
	free(s->version);
	free(s->source);
	memset(s, 0, sizeof *s);
}

int db_sim_put(struct db *d, const struct db_sim *s, int *inserted,
	       struct err *e)
{
	if (writable(e) < 0)
		return -1;
	sqlite3_stmt *st = st_get(d, ST_SIM_PUT);
	sqlite3_bind_text(st, 1, s->id, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 2, s->model, -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 3, s->speed_kmh);
	sqlite3_bind_text(st, 4, s->scenario, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 5, s->metrics, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 6, s->result, s->result_len ? (int)s->result_len : -1,
			  SQLITE_STATIC);
	if (s->pulse_csv)
		sqlite3_bind_text(st, 7, s->pulse_csv, (int)s->pulse_len, SQLITE_STATIC);
	sqlite3_bind_text(st, 8, s->version ? s->version : "", -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 9, s->created_at > 0 ? s->created_at : now_s());
	if (s->source)
		sqlite3_bind_text(st, 10, s->source, -1, SQLITE_STATIC);
	int rc = sqlite3_step(st);
	if (inserted)
		*inserted = rc == SQLITE_DONE && sqlite3_changes(d->h) == 1;
	done(st);
	return write_done(d, rc, e, "storing a simulation");
}

int db_sim_get(struct db *d, const char *id, int want, struct db_sim *s,
	       struct err *e)
{
	sqlite3_stmt *st = st_get(d, want == DB_SIM_RESULT ? ST_SIM_RESULT
				  : ST_SIM_ALL);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	int rc = sqlite3_step(st);
	memset(s, 0, sizeof *s);
	if (rc == SQLITE_DONE) {
		done(st);
		return 0;
	}
	if (rc != SQLITE_ROW) {
		done(st);
		return fail(d, e, "reading a simulation");
	}
	snprintf(s->id, sizeof s->id, "%s", id);
	if (want == DB_SIM_RESULT) {
		s->result = col_dup(st, 0, &s->result_len);
	} else {
		s->model = col_dup(st, 1, NULL);
		s->speed_kmh = sqlite3_column_double(st, 2);
		s->scenario = col_dup(st, 3, NULL);
		s->metrics = col_dup(st, 4, NULL);
		s->result = col_dup(st, 5, &s->result_len);
		s->pulse_csv = col_dup(st, 6, &s->pulse_len);
		s->version = col_dup(st, 7, NULL);
		s->created_at = sqlite3_column_double(st, 8);
	}
	done(st);
	return 1;
}

int db_sim_set_pulse(struct db *d, const char *id, const char *csv,
		     size_t len, struct err *e)
{
	if (writable(e) < 0)
		return -1;
	sqlite3_stmt *st = st_get(d, ST_SIM_PULSE);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 2, csv, (int)len, SQLITE_STATIC);
	int rc = sqlite3_step(st);
	done(st);
	return write_done(d, rc, e, "storing a pulse");
}

static void bind_filter(sqlite3_stmt *st, const char *model, double speed)
{
	if (model)
		sqlite3_bind_text(st, 1, model, -1, SQLITE_STATIC);
	if (speed >= 0)
		sqlite3_bind_double(st, 2, speed);
}

int db_sim_list(struct db *d, const char *model, double speed_kmh,
		long limit, long offset, struct db_sim **out, int *n,
		long *total, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_SIM_COUNT);
	int rc, cap = 0;

	*out = NULL;
	*n = 0;
	bind_filter(st, model, speed_kmh);
	if (sqlite3_step(st) != SQLITE_ROW) {
		done(st);
		return fail(d, e, "counting simulations");
	}
	*total = sqlite3_column_int64(st, 0);
	done(st);

	st = st_get(d, ST_SIM_LIST);
	bind_filter(st, model, speed_kmh);
	sqlite3_bind_int64(st, 3, limit);
	sqlite3_bind_int64(st, 4, offset);
	while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
		if (*n == cap) {
			cap = cap ? 2 * cap : 16;
			*out = xrealloc(*out, cap * sizeof **out);
		}
		struct db_sim *s = &(*out)[(*n)++];
		memset(s, 0, sizeof *s);
		col_copy(st, 0, s->id, sizeof s->id);
		s->model = col_dup(st, 1, NULL);
		s->speed_kmh = sqlite3_column_double(st, 2);
		s->scenario = col_dup(st, 3, NULL);
		s->metrics = col_dup(st, 4, NULL);
		s->version = col_dup(st, 5, NULL);
		s->created_at = sqlite3_column_double(st, 6);
		s->source = col_dup(st, 7, NULL);
	}
	done(st);
	if (rc != SQLITE_DONE) {
		db_sim_list_free(*out, *n);
		*out = NULL;
		*n = 0;
		return fail(d, e, "listing simulations");
	}
	return 0;
}

void db_sim_list_free(struct db_sim *rows, int n)
{
	for (int i = 0; i < n; i++)
		db_sim_release(&rows[i]);
	free(rows);
}

long db_sim_count(struct db *d)
{
	sqlite3_stmt *st = st_get(d, ST_SIM_COUNT);
	long n = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -1;
	done(st);
	return n;
}

void db_job_release(struct db_job *j)
{
	free(j->problem);
	free(j->progress);
	free(j->checkpoint);
	free(j->result);
	free(j->error);
	memset(j, 0, sizeof *j);
}

static int job_status(struct db *d, const char *id, char state[16])
{
	struct db_job j;
	struct err e2;
	int rc = db_job_get(d, id, 0, &j, &e2);
	if (rc == 1)
		snprintf(state, 16, "%s", j.status);
	db_job_release(&j);
	return rc;
}

int db_job_submit(struct db *d, const char *id, const char *kind,
		  const char *problem, char state[16], struct err *e)
{
	double t = now_s();
	if (writable(e) < 0)
		return -1;
	/* One transaction: insert-or-requeue must not interleave with a
	 * worker claiming the same row. */
	if (sqlite3_exec(d->h, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
		return fail(d, e, "begin");
	sqlite3_stmt *st = st_get(d, ST_JOB_INSERT);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 2, kind, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 3, problem, -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 4, t);
	int rc = sqlite3_step(st);
	done(st);
	if (rc == SQLITE_DONE) {
		st = st_get(d, ST_JOB_REQUEUE);
		sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
		sqlite3_bind_double(st, 2, t);
		rc = sqlite3_step(st);
		done(st);
	}
	if (rc != SQLITE_DONE || job_status(d, id, state) != 1) {
		fail(d, e, "submitting a job");
		sqlite3_exec(d->h, "ROLLBACK", NULL, NULL, NULL);
		return -1;
	}
	if (sqlite3_exec(d->h, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
		fail(d, e, "commit");
		sqlite3_exec(d->h, "ROLLBACK", NULL, NULL, NULL);
		return -1;
	}
	wrote(d);
	return 0;
}

static void job_row(sqlite3_stmt *st, struct db_job *j, int heavy)
{
	memset(j, 0, sizeof *j);
	col_copy(st, 0, j->id, sizeof j->id);
	col_copy(st, 1, j->kind, sizeof j->kind);
	col_copy(st, 2, j->status, sizeof j->status);
	j->state = job_status_parse(j->status) < 0 ? JOB_FAILED
		 : (enum job_status)job_status_parse(j->status);
	j->progress = col_dup(st, 3, NULL);
	j->error = col_dup(st, 4, NULL);
	j->cancel = sqlite3_column_int(st, 5);
	j->created_at = col_time(st, 6);
	j->started_at = col_time(st, 7);
	j->finished_at = col_time(st, 8);
	j->updated_at = col_time(st, 9);
	if (heavy) {
		j->problem = col_dup(st, 10, NULL);
		j->checkpoint = col_dup(st, 11, NULL);
		j->result = col_dup(st, 12, NULL);
	}
}

int db_job_get(struct db *d, const char *id, int want_heavy,
	       struct db_job *j, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_GET);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
	int rc = sqlite3_step(st);
	memset(j, 0, sizeof *j);
	if (rc == SQLITE_ROW)
		job_row(st, j, want_heavy);
	done(st);
	if (rc == SQLITE_ROW)
		return 1;
	return rc == SQLITE_DONE ? 0 : fail(d, e, "reading a job");
}

int db_job_list(struct db *d, const char *status, long limit, long offset,
		struct db_job **out, int *n, long *total, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_COUNT);
	int rc, cap = 0;

	*out = NULL;
	*n = 0;
	if (status)
		sqlite3_bind_text(st, 1, status, -1, SQLITE_STATIC);
	if (sqlite3_step(st) != SQLITE_ROW) {
		done(st);
		return fail(d, e, "counting jobs");
	}
	*total = sqlite3_column_int64(st, 0);
	done(st);
	st = st_get(d, ST_JOB_LIST);
	if (status)
		sqlite3_bind_text(st, 1, status, -1, SQLITE_STATIC);
	sqlite3_bind_int64(st, 2, limit);
	sqlite3_bind_int64(st, 3, offset);
	while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
		if (*n == cap) {
			cap = cap ? 2 * cap : 16;
			*out = xrealloc(*out, cap * sizeof **out);
		}
		job_row(st, &(*out)[(*n)++], 0);
	}
	done(st);
	if (rc != SQLITE_DONE) {
		db_job_list_free(*out, *n);
		*out = NULL;
		*n = 0;
		return fail(d, e, "listing jobs");
	}
	return 0;
}

void db_job_list_free(struct db_job *rows, int n)
{
	for (int i = 0; i < n; i++)
		db_job_release(&rows[i]);
	free(rows);
}

static int exec_id_time(struct db *d, int which, const char *id,
			struct err *e, const char *what)
{
	sqlite3_stmt *st = st_get(d, which);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 2, now_s());
	int rc = sqlite3_step(st);
	done(st);
	if (rc != SQLITE_DONE)
		return fail(d, e, what);
	return sqlite3_changes(d->h);
}

int db_job_cancel(struct db *d, const char *id, struct err *e)
{
	int n = exec_id_time(d, ST_JOB_CANCEL_Q, id, e, "cancelling a job");
	if (n != 0)
		return n < 0 ? -1 : 1;
	n = exec_id_time(d, ST_JOB_CANCEL_R, id, e, "cancelling a job");
	return n < 0 ? -1 : n > 0;
}

int db_job_claim(struct db *d, struct db_job *j, struct err *e)
{
	char id[65];
	sqlite3_stmt *st = st_get(d, ST_JOB_CLAIM);
	sqlite3_bind_double(st, 1, now_s());
	int rc = sqlite3_step(st);
	if (rc == SQLITE_ROW)
		col_copy(st, 0, id, sizeof id);
	/* Step to the end so the UPDATE ... RETURNING commits. */
	while (rc == SQLITE_ROW)
		rc = sqlite3_step(st);
	int changed = sqlite3_changes(d->h);
	done(st);
	if (rc != SQLITE_DONE)
		return fail(d, e, "claiming a job");
	if (changed == 0)
		return 0;
	return db_job_get(d, id, 1, j, e);
}

int db_job_requeue_running(struct db *d, struct err *e)
{
	if (sqlite3_exec(d->h, "UPDATE jobs SET status = 'queued'"
			 " WHERE status = 'running' AND cancel = 0;"
			 "UPDATE jobs SET status = 'cancelled'"
			 " WHERE status = 'running' AND cancel = 1;",
			 NULL, NULL, NULL) != SQLITE_OK)
		return fail(d, e, "requeueing jobs");
	return sqlite3_changes(d->h);
}

int db_job_progress(struct db *d, const char *id, const char *progress,
		    const char *checkpoint, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_PROGRESS);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	if (progress)
		sqlite3_bind_text(st, 2, progress, -1, SQLITE_STATIC);
	if (checkpoint)
		sqlite3_bind_text(st, 3, checkpoint, -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 4, now_s());
	int rc = sqlite3_step(st);
	done(st);
	return write_done(d, rc, e, "saving job progress");
}

int db_job_cancel_requested(struct db *d, const char *id, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_CANCELQ);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	int rc = sqlite3_step(st), v = 0;
	if (rc == SQLITE_ROW)
		v = sqlite3_column_int(st, 0) != 0;
	done(st);
	if (rc != SQLITE_ROW && rc != SQLITE_DONE)
		return fail(d, e, "reading a job");
	return v;
}

int job_status_parse(const char *name)
{
	for (int i = 0; i < JOB_N_STATUS; i++)
		if (name && !strcmp(name, db_job_statuses[i]))
			return i;
	return -1;
}

int db_job_finish(struct db *d, const char *id, enum job_status status,
		  const char *result, const char *error, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_FINISH);
	sqlite3_bind_text(st, 1, id, -1, SQLITE_STATIC);
	sqlite3_bind_text(st, 2, db_job_statuses[status], -1, SQLITE_STATIC);
	if (result)
		sqlite3_bind_text(st, 3, result, -1, SQLITE_STATIC);
	if (error)
		sqlite3_bind_text(st, 4, error, -1, SQLITE_STATIC);
	sqlite3_bind_double(st, 5, now_s());
	int rc = sqlite3_step(st);
	done(st);
	return write_done(d, rc, e, "finishing a job");
}

int db_job_counts(struct db *d, long counts[JOB_N_STATUS], struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_JOB_COUNTS);
	int rc;
	memset(counts, 0, 5 * sizeof counts[0]);
	while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
		const char *s = (const char *)sqlite3_column_text(st, 0);
		for (int i = 0; i < JOB_N_STATUS; i++)
			if (s && strcmp(s, db_job_statuses[i]) == 0)
				counts[i] = sqlite3_column_int64(st, 1);
	}
	done(st);
	return rc == SQLITE_DONE ? 0 : fail(d, e, "counting jobs");
}

/* ---- sweep rows ---- */

int db_sweep_rows_put(struct db *d, const char *job, long first, int n,
		      char *const *lines, struct err *e)
{
	int rc = SQLITE_DONE;

	if (writable(e) < 0)
		return -1;
	if (sqlite3_exec(d->h, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
		return fail(d, e, "begin");
	for (int i = 0; i < n && rc == SQLITE_DONE; i++) {
		sqlite3_stmt *st = st_get(d, ST_ROWS_PUT);
		sqlite3_bind_text(st, 1, job, -1, SQLITE_STATIC);
		sqlite3_bind_int64(st, 2, first + i);
		sqlite3_bind_text(st, 3, lines[i], -1, SQLITE_STATIC);
		rc = sqlite3_step(st);
		done(st);
	}
	if (rc != SQLITE_DONE ||
	    sqlite3_exec(d->h, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
		fail(d, e, "storing sweep rows");
		sqlite3_exec(d->h, "ROLLBACK", NULL, NULL, NULL);
		return -1;
	}
	wrote(d);
	return 0;
}

int db_sweep_rows_next(struct db *d, const char *job, long *next, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_ROWS_NEXT);
	sqlite3_bind_text(st, 1, job, -1, SQLITE_STATIC);
	int rc = sqlite3_step(st);
	*next = rc == SQLITE_ROW ? (long)sqlite3_column_int64(st, 0) : 0;
	done(st);
	return rc == SQLITE_ROW ? 0 : fail(d, e, "counting sweep rows");
}

int db_sweep_rows_page(struct db *d, const char *job, long from, long limit,
		       int (*fn)(void *ud, long idx, const char *line, size_t len),
		       void *ud, struct err *e)
{
	sqlite3_stmt *st = st_get(d, ST_ROWS_PAGE);
	int rc, n = 0;

	sqlite3_bind_text(st, 1, job, -1, SQLITE_STATIC);
	sqlite3_bind_int64(st, 2, from);
	sqlite3_bind_int64(st, 3, limit);
	while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
		const char *line = (const char *)sqlite3_column_text(st, 1);
		size_t len = (size_t)sqlite3_column_bytes(st, 1);
		n++;
		if (fn(ud, (long)sqlite3_column_int64(st, 0), line ? line : "", len))
			break;
	}
	done(st);
	if (rc != SQLITE_ROW && rc != SQLITE_DONE)
		return fail(d, e, "reading sweep rows");
	return n;
}

int db_sweep_rows_cut(struct db *d, const char *job, long from, struct err *e)
{
	if (writable(e) < 0)
		return -1;
	sqlite3_stmt *st = st_get(d, ST_ROWS_CUT);
	sqlite3_bind_text(st, 1, job, -1, SQLITE_STATIC);
	sqlite3_bind_int64(st, 2, from);
	int rc = sqlite3_step(st);
	done(st);
	return write_done(d, rc, e, "dropping sweep rows");
}
