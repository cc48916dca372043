/*
 * This file contains sweep_import_store (sweep_import.h): the summary of
 * a sweep job, as api/sweep.c's sweep_job_summary writes it (the test
 * tests/slurm/run_merge_db.sh compares it with a daemon-run job's), the
 * store's lock, and the job with its rows through db_job_import.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "sweep_import.h"
#include "scenario.h"
#include "../common/clock.h"
#include "../db/import.h"

static json_t *summary(const struct sweep_import *im, double wall_s)
{
	char jsonl[120], csv[120];
	json_t *fields = json_array();

	for (int a = 0; a < im->sw->n_axes; a++)
		json_array_append_new(fields, json_string(im->sw->axes[a].name));
	snprintf(jsonl, sizeof jsonl, "/api/v1/jobs/%s/result.jsonl", im->id);
	snprintf(csv, sizeof csv, "/api/v1/jobs/%s/result.csv", im->id);
	return json_pack("{s:I, s:I, s:I, s:o, s:{s:s, s:s}, s:f}",
			 "count", (json_int_t)(im->ok + im->failed), "done",
			 (json_int_t)im->ok, "failed", (json_int_t)im->failed,
			 "fields", fields, "links", "jsonl", jsonl, "csv", csv,
			 "wall_s", wall_s);
}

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
	json_t *s = summary(im, clock_mono_s() - t0);
	res = json_dump_exact(s, JSON_COMPACT);
	json_decref(s);
	rc = db_job_import(d, im->id, "sweep", im->canonical, res, im->next, im->ud, e);
	free(res);
	db_close(d);
	return rc;
}
