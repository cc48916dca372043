/*
 * This file contains `crashpulse calibrate` and the CLI side of a job
 * kind (cli_run_job): validate the problem, run it in this process with
 * progress on stderr and Ctrl-C as cancellation, print the result.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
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
};

static void job_progress(struct job_ctx *c, const struct job_progress *p)
{
	struct cli_job *cj = c->ud;
	json_t *obj = p->snapshot ? json_object_get(p->snapshot, "objective") : NULL;

	fprintf(stderr, "%s%s: %ld/%ld evaluations  %.1f s", cj->tty ? "\r" : "",
		cj->kind, p->done, p->planned, p->elapsed_s);
	if (obj)
		fprintf(stderr, "  objective %.6g", json_number_value(obj));
	fputs(cj->tty ? "   " : "\n", stderr);
}

static int job_cancelled(struct job_ctx *c)
{
	(void)c;
	return cli_job_stop != 0;
}

static void job_checkpoint(struct job_ctx *c, json_t *state)
{
	(void)c, (void)state;
}

int cli_run_job(const char *kind, int argc, char **argv)
{
	const struct job_kind *k = job_kind_find(kind);
	const char *path = NULL, *out_path = NULL;
	int pretty = 0, quiet = 0, csv = 0, rc = EXIT_FAIL;
	struct err e;
	json_t *j = NULL, *canon = NULL, *res = NULL;

	err_clear(&e);
	if (!k) {
		err_set(&e, 500, "job kind '%s' is not registered", kind);
		return cli_fail(&e);
	}
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--pretty"))
			pretty = 1;
		else if (!strcmp(argv[i], "--csv"))
			csv = 1;
		else if (!strcmp(argv[i], "--quiet"))
			quiet = 1;
		else if (!strcmp(argv[i], "-o") && i + 1 < argc)
			out_path = argv[++i];
		else if (!path && (argv[i][0] != '-' || !strcmp(argv[i], "-")))
			path = argv[i];
		else {
			fprintf(stderr, "crashpulse: error: %s: unknown option '%s'\n",
				argv[0], argv[i]);
			return EXIT_BAD_INPUT;
		}
	}
	if (!path) {
		fprintf(stderr, "usage: crashpulse %s PROBLEM [--pretty] [--quiet] "
			"[--csv] [-o OUT.json]  (PROBLEM: a file, or - for stdin)\n",
			argv[0]);
		return EXIT_BAD_INPUT;
	}
	if (!(j = cli_read_json(path, &e)))
		return cli_fail(&e);
	if (!(canon = k->validate(j, &e))) {
		rc = cli_fail(&e);
		goto out;
	}
	struct cli_job cj = {.kind = kind, .tty = isatty(2)};
	struct job_ctx ctx = {
		.progress = quiet ? NULL : job_progress,
		.cancelled = job_cancelled,
		.checkpoint = job_checkpoint,
		.workers = cli_cores(),
		.ud = &cj,
	};
	struct sigaction sa = {.sa_handler = on_signal};
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	res = k->run(canon, &ctx, &e);
	if (!quiet && cj.tty)
		fputc('\n', stderr);
	if (!res) {
		rc = e.status == 499 ? 130 : cli_fail(&e);
		if (e.status == 499)
			fprintf(stderr, "crashpulse: %s\n", e.msg);
		goto out;
	}
	json_t *table = json_object_get(res, "table_csv");
	if (csv && !json_is_string(table)) {
		err_set(&e, 400, "'--csv': a %s result has no table", kind);
		rc = cli_fail(&e);
		goto out;
	}
	if (csv) {
		fputs(json_string_value(table), stdout);
	} else if (out_path) {
		char *t = json_dump_exact(res, JSON_INDENT(2));
		FILE *f = fopen(out_path, "w");
		if (!f || fputs(t, f) < 0 || fputc('\n', f) < 0 || fclose(f) != 0) {
			free(t);
			err_set(&e, 500, "cannot write '%s'", out_path);
			rc = cli_fail(&e);
			goto out;
		}
		free(t);
	} else {
		cli_print_json(res, pretty);
	}
	rc = fflush(stdout) == 0 ? EXIT_OK : EXIT_FAIL;
out:
	json_decref(j);
	json_decref(canon);
	json_decref(res);
	return rc;
}

int cmd_calibrate(int argc, char **argv)
{
	return cli_run_job("calibration", argc, argv);
}
