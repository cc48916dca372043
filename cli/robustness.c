/*
 * This file contains `crashpulse robustness`: a scenario with scattered
 * inputs sampled and run (api/robustness.c, study/robustness.c); JSON
 * with the metrics' statistics, the exceedance probabilities and (method
 * sobol) the Sobol' indices.
 */
#include "cli.h"

int cmd_robustness(int argc, char **argv)
{
	return cli_run_job("robustness", argc, argv);
}
