/*
 * This file contains `crashpulse doe PROBLEM`: the design of experiments
 * of a surrogate problem (SPEC 10) evaluated and fitted in this process,
 * printed as {"design", "responses", "d_efficiency", "fit"}; progress on
 * stderr (one line per design point), Ctrl-C cancels.  With
 * --executor slurm the design points run as one Slurm job array
 * (api/surrogate_slurm.h; Ctrl-C scancels it).  The problem's own
 * external solver may run: the user named the command on their own
 * machine (api/surrogate.c).
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "../api/job.h"
#include "../api/optimization.h"
#include "../study/executor.h"

static volatile sig_atomic_t doe_stop;

static void on_signal(int sig)
{
	(void)sig;
	doe_stop = 1;
}

static void progress(void *ud, const struct study_progress *p)
{
	(void)ud;
	fprintf(stderr, "doe: %ld/%ld points  %.1f s\n", p->done, p->planned,
		p->elapsed_s);
}

static int cancelled(void *ud)
{
	(void)ud;
	return doe_stop != 0;
}

struct doe_args {
	const char *path;
	int pretty, quiet, workers;
};

static int parse_args(int argc, char **argv, struct doe_args *a)
{
	for (int i = 1; i < argc; i++) {
		int x = cli_executor_option(argc, argv, &i, &executor_default);
		if (x < 0)
			return EXIT_BAD_INPUT;
		if (x > 0)
			continue;
		if (!strcmp(argv[i], "--pretty")) {
			a->pretty = 1;
		} else if (!strcmp(argv[i], "--quiet")) {
			a->quiet = 1;
		} else if (!strcmp(argv[i], "--workers") && i + 1 < argc) {
			if (cli_parse_workers(argv[++i], &a->workers))
				return EXIT_BAD_INPUT;
		} else if (!a->path && (argv[i][0] != '-' || !strcmp(argv[i], "-"))) {
			a->path = argv[i];
		} else {
			fprintf(stderr, "crashpulse: error: doe: unknown option "
				"'%s'\n", argv[i]);
			return EXIT_BAD_INPUT;
		}
	}
	if (!a->path) {
		fprintf(stderr, "usage: crashpulse doe PROBLEM [--workers N] "
			"[--pretty] [--quiet] [--executor local|slurm --work-dir DIR "
			"[--shards N] ...]\n");
		return EXIT_BAD_INPUT;
	}
	if (executor_default.kind == EXECUTOR_SLURM && !executor_default.work_dir[0]) {
		fprintf(stderr, "crashpulse: error: --executor slurm needs --work-dir DIR "
			"(a folder every node sees at the same path)\n");
		return EXIT_BAD_INPUT;
	}
	return 0;
}

int cmd_doe(int argc, char **argv)
{
	struct doe_args a = {NULL, 0, 0, cli_cores()};
	struct study_ctx ctx;
	struct job_run jr = {0};
	struct err e;
	json_t *body = NULL, *canon = NULL, *res = NULL;
	int rc;

	err_clear(&e);
	executor_init(&executor_default);
	if ((rc = parse_args(argc, argv, &a)))
		return rc;
	setenv("CRASHPULSE_ALLOW_EXTERNAL", "1", 0);
	if (!(body = cli_read_json(a.path, &e)))
		return cli_fail(&e);
	if (!(canon = job_kind_doe.validate(body, &e))) {
		rc = cli_fail(&e);
		goto out;
	}
	memset(&ctx, 0, sizeof(ctx));
	ctx.progress = a.quiet ? NULL : progress;
	ctx.cancelled = cancelled;
	ctx.workers = a.workers;
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	if (job_run_init(&jr, &job_kind_doe, canon, NULL, &e) < 0) {
		rc = cli_fail(&e);
		goto out;
	}
	if (!(res = job_run_go(&jr, &ctx, &e))) {
		rc = e.status == ERR_CANCELLED ? (fprintf(stderr, "crashpulse: "
			"error: %s\n", e.msg), EXIT_FAIL) : cli_fail(&e);
		goto out;
	}
	cli_print_json(res, a.pretty);
	rc = fflush(stdout) == 0 ? EXIT_OK : EXIT_FAIL;
out:
	json_decref(body);
	json_decref(canon);
	json_decref(res);
	job_run_release(&jr);
	return rc;
}
