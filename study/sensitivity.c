/*
 * This file contains the sensitivity run (sensitivity.h): the base run of
 * each speed, then every step of every factor on a copy of it, one solver
 * for the whole study.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sensitivity.h"
#include "quantity.h"
#include "../common/clock.h"

long sens_planned(const struct sens_problem *p)
{
	return (long)p->n_steps * p->n_f * p->n_speeds;
}

struct sens_state {
	const struct sens_problem *p;
	const struct study_ctx *c;
	struct solver *sv;
	struct sim r;
	sens_sink sink;
	void *ud;
	long done;                       /* steps that ran */
	long steps;                      /* steps tried (progress) */
	double t0;
};

static void sens_report(struct sens_state *s, int si)
{
	struct study_progress pr = {.done = s->steps, .planned = sens_planned(s->p),
		.stage = si, .n_stages = s->p->n_speeds, .eta_s = -1,
		.elapsed_s = clock_mono_s() - s->t0};
	study_report(s->c, &pr);
}

/* Every step of factor fi around base b.  0 / -1 cancelled (e set). */
static int run_factor(struct sens_state *s, const struct scenario *b, int si,
		      int fi, struct err *e)
{
	const struct sens_problem *p = s->p;
	int half = (p->n_steps - 1) / 2;
	double x0;

	scenario_get(b, p->factor[fi], &x0);
	for (int k = -half; k <= half; k++) {
		double pct = k * p->step_pct, x = x0 * (1 + pct / 100);
		struct sens_point pt = {.speed_i = si, .factor_i = fi,
			.speed_kmh = p->speed[si], .step_pct = pct, .value = x};
		struct scenario sc = *b;
		struct err e2;
		if (++s->steps % 8 == 0)
			sens_report(s, si);
		if (scenario_set(&sc, p->factor[fi], x, &e2) ||
		    sim_run(&sc, s->sv, &s->r, &e2)) {
			pt.error = e2.msg;
			s->sink(s->ud, &pt, NULL);
			continue;
		}
		s->sink(s->ud, &pt, &s->r);
		s->done++;
		if (study_cancelled(s->c))
			return err_set(e, ERR_CANCELLED, "sensitivity cancelled after "
				       "%ld runs", s->done);
	}
	return 0;
}

/* The base run of speed si, then every factor around it. */
static int run_speed(struct sens_state *s, int si, struct err *e)
{
	const struct sens_problem *p = s->p;
	struct scenario b = p->base;
	struct sens_point pt = {.speed_i = si, .factor_i = -1,
		.speed_kmh = p->speed[si]};

	if (scenario_set(&b, "speed_kmh", p->speed[si], e) ||
	    sim_run(&b, s->sv, &s->r, e))
		return -1;
	s->sink(s->ud, &pt, &s->r);
	for (int fi = 0; fi < p->n_f; fi++)
		if (run_factor(s, &b, si, fi, e))
			return -1;
	return 0;
}

int sens_run(const struct sens_problem *p, const struct study_ctx *c,
	     sens_sink sink, void *ud, long *runs, struct err *e)
{
	struct sens_state s = {.p = p, .c = c, .sink = sink, .ud = ud,
			       .t0 = clock_mono_s()};
	int rc = 0;

	s.sv = solver_new();
	sim_init(&s.r);
	for (int si = 0; si < p->n_speeds && rc == 0; si++)
		rc = run_speed(&s, si, e);
	/* a finished study says so: every step tried */
	if (rc == 0)
		sens_report(&s, p->n_speeds - 1);
	*runs = s.done;
	sim_release(&s.r);
	solver_free(s.sv);
	return rc;
}

static void keep_row(void *ud, const struct sens_point *pt, const struct sim *r)
{
	struct sens_result *res = ud;
	struct sens_row *row;

	row = &res->rows[res->n_rows++];
	memset(row, 0, sizeof *row);
	row->pt = *pt;
	row->pt.error = pt->error ? xstrdup(pt->error) : NULL;
	if (!r)
		return;
	row->mx = r->mx;
	row->valid = r->val.valid;
	for (int k = 0; k < r->mi.m->n_elems && k < MODEL_MAX_ELEMS; k++) {
		char n[96];
		snprintf(n, sizeof n, "energy_absorbed_pct.%s", r->mi.m->elems[k].name);
		row->absorbed_ok[k] = quantity_get(r, n, &row->absorbed_pct[k]) == 0;
	}
}

void *sens_study_run(const void *problem, const struct study_ctx *c,
		     struct err *e)
{
	const struct sens_problem *p = problem;
	struct sens_result *res = xcalloc(1, sizeof *res);

	/* every step of every factor and a base run per speed */
	res->rows = xmalloc((size_t)(sens_planned(p) + p->n_speeds) * sizeof *res->rows);
	if (sens_run(problem, c, keep_row, res, &res->runs, e) == 0)
		return res;
	sens_result_free(res);
	return NULL;
}

void sens_result_free(struct sens_result *r)
{
	if (!r)
		return;
	for (long i = 0; i < r->n_rows; i++)
		free((char *)r->rows[i].pt.error);
	free(r->rows);
	free(r);
}
