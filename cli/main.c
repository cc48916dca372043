/*
 * crashpulse - the command-line tool: one table of subcommands.
 */
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "../api/scenario.h"

static const struct command {
	const char *name;
	int (*fn)(int argc, char **argv);
	const char *usage;
} commands[] = {
	{"run", cmd_run, "run SCENARIO [--csv] [--pretty]   one simulation (file or - for stdin)"},
	{"sweep", cmd_sweep, "sweep SPEC [-o OUT.jsonl [--resume]] [--workers N] [--shard K/N] [--executor local|slurm --work-dir DIR [--shards N] [--partition P] [--account A] [--time T] [--cpus-per-task C]]   grid of runs, JSON Lines"},
	{"shard", cmd_shard, "shard WORKDIR K   one task of a Slurm job array (written by sweep --executor slurm)"},
	{"merge", cmd_merge, "merge [-o OUT.jsonl] [--db FILE --spec SPEC] SHARD.jsonl... | merge --canonical SPEC   join sweep --shard K/N outputs in grid order (--db: as a finished job in a daemon's store; --canonical: the job's problem to shard)"},
	{"models", cmd_models, "models [--pretty]   models, parameters, defaults, units, ranges"},
	{"calibrate", cmd_calibrate, "calibrate PROBLEM [-o OUT.json] [--pretty]   fit model parameters to published responses"},
	{"robustness", cmd_robustness, "robustness PROBLEM [-o OUT.json] [--pretty]   scattered inputs: statistics, P(exceedance), Sobol indices"},
	{"sensitivity", cmd_sensitivity, "sensitivity STUDY [-o OUT.json] [--pretty]   each design factor +-15 % in 5 % steps"},
	{"optimize", cmd_optimize, "optimize PROBLEM [--csv] [--workers N] [--pretty] [--checkpoint FILE [--resume]] [--executor local|slurm --work-dir DIR ...]   optimisation (sqp, ga, hybrid, weighted, de, nsga2; slurm: a surrogate study's design points)"},
	{"doe", cmd_doe, "doe PROBLEM [--workers N] [--pretty] [--quiet] [--executor local|slurm --work-dir DIR [--shards N] ...]   design of experiments and response surfaces of a surrogate problem"},
	{"export", cmd_export, "export RESULT (--lsdyna FILE | --isomme DIR)   the add-on absorbers as LS-DYNA keyword cards, or the run as an ISO-MME test"},
	{"report", cmd_report, "report RESULT [--test TEST [--channel SEL] [--cfc N]] > REPORT.html   a printable HTML report of a result (file or - for stdin); --test: with its ISO/TS 18571 rating against the test"},
	{"analyze", cmd_analyze, "analyze TEST [--vehicle SEL] [--head SEL] [--speed-kmh V] [--pretty]   figures of a measured test (ISO-MME folder, .mme, .csv or - )"},
	{"correlate", cmd_correlate, "correlate REFERENCE EVALUATED [--channel SEL] [--cfc N] [--pretty]   ISO/TS 18571 rating (corridor, phase, magnitude, slope) of a result's, a test's or a time_s,value CSV's channel against a reference"},
	{"filter", cmd_filter, "filter TEST --channel SEL --cfc N [--csv] [--unit U] [--pretty]   one channel filtered by SAE J211 CFC 60/180/600/1000"},
	{NULL, NULL, NULL},
};

static int usage(FILE *f)
{
	fprintf(f, "crashpulse %s - crash pulse simulation for adaptive crash energy management\n\n"
		"usage: crashpulse COMMAND [ARGS]\n", CRASHPULSE_VERSION);
	for (const struct command *c = commands; c->name; c++)
		fprintf(f, "  crashpulse %s\n", c->usage);
	fprintf(f, "\nexit status: 0 ok, 1 failure, 2 bad input, 3 an optimisation without a\n"
		"feasible design, 130 interrupted (SIGINT or SIGTERM)\n");
	return f == stderr ? EXIT_BAD_INPUT : EXIT_OK;
}

int main(int argc, char **argv)
{
	if (argc < 2)
		return usage(stderr);
	if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help"))
		return usage(stdout);
	if (!strcmp(argv[1], "--version")) {
		printf("crashpulse %s\n", CRASHPULSE_VERSION);
		return EXIT_OK;
	}
	scenario_set_test_source(&cli_test_source);
	for (const struct command *c = commands; c->name; c++)
		if (!strcmp(argv[1], c->name))
			return c->fn(argc - 1, argv + 1);
	fprintf(stderr, "crashpulse: error: unknown command '%s'\n", argv[1]);
	return usage(stderr);
}
