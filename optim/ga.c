/*
 * This file contains the real-coded GA of ga.h and its driver for the
 * optimiser table (algo.h): "ga", and the first phase of "hybrid".
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "ga.h"
#include "rng.h"

void ga_opts_default(struct ga_opts *o)
{
	o->pop = 50;
	o->generations = 100;
	o->stall_generations = 30;
	o->tolerance = 1e-6;
	o->crossover_fraction = 0.8;
	o->elite = -1;
	o->tournament = 2;
	o->mutation_scale = 0.2;
	o->seed = 1;
	o->stream = 0;
	o->x0 = NULL;
}

const char *ga_state_name(int state)
{
	static const char *const names[] = {"running", "generations", "stall",
					    "stopped"};
	return state >= 0 && state <= GA_STOPPED ? names[state] : "?";
}

void ga_init(struct ga *s, struct optim_eval *ev, const struct ga_opts *o)
{
	memset(s, 0, sizeof(*s));
	s->o = *o;
	s->ev = ev;
	s->n = o->pop;
	s->nv = optim_eval_problem(ev)->n_var;
	if (s->o.elite < 0)
		s->o.elite = (int)(0.05 * s->n + 0.5) < 1 ? 1 : (int)(0.05 * s->n + 0.5);
	if (s->o.elite >= s->n)
		s->o.elite = s->n - 1;
	if (s->o.tournament < 1)
		s->o.tournament = 2;
	s->x = xcalloc((size_t)s->n * s->nv, sizeof(double));
	s->f = xcalloc(s->n, sizeof(double));
	s->cv = xcalloc(s->n, sizeof(double));
}

void ga_release(struct ga *s)
{
	free(s->x);
	free(s->f);
	free(s->cv);
	memset(s, 0, sizeof(*s));
}

int ga_best(const struct ga *s)
{
	return algo_best_index(s->f, s->cv, s->n);
}

static void offer_all(struct ga *s)
{
	const struct optim_problem *p = optim_eval_problem(s->ev);
	for (int i = 0; s->arch && i < s->n; i++)
		algo_archive_offer(s->arch, p, s->x + (size_t)i * s->nv, s->f[i],
				   s->cv[i]);
}

static void set_ref(struct ga *s)
{
	int b = ga_best(s);
	s->ref_f = s->f[b];
	s->ref_cv = s->cv[b];
}

void ga_start(struct ga *s)
{
	optim_sample_uniform(optim_eval_problem(s->ev), s->o.seed, s->o.stream,
			     s->n, s->x);
	if (s->o.x0)
		memcpy(s->x, s->o.x0, s->nv * sizeof(double));
	optim_eval_points(s->ev, s->n, s->x, NULL, s->f, NULL, s->cv);
	offer_all(s);
	s->gen = 0;
	s->stall = 0;
	s->state = optim_eval_stopped(s->ev) ? GA_STOPPED : GA_RUNNING;
	set_ref(s);
}

void ga_restore(struct ga *s, int gen, const double *x, int stall,
		double ref_f, double ref_cv)
{
	memcpy(s->x, x, (size_t)s->n * s->nv * sizeof(double));
	optim_eval_points(s->ev, s->n, s->x, NULL, s->f, NULL, s->cv);
	s->gen = gen;
	s->stall = stall;
	s->ref_f = ref_f;
	s->ref_cv = ref_cv;
	s->state = GA_RUNNING;
	if (gen >= s->o.generations)
		s->state = GA_GENERATIONS;
	else if (stall >= s->o.stall_generations)
		s->state = GA_STALL;
}

int ga_done(const struct ga *s)
{
	return s->state != GA_RUNNING;
}

static int tournament(const struct ga *s, struct rng *r)
{
	int b = rng_int(r, s->n);
	for (int k = 1; k < s->o.tournament; k++) {
		int c = rng_int(r, s->n);
		int cmp = optim_better(s->f[c], s->cv[c], s->f[b], s->cv[b]);
		if (cmp < 0 || (cmp == 0 && c < b))
			b = c;
	}
	return b;
}


/* Keep v inside [lo, hi]: reflect once off the violated bound, clip. */
static double keep(double v, double lo, double hi)
{
	if (v < lo)
		v = lo + (lo - v);
	else if (v > hi)
		v = hi - (v - hi);
	return optim_clamp(v, lo, hi);
}

/* The e best rows into X, by repeated scans: e is small, and no qsort
 * comparator needs the population through a global (jobs run
 * concurrently). */
static void elite(const struct ga *s, double *X)
{
	int n = s->n, nv = s->nv, *taken = xcalloc(n, sizeof(int));

	for (int i = 0; i < s->o.elite; i++) {
		int b = -1;
		for (int j = 0; j < n; j++)
			if (!taken[j] && (b < 0 || optim_better(s->f[j], s->cv[j],
								 s->f[b], s->cv[b]) < 0))
				b = j;
		taken[b] = 1;
		memcpy(X + (size_t)i * nv, s->x + (size_t)b * nv,
		       nv * sizeof(double));
	}
	free(taken);
}

/* After a generation: the stall count against the best when it was last
 * reset, and the state. */
static void assess_stall(struct ga *s)
{
	int b = ga_best(s), improved;
	double tol = s->o.tolerance;

	improved = algo_improves(s->f[b], s->cv[b], s->ref_f, s->ref_cv, tol);
	if (improved) {
		s->stall = 0;
		s->ref_f = s->f[b];
		s->ref_cv = s->cv[b];
	} else {
		s->stall++;
	}
	if (optim_eval_stopped(s->ev))
		s->state = GA_STOPPED;
	else if (s->gen >= s->o.generations)
		s->state = GA_GENERATIONS;
	else if (s->stall >= s->o.stall_generations)
		s->state = GA_STALL;
}

void ga_step(struct ga *s)
{
	const struct optim_problem *p = optim_eval_problem(s->ev);
	int n = s->n, nv = s->nv, e = s->o.elite;
	int n_cross = (int)(s->o.crossover_fraction * (n - e) + 0.5);
	double *X, shrink;
	struct rng r;

	if (ga_done(s))
		return;
	X = xmalloc((size_t)n * nv * sizeof(double));
	rng_init(&r, s->o.seed, s->o.stream, (uint64_t)s->gen + 1);
	elite(s, X);
	shrink = 1.0 - (double)s->gen / (s->o.generations > 0 ? s->o.generations : 1);
	for (int i = e; i < n; i++) {
		double *c = X + (size_t)i * nv;
		if (i < e + n_cross) {
			const double *a = s->x + (size_t)tournament(s, &r) * nv;
			const double *b = s->x + (size_t)tournament(s, &r) * nv;
			for (int k = 0; k < nv; k++) {
				double u = -0.25 + 1.5 * rng_uniform(&r);
				c[k] = keep(a[k] + u * (b[k] - a[k]), p->lo[k], p->hi[k]);
			}
		} else {
			const double *a = s->x + (size_t)tournament(s, &r) * nv;
			for (int k = 0; k < nv; k++) {
				double sd = s->o.mutation_scale * shrink *
					    (p->hi[k] - p->lo[k]);
				c[k] = keep(a[k] + sd * rng_normal(&r), p->lo[k],
					    p->hi[k]);
			}
		}
	}
	memcpy(s->x, X, (size_t)n * nv * sizeof(double));
	optim_eval_points(s->ev, n, s->x, NULL, s->f, NULL, s->cv);
	offer_all(s);
	s->gen++;
	assess_stall(s);
	free(X);
}

void ga_opts_from(const struct algo_opts *a, struct ga_opts *o)
{
	ga_opts_default(o);
	o->pop = a->pop;
	o->generations = a->gens;
	o->stall_generations = a->stall;
	o->tolerance = a->tol;
	o->crossover_fraction = a->cx;
	o->seed = a->seed;
	o->stream = a->stream;
	o->x0 = a->has_x0 ? a->x0 : NULL;
}

/* Restore the GA from a checkpoint state of phase "ga": 1, or 0 when
 * there is none that fits (the GA then starts afresh). */
static int ga_resume(const struct algo_host *h, struct ga *g)
{
	struct blob_reader br;
	long req, comp;
	double *x0, ref_f, ref_cv;
	int gen, stall;

	if (!algo_state_resume(h, "ga", &br, &req, &comp))
		return 0;
	algo_get_stall(&br, &gen, &stall, &ref_f, &ref_cv);
	x0 = algo_get_population(&br, h->ev, g->n);
	if (!x0)
		return 0;
	if (g->arch) {
		double *ax = NULL;
		if (algo_archive_get(&br, g->arch, g->nv) == 0)
			ax = algo_get_population(&br, h->ev, g->arch->n);
		if (!ax) {
			algo_archive_init(g->arch, g->arch->max, g->arch->d);
			free(x0);
			return 0;
		}
		free(ax);
	}
	ga_restore(g, gen, x0, stall, ref_f, ref_cv);
	/* after the restore, whose lookups of the seeded points count */
	optim_eval_set_counts(h->ev, req, comp);
	free(x0);
	return 1;
}

static void ga_save(const struct algo_host *h, const struct ga *g)
{
	struct strbuf sb = STRBUF_INIT;

	algo_state_begin(&sb, h->ev, "ga");
	algo_put_stall(&sb, g->gen, g->stall, g->ref_f, g->ref_cv);
	algo_put_population(&sb, h->ev, g->x, g->n);
	if (g->arch) {
		double ax[ALGO_ARCHIVE_MAX * OPTIM_MAX_VAR];
		algo_archive_put(&sb, g->arch, g->nv);
		/* with their raw outputs: a polish starts at a member, which a
		 * resumed run then finds in the cache as an uninterrupted one
		 * does */
		for (int i = 0; i < g->arch->n; i++)
			memcpy(ax + (size_t)i * g->nv, g->arch->x[i], g->nv * sizeof(double));
		algo_put_population(&sb, h->ev, ax, g->arch->n);
	}
	h->save(h->ud, &sb);
	strbuf_release(&sb);
}

int ga_phase(const struct algo_host *h, double *x, double *f, double *cv,
	     struct algo_result *out)
{
	return ga_phase_archive(h, x, f, cv, out, NULL);
}

int ga_phase_archive(const struct algo_host *h, double *x, double *f,
		     double *cv, struct algo_result *out,
		     struct algo_archive *arch)
{
	struct ga_opts o;
	struct ga g;
	struct algo_point best;
	int b, rc;

	ga_opts_from(h->o, &o);
	ga_init(&g, h->ev, &o);
	g.arch = arch;
	if (!ga_resume(h, &g))
		ga_start(&g);
	for (;;) {
		b = ga_best(&g);
		if (!optim_eval_stopped(h->ev))
			ga_save(h, &g);
		algo_point_of(h->ev, g.x + (size_t)b * g.nv, g.cv[b], &best);
		h->report(h->ud, g.gen, &best, 1, 0, 0);
		if (ga_done(&g))
			break;
		ga_step(&g);
	}
	b = ga_best(&g);
	memcpy(x, g.x + (size_t)b * g.nv, g.nv * sizeof(double));
	*f = g.f[b];
	*cv = g.cv[b];
	out->generations = g.gen;
	snprintf(out->stop, sizeof(out->stop), "%s", ga_state_name(g.state));
	rc = optim_eval_stopped(h->ev) ? -1 : 0;
	ga_release(&g);
	return rc;
}

int ga_drive(const struct algo_host *h, struct algo_result *out)
{
	double x[OPTIM_MAX_VAR], f, cv;

	if (ga_phase(h, x, &f, &cv, out))
		return -1;
	out->has_best = 1;
	algo_point_of(h->ev, x, cv, &out->best);
	return 0;
}
