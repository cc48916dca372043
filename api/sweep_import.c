/*
 * This file contains sweep_import_store (sweep_import.h): the summary of
 * a sweep job as a daemon's job writes it (sweep_summary: the test
 * tests/slurm/run_merge_db.sh compares the two), the store's lock, and
 * the job with its rows through db_job_import.
 */
#include <stdlib.h>
#include <string.h>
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

	if (!(d = db_open_exclusive(db_path, e))) {
		if (e->status == ERR_CONFLICT)
			err_set(e, ERR_CONFLICT, "'%s' is in use by a running crashpulsed: "
				"stop it first (one writer per store), or merge into another "
				"file", db_path);
		return -1;
	}
	json_t *s = sweep_summary(im->sw, im->id, im->ok + im->failed, im->ok, im->failed,
				  clock_mono_s() - t0);
	res = json_dump_exact(s, JSON_COMPACT);
	json_decref(s);
	rc = db_job_import(d, im->id, "sweep", im->canonical, res, im->next, im->ud, e);
	free(res);
	db_close(d);
	return rc;
}
