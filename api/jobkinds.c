/*
 * This file contains the table of job kinds (api/job.h): one line per
 * kind; the daemon's /api/v1/jobs and the CLI learn about kinds from it.
 */
#include <string.h>
#include "job.h"

extern const struct job_kind job_kind_sweep;
extern const struct job_kind job_kind_calibration, job_kind_sensitivity;
extern const struct job_kind job_kind_optimization;

const struct job_kind *const job_kinds[] = {
	&job_kind_sweep,
	&job_kind_calibration,
	&job_kind_sensitivity,
	&job_kind_optimization,
	NULL,
};

const struct job_kind *job_kind_find(const char *kind)
{
	for (int i = 0; job_kinds[i]; i++)
		if (strcmp(job_kinds[i]->kind, kind) == 0)
			return job_kinds[i];
	return NULL;
}
