/*
 * This file contains the table of job kinds (api/job.h): one line per
 * kind; the daemon's /api/v1/jobs and the CLI learn about kinds from it.
 * It also holds the "optimization" kind (and `crashpulse doe`'s "doe"),
 * whose problem is one study with two strategies (study/surrogate.h):
 * the direct codec is api/optimization.c's, the surrogate one
 * api/surrogate.c's, and a surrogate's design points go to the executor
 * through api/surrogate_slurm.h.  A job's id (api_job_id) is here too:
 * the daemon and `crashpulse merge --db` hash a canonical problem alike.
 */
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <nettle/sha2.h>
#include "job.h"
#include "optimization.h"
#include "scenario.h"
#include "surrogate.h"
#include "surrogate_slurm.h"

/* A decoded optimisation problem: the study first (what the runner
 * reads), then what the surrogate strategy keeps beside it. */
struct opt_job {
	struct surr_job sj;
	struct surrogate_slurm sl;
	json_t *canonical;         /* the slurm work folder's spec.json */
};

static json_t *opt_validate(json_t *body, struct err *e)
{
	if (surrogate_requested(body)) /* SPEC 10 */
		return surrogate_validate(body, 0, e);
	return optimization_validate(body, e);
}

static long opt_cost(json_t *canonical)
{
	if (surrogate_requested(canonical))
		return surrogate_cost(canonical, 0);
	return optimization_cost(canonical);
}

static void *decode(json_t *canonical, int doe_only, struct err *e)
{
	struct opt_job *j = xcalloc(1, sizeof *j);
	struct opt_study *st = &j->sj.st;
	int rc;

	if (doe_only || surrogate_requested(canonical))
		rc = surrogate_parse(canonical, doe_only, &j->sj, e);
	else
		rc = optimization_parse(canonical, &st->opt, e);
	if (rc) {
		free(j);
		return NULL;
	}
	j->canonical = json_incref(canonical);
	if (st->surrogate)
		surrogate_slurm_attach(&j->sl, &st->sp, j->canonical);
	return j;
}

static void *opt_job_decode(json_t *canonical, struct err *e)
{
	return decode(canonical, 0, e);
}

static json_t *opt_encode(const void *problem, void *result, struct err *e)
{
	const struct opt_study *st = problem;
	const struct opt_study_result *r = result;

	(void)e;
	if (st->surrogate)
		return surrogate_result_json(st, &r->surr);
	return optimization_result_json(&st->opt, &r->opt);
}

static json_t *opt_snapshot(const void *problem, const void *snapshot)
{
	const struct opt_study *st = problem;

	return st->surrogate ? NULL : optimization_snapshot_json(&st->opt, snapshot);
}

static const char *opt_tag(const void *problem)
{
	const struct opt_study *st = problem;

	if (!st->surrogate)
		return "optimization";
	return st->sp.doe_only ? "doe" : st->sp.sequential ? "sequential" : "surrogate";
}

static void opt_free(void *problem, void *result)
{
	struct opt_job *j = problem;

	opt_study_result_free(result);
	if (!j)
		return;
	scenario_release(&j->sj.st.opt.base);
	json_decref(j->canonical);
	free(j);
}

const struct job_kind job_kind_optimization = {
	.kind = "optimization",
	.validate = opt_validate,
	.cost = opt_cost,
	.decode = opt_job_decode,
	.run = opt_study_run,
	.encode = opt_encode,
	.snapshot = opt_snapshot,
	.tag = opt_tag,
	.free = opt_free,
};

/* doe: a surrogate problem's design and fit only ("strategy" implied) */
static json_t *doe_validate(json_t *body, struct err *e)
{
	return surrogate_validate(body, 1, e);
}

static long doe_cost(json_t *canonical)
{
	return surrogate_cost(canonical, 1);
}

static void *doe_job_decode(json_t *canonical, struct err *e)
{
	return decode(canonical, 1, e);
}

const struct job_kind job_kind_doe = {
	.kind = "doe",
	.validate = doe_validate,
	.cost = doe_cost,
	.decode = doe_job_decode,
	.run = opt_study_run,
	.encode = opt_encode,
	.snapshot = opt_snapshot,
	.tag = opt_tag,
	.free = opt_free,
};

extern const struct job_kind job_kind_sweep;
extern const struct job_kind job_kind_calibration, job_kind_sensitivity;
extern const struct job_kind job_kind_robustness;

const struct job_kind *const job_kinds[] = {
	&job_kind_sweep,
	&job_kind_calibration,
	&job_kind_sensitivity,
	&job_kind_optimization,
	&job_kind_robustness,
	NULL,
};

const struct job_kind *job_kind_find(const char *kind)
{
	for (int i = 0; job_kinds[i]; i++)
		if (strcmp(job_kinds[i]->kind, kind) == 0)
			return job_kinds[i];
	return NULL;
}

void api_job_id(const char *kind, const char *canon, char hex[65])
{
	struct sha256_ctx h;
	unsigned char dg[SHA256_DIGEST_SIZE];
	static const char tag[] = "crashpulse-job\n" CRASHPULSE_VERSION "\n";
	sha256_init(&h);
	sha256_update(&h, sizeof tag - 1, (const unsigned char *)tag);
	sha256_update(&h, strlen(kind) + 1, (const unsigned char *)kind);
	sha256_update(&h, strlen(canon), (const unsigned char *)canon);
	sha256_digest(&h, sizeof dg, dg);
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		sprintf(hex + 2 * i, "%02x", dg[i]);
}
