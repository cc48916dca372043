/*
 * cli.h - the `crashpulse` subcommands and their shared helpers.
 *
 * Exit codes (SPEC 6): 0 ok, 2 bad input, 1 failure.  JSON on stdout,
 * errors and progress on stderr.
 */
#ifndef CRASHPULSE_CLI_H
#define CRASHPULSE_CLI_H

#include <stddef.h>
#include <stdio.h>
#include <jansson.h>
#include "../common/err.h"
#include "../signal/rate.h"

/* 3: the run worked but found no feasible design (crashpulse optimize) */
enum { EXIT_OK = 0, EXIT_FAIL = 1, EXIT_BAD_INPUT = 2, EXIT_INFEASIBLE = 3,
       EXIT_INTERRUPTED = 130 };

/* Largest input document the CLI reads. */
#define CLI_MAX_INPUT (64u << 20)

int cmd_run(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_models(int argc, char **argv);
int cmd_calibrate(int argc, char **argv);
int cmd_sensitivity(int argc, char **argv);
int cmd_robustness(int argc, char **argv);
int cmd_optimize(int argc, char **argv);
/* Surrogate studies (cli/doe.c, SPEC 10). */
int cmd_doe(int argc, char **argv);
/* Export a design for another tool (cli/export.c: --lsdyna). */
int cmd_export(int argc, char **argv);
/* The HTML report of a result file (cli/report.c). */
int cmd_report(int argc, char **argv);
/* Measured tests (cli/signal.c, SPEC 9). */
int cmd_analyze(int argc, char **argv);
int cmd_filter(int argc, char **argv);
/* ISO/TS 18571 rating of a channel against a test's (cli/correlate.c). */
int cmd_correlate(int argc, char **argv);
/* Run job kind `kind` in this process on the problem named in argv (see
 * cli/calibrate.c): progress on stderr, Ctrl-C cancels, JSON on stdout. */
int cli_run_job(const char *kind, int argc, char **argv);

/* Sharded sweeps (SPEC 11, cli/shard.c, cli/merge.c). */
struct sweep;
struct executor;
/* `crashpulse shard WORKDIR K`: one Slurm array task. */
int cmd_shard(int argc, char **argv);
/* `crashpulse merge OUT...`: shard outputs joined in grid order. */
int cmd_merge(int argc, char **argv);
/* Points [start, end) of sw as JSON Lines into f on workers threads;
 * SIGINT/SIGTERM stop it.  The exit status (130 when interrupted). */
int cli_sweep_write(const struct sweep *sw, long start, long end, int workers,
		    FILE *f);
/* Run sw (parsed from spec) as a Slurm job array in x->work_dir and
 * write the merged lines to out_path (NULL: stdout).  An exit status. */
int cli_sweep_slurm(json_t *spec, const struct sweep *sw, const struct executor *x,
		    const char *out_path);
/* The executor flags (--executor, --work-dir, --shards, --partition,
 * --account, --time, --cpus-per-task) at argv[*i]: 1 taken (*i moved
 * past its value), 0 not one of them, -1 a bad value (printed). */
int cli_executor_option(int argc, char **argv, int *i, struct executor *x);

/* Read a whole file, or stdin for "-"; malloc'd, NUL-terminated.
 * NULL with e set (status 400) on error. */
char *cli_read_input(const char *path, size_t *len, struct err *e);
/* Read and parse a JSON document (bounded depth). */
json_t *cli_read_json(const char *path, struct err *e);
/* The CLI's test source (study/testref.h): a "test" reference is a path
 * (an ISO-MME folder, a .mme or a .csv file; a FIFO or a device refused),
 * read here before the parser sees its data; a stored test's id is
 * refused (no store).  Installed by main for every command. */
struct test_source;
extern const struct test_source cli_test_source;
/* Print "crashpulse: error: MSG" and return the exit code for e: 2 for
 * the client's fault (4xx), 130 for a cancel (Ctrl-C, printed as
 * "crashpulse: MSG"), else 1.  The one place statuses become exits. */
int cli_fail(const struct err *e);

/* cli/correlate.c: ISO/TS 18571 of one side's channel against a
 * reference's (SPEC 13), shared by `correlate` and `report --test`. */
struct sig_test;
/* A side: a test, a result .json or a two-column signal CSV (*signal 1). */
int cli_load_side(const char *path, struct sig_test *t, int *signal, struct err *e);
/* A result document's side (run again for its pulse when it has none). */
int cli_result_side(json_t *doc, struct sig_test *t, struct err *e);
/* Rate t[1] against the reference t[0] (t: two sides) (--channel sel, --cfc cfc: 0 none)
 * into out (free out->grid).  0, or -1 with e. */
int cli_rate_sides(struct sig_test *t, const int signal[2], const char *sel, int cfc,
		   struct sig_rating *out, struct err *e);
/* --cfc's value: 0, or -1 after saying why on stderr. */
int cli_parse_cfc(const char *arg, int *cfc);
/* Print a JSON value to stdout (exact numbers, pretty with indent 2 when
 * pretty, else one line), with a newline. */
void cli_print_json(const json_t *j, int pretty);
/* Number of online cores. */
int cli_cores(void);
/* Parse the value of --workers (1..64) into *out; on a bad value print
 * the error and return -1 (the caller exits with EXIT_BAD_INPUT). */
int cli_parse_workers(const char *arg, int *out);

/* Each validity check of a run on stderr, one line each. */
struct validity;
void cli_warn_validity(const struct validity *v);

/* Append the file at path to out.  0, or -1 (cannot read or write). */
int cli_copy_file(const char *path, FILE *out);

#endif
