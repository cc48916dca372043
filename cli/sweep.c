/*
 * This file contains `crashpulse sweep`: a grid of runs on a thread pool,
 * streamed as JSON Lines in grid order, with progress on stderr when it is
 * a terminal, and resumable after an interrupt (-o FILE --resume keeps the
 * complete lines already written and continues after them).  `--shard
 * K/N` runs only the K-th of N contiguous slices of the grid (SPEC 11);
 * `--executor slurm` hands the slices to a Slurm job array (cli/shard.c).
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "../common/file.h"
#include "../api/sweep.h"
#include "../study/executor.h"
#include "../common/clock.h"

static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
	(void)sig;
	interrupted = 1;
}

struct out {
	FILE *f;
	int tty;
	double t0, last;
	long start, end;        /* the points to run: [start, end) */
};

static int emit(void *ud, long idx, void *item)
{
	struct out *o = ud;
	(void)idx;
	if (fputs(item, o->f) < 0 || fputc('\n', o->f) < 0)
		return 1;
	return 0;
}

static void progress(void *ud, const struct study_progress *p)
{
	struct out *o = ud;
	double now = clock_mono_s();

	if (!o->tty || (now - o->last < 0.2 && p->done < p->planned))
		return;
	o->last = now;
	double el = p->elapsed_s, rate = el > 0 ? (p->done - o->start) / el : 0;
	double eta = p->eta_s > 0 ? p->eta_s : 0;
	fprintf(stderr, "\rsweep: %ld/%ld runs  %.0f runs/s  ETA %d:%02d   ",
		p->done, p->planned, rate, (int)eta / 60, (int)eta % 60);
	if (p->done == p->planned)
		fputc('\n', stderr);
}

static int cancelled(void *ud)
{
	(void)ud;
	return interrupted;
}

/* Count the complete, in-order lines of a previous run (its first index
 * first) and cut off a partial last line.  Returns the index to continue
 * from, -1 on error. */
static long resume_point(const char *path, long first, struct err *e)
{
	const char *why = "";
	FILE *f = NULL;
	char *line = NULL;
	size_t cap = 0;
	long n = first, good_end = 0;
	ssize_t len;

	if (access(path, F_OK) != 0)
		return first; /* nothing to resume */
	if (file_kind(path, &why) != 'f')
		return err_set(e, ERR_BAD_INPUT, "--resume '%s': %s", path,
			       why[0] ? why : "is a folder");
	if (!(f = fopen(path, "r+")))
		return first;
	while ((len = getline(&line, &cap, f)) > 0) {
		json_error_t je;
		json_t *j;
		if (line[len - 1] != '\n')
			break;
		j = json_loads(line, 0, &je);
		json_t *ix = j ? json_object_get(j, "index") : NULL;
		int ok = json_is_integer(ix) && json_integer_value(ix) == n;
		json_decref(j);
		if (!ok)
			break;
		n++;
		good_end = ftell(f);
	}
	free(line);
	if (ftruncate(fileno(f), good_end) != 0) {
		fclose(f);
		err_set(e, ERR_INTERNAL, "cannot truncate '%s' for resuming", path);
		return -1;
	}
	fclose(f);
	return n;
}

struct args {
	const char *path, *out_path;
	int workers, resume;
	int shard_k, shard_n;   /* --shard K/N; shard_n 0: the whole grid */
	struct executor x;
};

/* --shard K/N with 0 <= K < N. */
static int parse_shard(const char *v, struct args *a)
{
	char *end;
	long k = strtol(v, &end, 10), n = -1;
	if (end != v && *end == '/')
		n = strtol(end + 1, &end, 10);
	if (*end || n < 1 || n > 100000 || k < 0 || k >= n) {
		fprintf(stderr, "crashpulse: error: '--shard' must be K/N with 0 <= K < N, "
			"got '%s'\n", v);
		return -1;
	}
	a->shard_k = (int)k;
	a->shard_n = (int)n;
	return 0;
}

/* The executor's options (cli_executor_option); 1 taken, 0 not one. */
static int parse_one(int argc, char **argv, int *i, struct args *a)
{
	if (!strcmp(argv[*i], "--workers") && *i + 1 < argc)
		return cli_parse_workers(argv[++*i], &a->workers) ? -1 : 1;
	if (!strcmp(argv[*i], "-o") && *i + 1 < argc) {
		a->out_path = argv[++*i];
		return 1;
	}
	if (!strcmp(argv[*i], "--resume")) {
		a->resume = 1;
		return 1;
	}
	if (!strcmp(argv[*i], "--shard") && *i + 1 < argc)
		return parse_shard(argv[++*i], a) ? -1 : 1;
	return cli_executor_option(argc, argv, i, &a->x);
}

/* 0 ok, -1 after printing the usage error. */
static int parse_args(int argc, char **argv, struct args *a)
{
	*a = (struct args){.workers = cli_cores()};
	executor_init(&a->x);
	for (int i = 1; i < argc; i++) {
		int r = parse_one(argc, argv, &i, a);
		if (r < 0)
			return -1;
		if (r > 0)
			continue;
		if (!a->path && (argv[i][0] != '-' || !strcmp(argv[i], "-"))) {
			a->path = argv[i];
		} else {
			fprintf(stderr, "crashpulse: error: sweep: unknown option '%s'\n", argv[i]);
			return -1;
		}
	}
	if (!a->path) {
		fprintf(stderr, "usage: crashpulse sweep SPEC [-o OUT.jsonl [--resume]] [--workers N]"
			" [--shard K/N] [--executor local|slurm --work-dir DIR [--shards N]"
			" [--partition P] [--account A] [--time T] [--cpus-per-task C]]\n");
		return -1;
	}
	if (a->resume && !a->out_path) {
		fprintf(stderr, "crashpulse: error: '--resume' needs '-o FILE'\n");
		return -1;
	}
	if (a->x.kind == EXECUTOR_SLURM && (!a->x.work_dir[0] || a->shard_n || a->resume)) {
		fprintf(stderr, "crashpulse: error: '--executor slurm' needs '--work-dir DIR' "
			"(a folder every node shares) and takes neither '--shard' nor '--resume'\n");
		return -1;
	}
	return 0;
}

/* Run the points after o->start into o->f and say how it ended: the exit
 * status (130 when interrupted: the output is a prefix to resume from). */
static int run(const struct sweep *sw, const struct args *a, struct out *o)
{
	struct sweep_sink sink = {.encode = sweep_line_text, .emit = emit, .ud = o};
	struct study_ctx ctx = {.progress = progress, .cancelled = cancelled,
				.workers = a->workers, .ud = o};
	struct sigaction sa = {.sa_handler = on_signal};
	const char *out_path = a->out_path;
	struct err e;
	long n = 0;

	err_clear(&e);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	if (a->resume && o->start)
		fprintf(stderr, "sweep: resuming after %ld of %ld runs\n", o->start, sw->total);
	if (o->start < o->end)
		sweep_run_range(sw, o->start, o->end, &sink, &ctx, &n, &e);
	long done = o->start + n;
	if (fflush(o->f) != 0 || ferror(o->f)) {
		err_set(&e, ERR_INTERNAL, "write error on %s", out_path ? out_path : "stdout");
		return cli_fail(&e);
	}
	if (interrupted || done < o->end) {
		fprintf(stderr, "\nsweep: interrupted after %ld of %ld runs%s%s%s\n", done,
			o->end, out_path ? "; continue with: crashpulse sweep SPEC -o " : "",
			out_path ? out_path : "", out_path ? " --resume" : "");
		return EXIT_INTERRUPTED;
	}
	if (o->tty)
		fprintf(stderr, "sweep: %ld runs in %.2f s\n", o->end - o->start,
			clock_mono_s() - o->t0);
	return EXIT_OK;
}

int cli_sweep_write(const struct sweep *sw, long start, long end, int workers,
		    FILE *f)
{
	struct args a = {.workers = workers};
	struct out o = {.f = f, .tty = isatty(2), .t0 = clock_mono_s(), .start = start,
			.end = end};
	return run(sw, &a, &o);
}

int cmd_sweep(int argc, char **argv)
{
	struct args a;
	struct err e;
	struct sweep sw;
	struct out o = {0};
	json_t *j;
	int rc;

	err_clear(&e);
	if (parse_args(argc, argv, &a))
		return EXIT_BAD_INPUT;
	if (!(j = cli_read_json(a.path, &e)))
		return cli_fail(&e);
	rc = sweep_from_any(j, SWEEP_MAX_POINTS, &sw, &e);
	if (rc == 0 && a.x.kind == EXECUTOR_SLURM) {
		rc = cli_sweep_slurm(j, &sw, &a.x, a.out_path);
		json_decref(j);
		sweep_release(&sw);
		return rc;
	}
	json_decref(j);
	o.end = sw.total;
	if (rc == 0 && a.shard_n)
		sweep_shard_range(sw.total, a.shard_k, a.shard_n, &o.start, &o.end);
	if (rc == 0 && a.resume && (o.start = resume_point(a.out_path, o.start, &e)) < 0)
		rc = -1;
	const char *why = "";
	if (rc == 0 && !(o.f = !a.out_path ? stdout : a.resume ? fopen(a.out_path, "a")
			       : file_create_regular(a.out_path, &why)))
		rc = err_set(&e, ERR_BAD_INPUT, "cannot write '%s'%s%s", a.out_path,
			     why[0] ? ": " : "", why);
	if (rc) {
		sweep_release(&sw);
		return cli_fail(&e);
	}
	o.tty = isatty(2);
	o.t0 = clock_mono_s();
	rc = run(&sw, &a, &o);
	if (a.out_path)
		fclose(o.f);
	sweep_release(&sw);
	return rc;
}
