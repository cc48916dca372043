/*
 * This file contains sweep_import_store (sweep_import.h): the summary of
 * a sweep job as a daemon's job writes it (sweep_summary: the test
 * tests/slurm/run_merge_db.sh compares the two), the store's lock, and
 * the job with its rows through db_job_import.
 */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "sweep_import.h"
#include "scenario.h"
#include "../common/clock.h"
#include "../db/import.h"

int sweep_import_store(const char *db_path, const struct sweep_import *im,
		       struct err *e)
{
	double t0 = clock_mono_s();
	struct db *d = NULL;
	char *res = NULL;
	int rc = -1;

	/* the lock is taken on the file itself, so it must exist first */
	if (access(db_path, F_OK) != 0 && (d = db_open(db_path, e)))
		db_close(d);
	if (db_lock_exclusive(db_path, e) < 0) {
		if (e->status == 409)
			err_set(e, 409, "'%s' is in use by a running crashpulsed: stop it "
				"first (one writer per store), or merge into another file",
				db_path);
		return -1;
	}
	if (!(d = db_open(db_path, e)))
		return -1;
	json_t *s = sweep_summary(im->sw, im->id, im->ok + im->failed, im->ok, im->failed,
				  clock_mono_s() - t0);
	res = json_dump_exact(s, JSON_COMPACT);
	json_decref(s);
	rc = db_job_import(d, im->id, "sweep", im->canonical, res, im->next, im->ud, e);
	free(res);
	db_close(d);
	return rc;
}
