/*
 * This file contains the sensitivity run (sensitivity.h): the base run of
 * each speed, then every step of every factor on a copy of it, one solver
 * for the whole study.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "sensitivity.h"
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
