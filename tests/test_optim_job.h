/*
 * test_optim_job.h - an optimisation problem given as JSON text run as the
 * daemon and the CLI run it (validate, then decode -> study -> encode
 * through job_run), and a bad problem checked for its status and field;
 * for the test programs (include after test.h).
 */
#ifndef CRASHPULSE_TEST_OPTIM_JOB_H
#define CRASHPULSE_TEST_OPTIM_JOB_H

#include <string.h>
#include "../api/optimization.h"
#include "../api/scenario.h"

static void t_progress(void *ud, const struct study_progress *p)
{
	(void)ud;
	(void)p;
}

static json_t *solve(const char *text, struct err *e)
{
	struct study_ctx c;
	struct job_run jr;
	json_t *body = json_loads(text, 0, NULL), *canon, *res = NULL;

	memset(&c, 0, sizeof(c));
	c.progress = t_progress;
	c.workers = 2;
	canon = job_kind_optimization.validate(body, e);
	if (canon && job_run_init(&jr, &job_kind_optimization, canon, NULL, e) == 0)
		res = job_run_go(&jr, &c, e);
	if (canon)
		job_run_release(&jr);
	json_decref(body);
	json_decref(canon);
	return res;
}

static void check_bad(const char *body, int status, const char *field)
{
	struct err e;
	json_t *b = json_loads(body, 0, NULL);
	json_t *c;

	err_clear(&e);
	c = job_kind_optimization.validate(b, &e);
	CHECK(!c && e.status == status && strcmp(e.field, field) == 0,
	      "bad problem %s: got status %d field '%s' (%s), want %d '%s'", body,
	      e.status, e.field, e.msg, status, field);
	json_decref(c);
	json_decref(b);
}

#endif
