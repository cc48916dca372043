/*
 * This file contains `crashpulse sensitivity`: each design factor varied
 * by +-15 % in 5 % steps around a design (api/sensitivity.c); JSON with
 * the rows, the CSV table and plot data, or the table alone with --csv.
 */
#include "cli.h"

int cmd_sensitivity(int argc, char **argv)
{
	return cli_run_job("sensitivity", argc, argv);
}
