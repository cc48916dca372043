/*
 * This file contains differential evolution, "de" in the optimiser table
 * (algo.h): DE/rand/1/bin (Storn & Price 1997) with the scale F dithered
 * per trial, on one objective.
 *
 * Each generation every individual i makes one trial
 *   v = x_r0 + F (x_r1 - x_r2),  F uniform in [0.5, 1)
 * (r0, r1, r2 distinct and not i),
 * crossed binomially with x_i at rate CR (one coordinate always from v); a
 * coordinate outside the box goes halfway between x_i and the bound.  The
 * trials are evaluated as one batch (in parallel), then each replaces its
 * parent when not worse -- feasibility first (Deb 2000): feasible beats
 * infeasible, the smaller violation the larger, then the objective.  The
 * difference vectors take the population's own shape, so a narrow ridge
 * that the GA's axis-aligned mutation keeps stepping over is followed.
 * CR is the problem's crossover_fraction.  (Measured on the docs' energy
 * problem at 50 km/h, seeds 1-8: this scheme reached the spike of the
 * add-on energy ratio 7 times (8 with another draw order),
 * current-to-pbest/1 with F = 0.6 3 times, with F dithered 4 times,
 * rand/1 with F = 0.5 6 times.)  Stops after
 * `generations`, or on a stall as the GA does (ga.h).  Checkpointed every
 * generation (phase "de": the generation, the stall count, the population).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "algo.h"
#include "rng.h"

#define DE_F_MIN 0.5
#define DE_F_MAX 1.0

struct de {
	struct optim_eval *ev;
	const struct optim_problem *p;
	const struct algo_opts *o;
	int n, nv, gen, stall;
	double *x, *f, *cv;
	double ref_f, ref_cv;
	char stop[32];
};

static int de_best(const struct de *s)
{
	return algo_best_index(s->f, s->cv, s->n);
}

/* The stall count against the best when it was last reset (as ga.c). */
static void assess(struct de *s)
{
	int b = de_best(s), improved;
	double tol = s->o->tol;

	improved = algo_improves(s->f[b], s->cv[b], s->ref_f, s->ref_cv, tol);
	if (improved) {
		s->stall = 0;
		s->ref_f = s->f[b];
		s->ref_cv = s->cv[b];
	} else {
		s->stall++;
	}
}

static void de_step(struct de *s)
{
	int n = s->n, nv = s->nv;
	double *T = xmalloc((size_t)n * nv * sizeof(double));
	double *tf = xmalloc((size_t)n * sizeof(double));
	double *tcv = xmalloc((size_t)n * sizeof(double));
	struct rng r;

	rng_init(&r, s->o->seed, s->o->stream, (uint64_t)s->gen + 1);
	for (int i = 0; i < n; i++) {
		const double *xi = s->x + (size_t)i * nv;
		int r0, r1, r2, jr = rng_int(&r, nv);
		double *t = T + (size_t)i * nv;
		do
			r0 = rng_int(&r, n);
		while (r0 == i);
		do
			r1 = rng_int(&r, n);
		while (r1 == i || r1 == r0);
		do
			r2 = rng_int(&r, n);
		while (r2 == i || r2 == r1 || r2 == r0);
		/* the base: another individual (rand/1), scale dithered per trial */
		const double *xb = s->x + (size_t)r0 * nv;
		double F = DE_F_MIN + (DE_F_MAX - DE_F_MIN) * rng_uniform(&r);
		for (int k = 0; k < nv; k++) {
			double v = xb[k] +
				   F * (s->x[(size_t)r1 * nv + k] - s->x[(size_t)r2 * nv + k]);
			double lo = s->p->lo[k], hi = s->p->hi[k];
			if (v < lo)
				v = 0.5 * (xi[k] + lo);
			else if (v > hi)
				v = 0.5 * (xi[k] + hi);
			t[k] = k == jr || rng_uniform(&r) < s->o->cx ? optim_clamp(v, lo, hi)
								     : xi[k];
		}
	}
	optim_eval_points(s->ev, n, T, NULL, tf, NULL, tcv);
	for (int i = 0; i < n; i++)
		if (optim_better(tf[i], tcv[i], s->f[i], s->cv[i]) <= 0) {
			memcpy(s->x + (size_t)i * nv, T + (size_t)i * nv, nv * sizeof(double));
			s->f[i] = tf[i];
			s->cv[i] = tcv[i];
		}
	s->gen++;
	assess(s);
	free(T);
	free(tf);
	free(tcv);
}

static void de_save(const struct algo_host *h, const struct de *s)
{
	struct strbuf sb = STRBUF_INIT;

	algo_state_begin(&sb, h->ev, "de");
	algo_put_stall(&sb, s->gen, s->stall, s->ref_f, s->ref_cv);
	algo_put_population(&sb, h->ev, s->x, s->n);
	h->save(h->ud, &sb);
	strbuf_release(&sb);
}

static int de_resume(const struct algo_host *h, struct de *s)
{
	struct blob_reader br;
	long req, comp;
	double *x0;

	if (!algo_state_resume(h, "de", &br, &req, &comp))
		return 0;
	algo_get_stall(&br, &s->gen, &s->stall, &s->ref_f, &s->ref_cv);
	if (!blob_ok(&br) || s->gen < 0 || s->stall < 0)
		return 0;
	x0 = algo_get_population(&br, h->ev, s->n);
	if (!x0)
		return 0;
	memcpy(s->x, x0, (size_t)s->n * s->nv * sizeof(double));
	optim_eval_points(s->ev, s->n, s->x, NULL, s->f, NULL, s->cv);
	optim_eval_set_counts(h->ev, req, comp);
	free(x0);
	return 1;
}

int de_drive(const struct algo_host *h, struct algo_result *out)
{
	struct de s;
	struct algo_point best;
	int b, rc;

	memset(&s, 0, sizeof(s));
	s.ev = h->ev;
	s.p = optim_eval_problem(h->ev);
	s.o = h->o;
	s.n = h->o->pop;
	s.nv = s.p->n_var;
	s.x = xcalloc((size_t)s.n * s.nv, sizeof(double));
	s.f = xcalloc(s.n, sizeof(double));
	s.cv = xcalloc(s.n, sizeof(double));
	if (!de_resume(h, &s)) {
		s.gen = 0;
		s.stall = 0;
		optim_sample_uniform(s.p, h->o->seed, h->o->stream, s.n, s.x);
		if (h->o->has_x0)
			memcpy(s.x, h->o->x0, s.nv * sizeof(double));
		optim_eval_points(s.ev, s.n, s.x, NULL, s.f, NULL, s.cv);
		b = de_best(&s);
		s.ref_f = s.f[b];
		s.ref_cv = s.cv[b];
	}
	for (;;) {
		const char *stop = NULL;
		b = de_best(&s);
		if (!optim_eval_stopped(h->ev))
			de_save(h, &s);
		algo_point_of(h->ev, s.x + (size_t)b * s.nv, s.cv[b], &best);
		h->report(h->ud, s.gen, &best, 1, 0, 0);
		if (optim_eval_stopped(h->ev))
			stop = "stopped";
		else if (s.gen >= h->o->gens)
			stop = "generations";
		else if (s.stall >= h->o->stall)
			stop = "stall";
		if (stop) {
			snprintf(out->stop, sizeof(out->stop), "%s", stop);
			break;
		}
		de_step(&s);
	}
	b = de_best(&s);
	out->generations = s.gen;
	rc = optim_eval_stopped(h->ev) ? -1 : 0;
	if (!rc) {
		out->has_best = 1;
		algo_point_of(h->ev, s.x + (size_t)b * s.nv, s.cv[b], &out->best);
	}
	free(s.x);
	free(s.f);
	free(s.cv);
	return rc;
}
