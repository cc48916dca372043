/*
 * import.h - a finished job written into the store from outside the
 * daemon (`crashpulse merge --db`, SPEC 11): the job row and its sweep
 * rows exactly as a daemon's sweep job leaves them, in one transaction.
 */
#ifndef CRASHPULSE_DB_IMPORT_H
#define CRASHPULSE_DB_IMPORT_H

#include "db.h"

/* Gives the next row's line (compact JSON, no newline; borrowed until
 * the next call) in *line: 1 a line, 0 no more, -1 an error (e set). */
typedef int (*db_import_next)(void *ud, const char **line, struct err *e);

/* Store job id of kind with its canonical problem and result as done
 * (created, started and finished now), replacing any row of that id and
 * its sweep rows, then rows 0, 1, ... from next.  One transaction: on
 * any failure nothing of it is stored.  Lines are borrowed.  0, or -1
 * with e set (the store's statuses, db.h). */
int db_job_import(struct db *d, const char *id, const char *kind,
		  const char *problem, const char *result, db_import_next next,
		  void *ud, struct err *e);

#endif
