/*
 * This file contains `crashpulse optimize PROBLEM`: the "optimization" job
 * kind run in the foreground, with progress on stderr, the result as JSON
 * on stdout (or the front as CSV with --csv).  --checkpoint FILE keeps the
 * last checkpoint there and --resume continues from it, as the daemon's
 * job runner does after a restart.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "../api/optimization.h"
#include "../api/scenario.h"
#include "../api/surrogate.h"
#include "../api/job.h"
#include "../study/executor.h"

static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
	(void)sig;
	interrupted = 1;
}

struct cli_job {
	struct study_ctx c;
	struct job_run jr;
	int quiet;
	int surrogate;              /* a surrogate study: its stages are phases */
	const char *ckpt_path;
};

/* study/surrogate.c's stages: the design points, the optimum on the
 * surfaces, its verification */
static const char *const phases[] = { "design of experiments", "optimum on the surfaces",
				      "verifying the optimum" };

static void progress(void *ud, const struct study_progress *p)
{
	struct cli_job *j = ud;
	if (j->quiet)
		return;
	fprintf(stderr, "optimize:");
	if (p->n_stages > 1 && j->surrogate && p->stage >= 0 && p->stage < 3)
		fprintf(stderr, " %s (%d/%d) ", phases[p->stage], p->stage + 1, p->n_stages);
	else if (p->n_stages > 1)
		fprintf(stderr, " speed %d/%d ", p->stage + 1, p->n_stages);
	fprintf(stderr, " generation %d  evaluations %ld/%ld  %.1f s",
		p->generation, p->done, p->planned, p->elapsed_s);
	if (p->eta_s >= 0)
		fprintf(stderr, "  ETA %.0f s", p->eta_s);
	fputc('\n', stderr);
}

static int cancelled(void *ud)
{
	(void)ud;
	return interrupted;
}

/* The study's bytes kept as the daemon keeps them (api/job.h). */
static void checkpoint(void *ud, const void *bytes, size_t len)
{
	struct cli_job *j = ud;
	char tmp[4096];
	char *text;
	json_t *state;
	FILE *f;

	if (!j->ckpt_path)
		return;
	/* written aside and renamed: a kill mid-write leaves the last
	 * complete checkpoint */
	snprintf(tmp, sizeof(tmp), "%s.tmp", j->ckpt_path);
	f = fopen(tmp, "w");
	if (!f)
		return;
	state = job_checkpoint_json(&j->jr, bytes, len);
	text = json_dump_exact(state, 0);
	json_decref(state);
	fputs(text, f);
	free(text);
	if (fclose(f) == 0)
		rename(tmp, j->ckpt_path);
}

struct opt_args {
	const char *path;
	int csv, pretty, want_resume;
};

/* The command line into a and j; 0, or an exit code. */
static int parse_args(int argc, char **argv, struct opt_args *a,
		      struct cli_job *j)
{
	for (int i = 1; i < argc; i++) {
		int x = cli_executor_option(argc, argv, &i, &executor_default);
		if (x < 0)
			return EXIT_BAD_INPUT;
		if (x > 0)
			continue;
		if (!strcmp(argv[i], "--workers") && i + 1 < argc) {
			if (cli_parse_workers(argv[++i], &j->c.workers))
				return EXIT_BAD_INPUT;
		} else if (!strcmp(argv[i], "--csv")) {
			a->csv = 1;
		} else if (!strcmp(argv[i], "--pretty")) {
			a->pretty = 1;
		} else if (!strcmp(argv[i], "--quiet")) {
			j->quiet = 1;
		} else if (!strcmp(argv[i], "--checkpoint") && i + 1 < argc) {
			j->ckpt_path = argv[++i];
		} else if (!strcmp(argv[i], "--resume")) {
			a->want_resume = 1;
		} else if (!a->path && (argv[i][0] != '-' || !strcmp(argv[i], "-"))) {
			a->path = argv[i];
		} else {
			fprintf(stderr, "crashpulse: error: optimize: unknown option '%s'\n", argv[i]);
			return EXIT_BAD_INPUT;
		}
	}
	if (!a->path || (a->want_resume && !j->ckpt_path)) {
		fprintf(stderr, "usage: crashpulse optimize PROBLEM [--csv] [--workers N] "
			"[--pretty] [--quiet] [--checkpoint FILE [--resume]] [--executor "
			"local|slurm --work-dir DIR ...]\n");
		return EXIT_BAD_INPUT;
	}
	return 0;
}

/* 1 if one speed's result (its best, or its front) has a feasible point. */
static int speed_feasible(json_t *one)
{
	json_t *front = json_object_get(one, "front"), *p;
	size_t i;

	/* a point without the flag (a surrogate study's) counts as feasible */
	if (!front)
		return !json_is_false(json_object_get(json_object_get(one, "best"), "feasible"));
	json_array_foreach(front, i, p)
		if (!json_is_false(json_object_get(p, "feasible")))
			return 1;
	return 0;
}

/* Say which speeds found no feasible design; EXIT_INFEASIBLE if any. */
static int report_infeasible(json_t *res)
{
	json_t *speeds = json_object_get(res, "speeds"), *one;
	size_t i;
	int bad = 0;

	if (!speeds)
		return speed_feasible(res) ? EXIT_OK : (fprintf(stderr, "crashpulse: no "
			"feasible design: every point found violates a constraint or is an "
			"invalid run (see \"warnings\" of its scenario)\n"), EXIT_INFEASIBLE);
	json_array_foreach(speeds, i, one)
		if (!speed_feasible(one)) {
			fprintf(stderr, "crashpulse: no feasible design at %g km/h\n",
				json_number_value(json_object_get(one, "speed_kmh")));
			bad = 1;
		}
	return bad ? EXIT_INFEASIBLE : EXIT_OK;
}

static void print_result(json_t *res, const struct opt_args *a)
{
	if (a->csv) {
		char *t = optimization_result_csv(res);
		fputs(t, stdout);
		free(t);
	} else {
		cli_print_json(res, a->pretty);
	}
}

int cmd_optimize(int argc, char **argv)
{
	struct cli_job j;
	struct opt_args a;
	struct err e;
	const struct job_kind *k = &job_kind_optimization;
	json_t *body = NULL, *canon = NULL, *res = NULL, *resume = NULL;
	int rc;

	memset(&j, 0, sizeof(j));
	memset(&a, 0, sizeof(a));
	err_clear(&e);
	j.c.workers = cli_cores();
	executor_init(&executor_default);
	if ((rc = parse_args(argc, argv, &a, &j)))
		return rc;
	rc = EXIT_OK;
	body = cli_read_json(a.path, &e);
	if (!body)
		return cli_fail(&e);
	canon = k->validate(body, &e);
	if (!canon) {
		if (e.field[0])
			fprintf(stderr, "crashpulse: error: %s (field '%s')\n", e.msg, e.field);
		else
			fprintf(stderr, "crashpulse: error: %s\n", e.msg);
		rc = EXIT_BAD_INPUT;
		goto out;
	}
	/* the executor takes a surrogate study's design points (SPEC 11) */
	if (executor_default.kind == EXECUTOR_SLURM && (!surrogate_requested(canon) ||
						       !executor_default.work_dir[0])) {
		fprintf(stderr, "crashpulse: error: --executor slurm runs the design points "
			"of a surrogate study (\"strategy\": \"surrogate\") and needs "
			"--work-dir DIR\n");
		rc = EXIT_BAD_INPUT;
		goto out;
	}
	if (a.want_resume && access(j.ckpt_path, R_OK) == 0) {
		resume = cli_read_json(j.ckpt_path, &e);
		if (!resume)
			fprintf(stderr, "crashpulse: warning: ignoring checkpoint: %s\n", e.msg);
	}
	if (job_run_init(&j.jr, k, canon, resume, &e) < 0) {
		rc = cli_fail(&e);
		goto out;
	}
	j.surrogate = surrogate_requested(canon);
	j.c.progress = progress;
	j.c.cancelled = cancelled;
	j.c.checkpoint = checkpoint;
	j.c.ud = &j;
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	res = job_run_go(&j.jr, &j.c, &e);
	if (!res) {
		/* interrupted is a failure, not bad input (ERR_CANCELLED is 4xx) */
		rc = e.status == ERR_CANCELLED ? (fprintf(stderr, "crashpulse: error: %s%s\n", e.msg,
						j.ckpt_path ? " (--resume continues)" : ""),
					EXIT_FAIL) : cli_fail(&e);
		goto out;
	}
	print_result(res, &a);
	rc = report_infeasible(res);
out:
	json_decref(body);
	json_decref(canon);
	json_decref(res);
	json_decref(resume);
	job_run_release(&j.jr);
	return rc;
}
