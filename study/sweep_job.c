/*
 * This file contains a sweep job's runner (sweep_job.h): the batches of
 * rows, their checkpoint, and the Slurm path that stores the shard
 * outputs as rows.
 */
#include <stdlib.h>
#include <string.h>
#include "sweep_job.h"
#include "../common/blob.h"
#include "../common/clock.h"

#define SWEEP_JOB_BATCH 1000
#define SWEEP_JOB_FLUSH_S 0.5
/* The checkpoint's first field: its format's version. */
#define SWEEP_JOB_CHECKPOINT 1

struct runner {
	const struct sweep_job *job;
	const struct study_ctx *ctx;
	const struct study_store *store;
	char *batch[SWEEP_JOB_BATCH];
	int n_batch;
	long first;             /* grid index of batch[0] */
	long ok, failed;        /* rows stored before this batch */
	long batch_failed;
	int no_checkpoint;      /* importing shard outputs: keep the array's */
	double last, last_flush;
	struct err store_err;   /* the first storage failure */
};

/* {version, next, ok, failed} as bytes (common/blob.h). */
static void checkpoint(struct runner *sr)
{
	struct strbuf b = STRBUF_INIT;
	size_t len;

	if (!sr->ctx->checkpoint || sr->no_checkpoint)
		return;
	blob_put_i64(&b, SWEEP_JOB_CHECKPOINT);
	blob_put_i64(&b, sr->first);
	blob_put_i64(&b, sr->ok);
	blob_put_i64(&b, sr->failed);
	char *s = strbuf_detach(&b, &len);
	sr->ctx->checkpoint(sr->ctx->ud, s, len);
	free(s);
}

/* Store the batch; 0, or -1 with sr->store_err set (the run then stops). */
static int flush(struct runner *sr)
{
	int rc = 0;
	if (sr->n_batch && sr->store->rows_put(sr->store->ud, sr->job->id, sr->first,
					       sr->n_batch, sr->batch, &sr->store_err) < 0)
		rc = -1;
	for (int i = 0; i < sr->n_batch; i++)
		free(sr->batch[i]);
	if (rc == 0) {
		sr->first += sr->n_batch;
		sr->failed += sr->batch_failed;
		sr->ok += sr->n_batch - sr->batch_failed;
		checkpoint(sr);
	}
	sr->n_batch = 0;
	sr->batch_failed = 0;
	sr->last_flush = clock_mono_s();
	return rc;
}

static int emit(void *ud, long idx, void *item)
{
	struct runner *sr = ud;
	const char *it = item;
	(void)idx;
	sr->batch[sr->n_batch++] = xstrdup(it + 1);
	sr->batch_failed += it[0] == '1';
	if (sr->n_batch == SWEEP_JOB_BATCH ||
	    clock_mono_s() - sr->last_flush >= SWEEP_JOB_FLUSH_S)
		return flush(sr) < 0;
	return 0;
}

static void progress(void *ud, const struct study_progress *p)
{
	struct runner *sr = ud;
	double now = clock_mono_s();

	if (now - sr->last < 0.5 && p->done < p->planned)
		return;
	sr->last = now;
	study_report(sr->ctx, p);
}

static int cancelled(void *ud)
{
	struct runner *sr = ud;
	return study_cancelled(sr->ctx);
}

/* Where to start: the checkpoint's next index (its counts with it), the
 * rows after it dropped (stored after the last checkpoint was saved, or
 * by an earlier attempt without one). */
static int start(struct runner *sr, const struct sweep *sw, struct err *e)
{
	const struct study_ctx *c = sr->ctx;

	sr->first = sr->ok = sr->failed = 0;
	if (c->resume) {
		struct blob_reader r;
		blob_reader_init(&r, c->resume, c->resume_len);
		long v = (long)blob_get_i64(&r), next = (long)blob_get_i64(&r);
		long ok = (long)blob_get_i64(&r), failed = (long)blob_get_i64(&r);
		if (blob_ok(&r) && v == SWEEP_JOB_CHECKPOINT && next > 0 && next <= sw->total) {
			sr->first = next;
			sr->ok = ok;
			sr->failed = failed;
		}
	}
	return sr->store->rows_cut(sr->store->ud, sr->job->id, sr->first, e);
}

/* ---- on Slurm ---- */

/* Cancelled by the user (scancel the array), not a daemon shutdown
 * (leave it running: the next start resumes polling it). */
static int stop_only(void *ud)
{
	struct runner *sr = ud;
	struct err e;
	return !sr->store->cancel_requested ||
	       sr->store->cancel_requested(sr->store->ud, sr->job->id, &e) != 1;
}

/* Rows are stored afresh; no rows checkpoint, so a restart in the middle
 * imports again from the finished array. */
static int import_begin(void *ud, struct err *e)
{
	struct runner *sr = ud;
	sr->no_checkpoint = 1;
	sr->first = sr->ok = sr->failed = 0;
	return sr->store->rows_cut(sr->store->ud, sr->job->id, 0, e);
}

static int import_line(void *ud, int k, const char *line, size_t len, struct err *e)
{
	struct runner *sr = ud;
	char *row = xmalloc(len + 1);
	(void)k;
	memcpy(row, line, len + 1);
	if (len && row[len - 1] == '\n')
		row[len - 1] = 0;
	sr->batch[sr->n_batch++] = row;
	sr->batch_failed += sr->job->failed(row);
	if (sr->n_batch == SWEEP_JOB_BATCH && flush(sr) < 0) {
		*e = sr->store_err;
		return -1;
	}
	return 0;
}

static int import_end(void *ud, int k, struct err *e)
{
	struct runner *sr = ud;
	(void)k;
	if (flush(sr) < 0) {
		*e = sr->store_err;
		return -1;
	}
	return 0;
}

/* The spec in WORK/ID/, the array driven to its end (its id is
 * checkpointed, so a restarted daemon polls the same array), then the
 * shard outputs stored as the job's rows in grid order. */
static int run_slurm(struct runner *sr, const struct sweep *sw, struct err *e)
{
	struct executor x;
	struct executor_reader rd = {.begin = import_begin, .line = import_line,
				     .shard_end = import_end, .ud = sr};

	if (executor_folder(sr->job->x, sr->job->id, &x, e) < 0)
		return -1;
	x.stop_only = stop_only;
	x.stop_ud = sr;
	if (executor_run_folder(&x, sr->job->spec, executor_shards(&x, sw->total),
				sr->ctx, &rd, e) < 0)
		return -1;
	if (sr->first != sw->total)
		return err_set(e, ERR_INTERNAL, "slurm: the shards hold %ld rows, the grid %ld",
			       sr->first, sw->total);
	return 0;
}

int sweep_job_run_rows(const struct sweep *sw, const struct sweep_job *job,
		       const struct study_ctx *ctx, const struct study_store *store,
		       struct sweep_job_result *res, struct err *e)
{
	struct runner *sr = xcalloc(1, sizeof *sr);
	int rc = -1;
	long n;

	sr->job = job;
	sr->ctx = ctx;
	sr->store = store;
	err_clear(&sr->store_err);
	if (!job->id || !store || !store->rows_put || !store->rows_cut) {
		err_set(e, ERR_INTERNAL, "a sweep job needs the daemon's store");
		goto out;
	}
	if (job->x && job->x->kind == EXECUTOR_SLURM) {
		rc = run_slurm(sr, sw, e);
		goto out;
	}
	if (start(sr, sw, e) < 0)
		goto out;
	struct sweep_sink sink = {.encode = job->encode, .emit = emit, .ud = sr};
	struct study_ctx c = {.progress = progress, .cancelled = cancelled,
			      .workers = ctx->workers, .ud = sr};
	sr->last_flush = clock_mono_s();
	rc = sweep_run(sw, sr->first, &sink, &c, &n, e);
	if (flush(sr) < 0 || sr->store_err.status) {
		*e = sr->store_err;
		rc = -1;
	}
out:
	if (rc == 0) {
		res->count = sr->first;
		res->done = sr->ok;
		res->failed = sr->failed;
	}
	free(sr);
	return rc;
}
