/*
 * sweep_import.h - a sweep's rows, computed elsewhere (shards joined by
 * `crashpulse merge --db`, SPEC 11), stored in a daemon's store as the
 * finished sweep job a daemon would have left: the job id POST
 * /api/v1/sweeps gives the spec, the summary api/sweep.c writes, the
 * rows in sweep_rows (db/import.h).
 */
#ifndef CRASHPULSE_API_SWEEP_IMPORT_H
#define CRASHPULSE_API_SWEEP_IMPORT_H

#include "sweep.h"

struct sweep_import {
	const struct sweep *sw;     /* the canonical spec, read back */
	const char *canonical;      /* its compact exact JSON (the job's problem) */
	const char *id;             /* api_job_id("sweep", canonical) */
	long ok, failed;            /* rows with metrics, rows without */
	/* The next row's line (borrowed until the next call): 1 a line, 0
	 * the end, -1 an error with e set. */
	int (*next)(void *ud, const char **line, struct err *e);
	void *ud;
};

/* Store im in the database file db_path (created and migrated when
 * missing) in one transaction, replacing a job of that id.  The store
 * has one writer: this takes the daemon's own lock (db_lock_exclusive)
 * and fails with 409 while a daemon holds the file; a daemon started
 * meanwhile waits for none and refuses with 409 itself.  0, or -1 with
 * e set. */
int sweep_import_store(const char *db_path, const struct sweep_import *im,
		       struct err *e);

#endif
