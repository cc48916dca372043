/*
 * This file contains the Slurm side of the CLI (SPEC 11): the executor
 * flags, `crashpulse sweep --executor slurm` (write the work folder,
 * drive the job array, join the shard outputs in grid order) and
 * `crashpulse shard WORKDIR K`, the command every array task runs: a
 * sweep's grid points, or a design's points (the built-in model or an
 * external solver's runs, api/surrogate_slurm.h), as WORKDIR/kind says.
 *
 * A shard's output is written to out/K.jsonl.part and renamed to
 * out/K.jsonl only once complete: the executor takes a file there as a
 * finished shard, and a task killed half-way leaves none.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"
#include "../common/file.h"
#include "../api/sweep.h"
#include "../api/surrogate_slurm.h"
#include "../study/executor.h"
#include "../common/clock.h"

static int copy_opt(const char *v, char *dst, size_t cap, const char *flag)
{
	if (strlen(v) >= cap) {
		fprintf(stderr, "crashpulse: error: '%s' is too long\n", flag);
		return -1;
	}
	snprintf(dst, cap, "%s", v);
	return 1;
}

int cli_executor_option(int argc, char **argv, int *i, struct executor *x)
{
	const char *f = argv[*i];
	struct err e;

	if (*i + 1 >= argc)
		return 0;
	if (!strcmp(f, "--executor")) {
		if (executor_set_kind(x, argv[++*i], &e) < 0) {
			fprintf(stderr, "crashpulse: error: %s\n", e.msg);
			return -1;
		}
		return 1;
	}
	if (!strcmp(f, "--work-dir"))
		return copy_opt(argv[++*i], x->work_dir, sizeof x->work_dir, f);
	if (!strcmp(f, "--partition"))
		return copy_opt(argv[++*i], x->slurm.partition, sizeof x->slurm.partition, f);
	if (!strcmp(f, "--account"))
		return copy_opt(argv[++*i], x->slurm.account, sizeof x->slurm.account, f);
	if (!strcmp(f, "--time"))
		return copy_opt(argv[++*i], x->slurm.time, sizeof x->slurm.time, f);
	if (!strcmp(f, "--shards") || !strcmp(f, "--cpus-per-task")) {
		char *end;
		long v = strtol(argv[++*i], &end, 10);
		if (*end || v < 1 || v > 1000) {
			fprintf(stderr, "crashpulse: error: '%s' must be 1..1000\n", f);
			return -1;
		}
		*(f[2] == 's' ? &x->shards : &x->slurm.cpus) = (int)v;
		return 1;
	}
	return 0;
}

/* ---- the CLI's executor runner ---- */

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

struct runner {
	char state_path[PATH_MAX + 16];
	int tty;
};

static void progress(void *ud, const struct study_progress *p)
{
	struct runner *r = ud;
	if (r->tty)
		fprintf(stderr, "\rslurm: %ld/%ld shards done  %.0f s   ", p->done,
			p->planned, p->elapsed_s);
}

static int cancelled(void *ud)
{
	(void)ud;
	return stop;
}

/* The array id in WORKDIR/state, so a CLI run killed mid-array and run
 * again polls the same array instead of submitting another. */
static void checkpoint(void *ud, const void *state, size_t len)
{
	struct runner *r = ud;
	char tmp[PATH_MAX + 32];
	snprintf(tmp, sizeof tmp, "%s.part", r->state_path);
	FILE *f = fopen(tmp, "wb");
	if (f && fwrite(state, 1, len, f) == len && fclose(f) == 0)
		rename(tmp, r->state_path);
	else if (f)
		fclose(f);
}

/* 1 if the folder's spec.json is spec (a run to resume, not another's). */
static int same_spec(json_t *spec, const char *dir)
{
	char path[PATH_MAX + 16];
	snprintf(path, sizeof path, "%s/spec.json", dir);
	json_t *old = json_load_file(path, 0, NULL);
	int same = old && json_equal(old, spec);
	json_decref(old);
	return same;
}

/* The state of an interrupted run in the folder, or NULL. */
static unsigned char *read_state(const char *path, size_t *len)
{
	size_t n;
	struct err e;
	if (access(path, R_OK) != 0)
		return NULL;
	char *s = cli_read_input(path, &n, &e);
	*len = n;
	return (unsigned char *)s;
}

/* The shard outputs joined in grid order into out_path (stdout: NULL). */
struct join {
	struct runner *r;
	const char *out_path;
	FILE *out;
};

static int join_begin(void *ud, struct err *e)
{
	struct join *j = ud;
	if (j->r->tty)
		fputc('\n', stderr);
	const char *why = "";
	j->out = j->out_path ? file_create_regular(j->out_path, &why) : stdout;
	return j->out ? 0 : err_set(e, ERR_BAD_INPUT, "cannot write the output '%s': %s",
				    j->out_path, why);
}

static int join_line(void *ud, int k, const char *line, size_t len, struct err *e)
{
	struct join *j = ud;
	(void)k;
	if (fwrite(line, 1, len, j->out) != len)
		return err_set(e, ERR_INTERNAL, "cannot join the shard outputs");
	return 0;
}

int cli_sweep_slurm(json_t *spec, const struct sweep *sw, const struct executor *x,
		    const char *out_path)
{
	struct runner r = {.tty = isatty(2)};
	struct join j = {.r = &r, .out_path = out_path};
	struct executor_reader rd = {.begin = join_begin, .line = join_line, .ud = &j};
	struct sigaction sa = {.sa_handler = on_signal};
	struct err e;
	int n = executor_shards(x, sw->total), rc = EXIT_OK;
	size_t len = 0;

	err_clear(&e);
	snprintf(r.state_path, sizeof r.state_path, "%s/state", x->work_dir);
	unsigned char *resume = read_state(r.state_path, &len);
	if (resume && !same_spec(spec, x->work_dir)) {
		free(resume);
		err_set(&e, ERR_BAD_INPUT, "the work folder '%s' holds an unfinished run of another "
			"spec: give a fresh --work-dir (or remove its 'state')", x->work_dir);
		return cli_fail(&e);
	}
	struct study_ctx ctx = {.progress = progress, .cancelled = cancelled,
				.checkpoint = checkpoint, .resume = resume,
				.resume_len = len, .workers = 1, .ud = &r};
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	double t0 = clock_mono_s();
	char *text = json_dumps(spec, JSON_COMPACT);
	int run = executor_run_folder(x, text, n, &ctx, &rd, &e);
	free(text);
	free(resume);
	if (run < 0 && !j.out) {
		if (e.status == ERR_CANCELLED) {
			fprintf(stderr, "\nslurm: %s\n", e.msg);
			return EXIT_INTERRUPTED;
		}
		return cli_fail(&e);
	}
	if (run < 0)
		rc = cli_fail(&e);
	if ((out_path ? fclose(j.out) : fflush(j.out)) != 0 && rc == EXIT_OK)
		rc = cli_fail(&(struct err){.status = ERR_INTERNAL, .msg = "write error"});
	fprintf(stderr, "slurm: %ld runs in %d shards, %.2f s\n", sw->total, n,
		clock_mono_s() - t0);
	unlink(r.state_path);
	return rc;
}

/* ---- crashpulse shard WORKDIR K ---- */

/* WORKDIR/shards: the number of shards. */
static int read_shards(const char *dir, struct err *e)
{
	char path[PATH_MAX + 16];
	int n = 0;
	snprintf(path, sizeof path, "%s/shards", dir);
	const char *why;
	FILE *f = file_open_regular(path, &why);
	if (!f || fscanf(f, "%d", &n) != 1 || n < 1) {
		if (f)
			fclose(f);
		return err_set(e, ERR_BAD_INPUT, "'%s' is missing or bad", path);
	}
	fclose(f);
	return n;
}

/* Workers of a task: the CPUs Slurm gave it, else every core. */
static int task_workers(void)
{
	const char *c = getenv("SLURM_CPUS_PER_TASK");
	int n = c ? atoi(c) : 0;
	return n >= 1 && n <= 64 ? n : cli_cores();
}

static int put_line(void *ud, const char *line, size_t len)
{
	return fwrite(line, 1, len, ud) == len ? 0 : -1;
}

/* The shard's lines into path.part, renamed to path once complete. */
static int write_shard(const char *dir, int k, int n, json_t *spec,
		       const struct sweep *sw, struct err *e)
{
	char part[PATH_MAX + 48], final[PATH_MAX + 32];
	long start = 0, stop_at = 0;
	int rc;

	executor_shard_path(dir, k, final, sizeof final);
	snprintf(part, sizeof part, "%s.part", final);
	FILE *f = fopen(part, "w");
	if (!f)
		return cli_fail(&(struct err){.status = ERR_INTERNAL, .msg = "cannot write the shard output"});
	if (sw) {
		sweep_shard_range(sw->total, k, n, &start, &stop_at);
		rc = cli_sweep_write(sw, start, stop_at, task_workers(), f);
	} else {
		rc = surrogate_shard_write(spec, k, n, task_workers(), put_line, f, e) < 0 ?
		     cli_fail(e) : EXIT_OK;
	}
	if (fflush(f) != 0 || fsync(fileno(f)) != 0)
		rc = EXIT_FAIL;
	fclose(f);
	if (rc == EXIT_OK && rename(part, final) != 0)
		rc = EXIT_FAIL;
	if (sw)
		fprintf(stderr, "shard %d/%d: runs %ld..%ld %s\n", k, n, start,
			stop_at - 1, rc == EXIT_OK ? "done" : "failed");
	else
		fprintf(stderr, "shard %d/%d: design points %s\n", k, n,
			rc == EXIT_OK ? "done" : "failed");
	return rc;
}

int cmd_shard(int argc, char **argv)
{
	char path[PATH_MAX + 48], *end;
	struct sweep sw;
	struct err e;
	int n, kind, rc;

	memset(&sw, 0, sizeof sw);
	err_clear(&e);
	if (argc != 3 || strtol(argv[2], &end, 10) < 0 || *end || end == argv[2]) {
		fprintf(stderr, "usage: crashpulse shard WORKDIR K   (one task of a Slurm array)\n");
		return EXIT_BAD_INPUT;
	}
	int k = atoi(argv[2]);
	if ((n = read_shards(argv[1], &e)) < 0 || (kind = executor_work_kind(argv[1], &e)) < 0)
		return cli_fail(&e);
	if (k >= n)
		return cli_fail(&(struct err){.status = ERR_BAD_INPUT, .msg = "K is past the last shard"});
	snprintf(path, sizeof path, "%s/spec.json", argv[1]);
	json_t *j = cli_read_json(path, &e);
	if (!j || (kind == WORK_SWEEP && sweep_from_any(j, SWEEP_MAX_POINTS, &sw, &e) < 0)) {
		json_decref(j);
		sweep_release(&sw);
		return cli_fail(&e);
	}
	/* an external solver's runs: the gate (CRASHPULSE_ALLOW_EXTERNAL) is
	 * checked again here, by the problem's parse */
	rc = write_shard(argv[1], k, n, j, kind == WORK_SWEEP ? &sw : NULL, &e);
	json_decref(j);
	sweep_release(&sw);
	return rc;
}
