/*
 * This file contains `crashpulse calibrate` and the CLI side of a job
 * kind (cli_run_job): validate the problem, run it in this process with
 * progress on stderr, Ctrl-C as cancellation (exit 130) and --workers
 * threads (default: the online cores), print the result.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "../common/file.h"
#include "../api/job.h"
#include "../api/scenario.h"

static volatile sig_atomic_t cli_job_stop;

static void on_signal(int sig)
{
	(void)sig;
	cli_job_stop = 1;
}

struct cli_job {
	const char *kind;
	int tty;
	struct job_run jr;
};

static void job_progress(void *ud, const struct study_progress *p)
{
	struct cli_job *cj = ud;
	json_t *snap = job_run_snapshot(&cj->jr, p->snapshot);
	json_t *obj = json_object_get(snap, "objective");

	fprintf(stderr, "%s%s: %ld/%ld evaluations  %.1f s", cj->tty ? "\r" : "",
		cj->kind, p->done, p->planned, p->elapsed_s);
	if (obj)
		fprintf(stderr, "  objective %.6g", json_number_value(obj));
	fputs(cj->tty ? "   " : "\n", stderr);
	json_decref(snap);
}

static int job_cancelled(void *ud)
{
	(void)ud;
	return cli_job_stop != 0;
}

struct job_args {
	const char *path, *out_path;
	int pretty, quiet, csv, workers;
};

/* The options of cli_run_job; 0, or an exit code (usage printed). */
static int job_args_parse(int argc, char **argv, struct job_args *a)
{
	memset(a, 0, sizeof(*a));
	a->workers = cli_cores();
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--pretty"))
			a->pretty = 1;
		else if (!strcmp(argv[i], "--csv"))
			a->csv = 1;
		else if (!strcmp(argv[i], "--quiet"))
			a->quiet = 1;
		else if (!strcmp(argv[i], "-o") && i + 1 < argc)
			a->out_path = argv[++i];
		else if (!strcmp(argv[i], "--workers") && i + 1 < argc) {
			if (cli_parse_workers(argv[++i], &a->workers))
				return EXIT_BAD_INPUT;
		} else if (!a->path && (argv[i][0] != '-' || !strcmp(argv[i], "-")))
			a->path = argv[i];
		else {
			fprintf(stderr, "crashpulse: error: %s: unknown option '%s'\n",
				argv[0], argv[i]);
			return EXIT_BAD_INPUT;
		}
	}
	if (!a->path) {
		fprintf(stderr, "usage: crashpulse %s PROBLEM [--pretty] [--quiet] "
			"[--csv] [--workers N] [-o OUT.json]  (PROBLEM: a file, or - "
			"for stdin)\n", argv[0]);
		return EXIT_BAD_INPUT;
	}
	return 0;
}

/* The result: its CSV table (--csv), a file (-o) or stdout.  An exit code. */
static int job_write(const char *kind, json_t *res, const struct job_args *a)
{
	json_t *table = json_object_get(res, "table_csv");
	struct err e;

	err_clear(&e);
	if (a->csv && !json_is_string(table)) {
		err_set(&e, ERR_BAD_INPUT, "'--csv': a %s result has no table", kind);
		return cli_fail(&e);
	}
	if (a->csv) {
		fputs(json_string_value(table), stdout);
	} else if (a->out_path) {
		char *t = json_dump_exact(res, JSON_INDENT(2));
		const char *why = "";
		FILE *f = file_create_regular(a->out_path, &why);
		int bad = !f || fputs(t, f) < 0 || fputc('\n', f) < 0;
		free(t);
		if (!f) {
			err_set(&e, ERR_INTERNAL, "cannot write '%s': %s", a->out_path, why);
			return cli_fail(&e);
		}
		if (fclose(f) != 0 || bad) {
			err_set(&e, ERR_INTERNAL, "cannot write '%s'", a->out_path);
			return cli_fail(&e);
		}
	} else {
		cli_print_json(res, a->pretty);
	}
	return fflush(stdout) == 0 ? EXIT_OK : EXIT_FAIL;
}

int cli_run_job(const char *kind, int argc, char **argv)
{
	const struct job_kind *k = job_kind_find(kind);
	struct job_args a;
	int rc;
	struct err e;
	json_t *j = NULL, *canon = NULL, *res = NULL;
	struct cli_job cj = {.kind = kind, .tty = isatty(2)};

	err_clear(&e);
	if (!k) {
		err_set(&e, ERR_INTERNAL, "job kind '%s' is not registered", kind);
		return cli_fail(&e);
	}
	if ((rc = job_args_parse(argc, argv, &a)))
		return rc;
	if (!(j = cli_read_json(a.path, &e)))
		return cli_fail(&e);
	if (!(canon = k->validate(j, &e))) {
		rc = cli_fail(&e);
		goto out;
	}
	if (job_run_init(&cj.jr, k, canon, NULL, &e) < 0) {
		rc = cli_fail(&e);
		goto out;
	}
	struct study_ctx ctx = {
		.progress = a.quiet ? NULL : job_progress,
		.cancelled = job_cancelled,
		.workers = a.workers,
		.ud = &cj,
	};
	struct sigaction sa = {.sa_handler = on_signal};
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	res = job_run_go(&cj.jr, &ctx, &e);
	if (!a.quiet && cj.tty)
		fputc('\n', stderr);
	if (!res) {
		rc = cli_fail(&e);
		goto out;
	}
	rc = job_write(kind, res, &a);
out:
	json_decref(j);
	json_decref(canon);
	json_decref(res);
	job_run_release(&cj.jr);
	return rc;
}

int cmd_calibrate(int argc, char **argv)
{
	return cli_run_job("calibration", argc, argv);
}
