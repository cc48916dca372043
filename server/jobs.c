/*
 * This file contains the job workers (jobs.h).  Progress and checkpoints
 * are rate-limited to about one write a second: a kind may report every
 * evaluation, and the database is shared with the request threads.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "jobs.h"
#include "store.h"
#include "api.h"
#include "daemon.h"
#include "../api/job.h"
#include "../api/scenario.h"
#include "../db/db.h"
#include "../common/clock.h"

#define JOBS_WRITE_EVERY_S 1.0
#define JOBS_CANCEL_EVERY_S 0.2

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t cv = PTHREAD_COND_INITIALIZER;
static int stopping, pending, n_threads, job_workers;
static pthread_t *threads;

struct run {
	struct db *d;
	const char *id;
	struct job_run jr;
	double t_write, t_cancel;
	int cancel;
	char *progress, *checkpoint;   /* not yet written */
};

static int is_stopping(void)
{
	pthread_mutex_lock(&lock);
	int s = stopping;
	pthread_mutex_unlock(&lock);
	return s;
}

static void flush(struct run *r, int force)
{
	struct err e;
	double t = clock_mono_s();
	if (!r->progress && !r->checkpoint)
		return;
	if (!force && t - r->t_write < JOBS_WRITE_EVERY_S)
		return;
	if (db_job_progress(r->d, r->id, r->progress, r->checkpoint, &e) < 0)
		fprintf(stderr, "crashpulsed: job %.12s: %s\n", r->id, e.msg);
	free(r->progress);
	free(r->checkpoint);
	r->progress = r->checkpoint = NULL;
	r->t_write = t;
}

static void ctx_progress(void *ud, const struct study_progress *p)
{
	struct run *r = ud;
	json_t *snap = job_run_snapshot(&r->jr, p->snapshot);
	json_t *j = json_pack("{s:I, s:I, s:i, s:f, s:o}", "done", (json_int_t)p->done,
			      "planned", (json_int_t)p->planned,
			      "generation", p->generation, "elapsed_s", p->elapsed_s,
			      "eta_s", p->eta_s >= 0 ? json_real(p->eta_s) : json_null());
	/* a study in stages (the speeds of an optimisation or a sensitivity
	 * study, a surrogate study's phases) says which one runs */
	if (p->n_stages > 1) {
		json_object_set_new(j, "stage", json_integer(p->stage));
		json_object_set_new(j, "n_stages", json_integer(p->n_stages));
	}
	if (snap)
		json_object_set_new(j, "snapshot", snap);
	free(r->progress);
	r->progress = json_dump_exact(j, JSON_COMPACT);
	json_decref(j);
	flush(r, 0);
}

/* The study's bytes, stored as the row's checkpoint text (job.h). */
static void ctx_checkpoint(void *ud, const void *state, size_t len)
{
	struct run *r = ud;
	json_t *j = job_checkpoint_json(&r->jr, state, len);
	free(r->checkpoint);
	r->checkpoint = json_dump_exact(j, JSON_COMPACT);
	json_decref(j);
	flush(r, 0);
}

static int ctx_cancelled(void *ud)
{
	struct run *r = ud;
	struct err e;
	if (r->cancel || is_stopping())
		return 1;
	double t = clock_mono_s();
	if (t - r->t_cancel >= JOBS_CANCEL_EVERY_S) {
		r->t_cancel = t;
		r->cancel = db_job_cancel_requested(r->d, r->id, &e) == 1;
		flush(r, 0);
	}
	return r->cancel;
}

/* The job's stored error as problem JSON, titled for how it ended. */
static char *problem_text(const struct err *e, const char *title)
{
	json_t *j = json_pack("{s:s, s:i, s:s}", "title", title,
			      "status", e->status ? e->status : ERR_INTERNAL,
			      "detail", e->msg[0] ? e->msg : "unknown error");
	if (e->field[0])
		json_object_set_new(j, "field", json_string(e->field));
	char *s = json_dump_exact(j, JSON_COMPACT);
	json_decref(j);
	return s;
}

static void run_job(struct db *d, struct db_job *j)
{
	const struct job_kind *k = daemon_kind_find(j->kind);
	struct run r = { .d = d, .id = j->id };
	struct study_ctx c = { .progress = ctx_progress, .cancelled = ctx_cancelled,
		.checkpoint = ctx_checkpoint, .workers = job_workers,
		.store = &server_store, .id = j->id, .ud = &r };
	json_t *canon = NULL, *resume = NULL, *res = NULL;
	char *text = NULL, *etext = NULL;
	struct err e;
	enum job_status status;

	err_clear(&e);
	r.t_write = r.t_cancel = clock_mono_s();
	if (!k) {
		err_set(&e, ERR_NOT_IMPLEMENTED, "job kind '%s' is not available in this build", j->kind);
		goto failed;
	}
	if (!(canon = json_loads(j->problem, 0, NULL))) {
		err_set(&e, ERR_INTERNAL, "the stored problem does not parse");
		goto failed;
	}
	if (j->checkpoint)
		resume = json_loads(j->checkpoint, 0, NULL);
	if (job_run_init(&r.jr, k, canon, resume, &e) < 0)
		goto failed;
	fprintf(stderr, "crashpulsed: job %.12s (%s) %s\n", j->id, j->kind,
		resume ? "resumed from its checkpoint" : "started");
	res = job_run_go(&r.jr, &c, &e);
	flush(&r, 1);
	if (res) {
		text = json_dump_exact(res, JSON_COMPACT | JSON_ENCODE_ANY);
		status = JOB_DONE;
	} else if (is_stopping()) {
		/* Left 'running': the next start queues it again. */
		fprintf(stderr, "crashpulsed: job %.12s paused for shutdown\n", j->id);
		goto out;
	} else if (e.status == ERR_CANCELLED || r.cancel) {
		status = JOB_CANCELLED;
		etext = problem_text(&e, "job cancelled");
	} else {
		goto failed;
	}
	goto store;
failed:
	status = JOB_FAILED;
	etext = problem_text(&e, "job failed");
store:
	if (db_job_finish(d, j->id, status, text, etext, &e) < 0)
		fprintf(stderr, "crashpulsed: job %.12s: %s\n", j->id, e.msg);
	fprintf(stderr, "crashpulsed: job %.12s %s\n", j->id, db_job_statuses[status]);
out:
	free(r.progress);
	free(r.checkpoint);
	free(text);
	free(etext);
	json_decref(res);
	json_decref(resume);
	json_decref(canon);
	job_run_release(&r.jr);
}

static void *worker(void *arg)
{
	struct err e;
	struct db *d = db_thread(&e);
	(void)arg;
	if (!d) {
		fprintf(stderr, "crashpulsed: job worker: %s\n", e.msg);
		return NULL;
	}
	while (!is_stopping()) {
		struct db_job j;
		int rc = db_job_claim(d, &j, &e);
		if (rc == 1) {
			run_job(d, &j);
			db_job_release(&j);
			continue;
		}
		if (rc < 0)
			fprintf(stderr, "crashpulsed: job worker: %s\n", e.msg);
		/* Poll as well as wait: another process may queue jobs. */
		struct timespec until;
		clock_gettime(CLOCK_REALTIME, &until);
		until.tv_sec += 1;
		pthread_mutex_lock(&lock);
		if (!pending && !stopping)
			pthread_cond_timedwait(&cv, &lock, &until);
		pending = 0;
		pthread_mutex_unlock(&lock);
	}
	return NULL;
}

void jobs_notify(void)
{
	pthread_mutex_lock(&lock);
	pending = 1;
	pthread_cond_broadcast(&cv);
	pthread_mutex_unlock(&lock);
}

int jobs_start(int n, int sim_workers, struct err *e)
{
	struct db *d = db_thread(e);
	int k;
	if (!d || (k = db_job_requeue_running(d, e)) < 0)
		return -1;
	if (k > 0)
		fprintf(stderr, "crashpulsed: %d interrupted job(s) queued again\n", k);
	job_workers = sim_workers;
	api_jobs_notify = jobs_notify;
	threads = xcalloc(n > 0 ? n : 1, sizeof *threads);
	for (n_threads = 0; n_threads < n; n_threads++)
		if (pthread_create(&threads[n_threads], NULL, worker, NULL) != 0) {
			jobs_stop();
			return err_set(e, ERR_INTERNAL, "cannot start a job worker");
		}
	return 0;
}

void jobs_stop(void)
{
	pthread_mutex_lock(&lock);
	stopping = 1;
	pthread_cond_broadcast(&cv);
	pthread_mutex_unlock(&lock);
	for (int i = 0; i < n_threads; i++)
		pthread_join(threads[i], NULL);
	free(threads);
	threads = NULL;
	n_threads = 0;
}
