/*
 * This file contains the SLSQP driver of sqp.h (the only file that
 * includes NLopt) and the "sqp" driver of the optimiser table (algo.h):
 * seeded random starts, checkpointed after each.
 */
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "rng.h"
#include "sqp.h"

void sqp_opts_default(struct sqp_opts *o)
{
	o->method = SQP_AUTO;
	o->init_step = 0.1;
	o->starts = 8;
	o->max_iter = 100;
	o->xtol = 1e-6;
	o->ftol_rel = 1e-10;
	o->fd_step = 1e-4;
	o->seed = 1;
	o->stream = 0;
	o->x0 = NULL;
}

const char *sqp_status_name(int status)
{
	switch (status) {
	case NLOPT_SUCCESS: return "success";
	case NLOPT_STOPVAL_REACHED: return "stopval_reached";
	case NLOPT_FTOL_REACHED: return "ftol_reached";
	case NLOPT_XTOL_REACHED: return "xtol_reached";
	case NLOPT_MAXEVAL_REACHED: return "maxeval";
	case NLOPT_MAXTIME_REACHED: return "maxtime";
	case NLOPT_FAILURE: return "failure";
	case NLOPT_INVALID_ARGS: return "invalid_args";
	case NLOPT_OUT_OF_MEMORY: return "out_of_memory";
	case NLOPT_ROUNDOFF_LIMITED: return "roundoff_limited";
	case NLOPT_FORCED_STOP: return "forced_stop";
	default: return "unknown";
	}
}

static const char *const method_names[] = {"auto", "slsqp", "cobyla",
					   "bobyqa"};

const char *sqp_method_name(int method)
{
	return method >= SQP_AUTO && method <= SQP_BOBYQA ? method_names[method]
							  : "?";
}

int sqp_method_find(const char *name)
{
	for (int i = SQP_AUTO; i <= SQP_BOBYQA; i++)
		if (strcmp(method_names[i], name) == 0)
			return i;
	return -1;
}

int sqp_method(const struct optim_problem *p, const struct sqp_opts *o)
{
	if (o->method != SQP_AUTO)
		return o->method;
	return p->nonsmooth ? SQP_COBYLA : SQP_SLSQP;
}

struct ctx {
	struct optim_eval *ev;
	const struct optim_problem *p;
	const struct sqp_opts *o;
	nlopt_opt opt;
	int nv, nc;
	/* the last point asked for, in u, with what is known there */
	double u[OPTIM_MAX_VAR];
	int have, have_grad;
	double f, g[OPTIM_MAX_CON], cv;
	double df[OPTIM_MAX_VAR], dg[OPTIM_MAX_CON * OPTIM_MAX_VAR];
	/* best point seen, feasibility first: SLSQP may end on a worse
	 * point than one it passed through */
	double bu[OPTIM_MAX_VAR], bf, bcv;
	int bset;
	double rho;          /* BOBYQA's penalty weight */
};

static void to_x(const struct ctx *c, const double *u, double *x)
{
	for (int i = 0; i < c->nv; i++)
		x[i] = optim_clamp(c->p->lo[i] + u[i] * (c->p->hi[i] - c->p->lo[i]),
				   c->p->lo[i], c->p->hi[i]);
}

/* Evaluate at u (and the finite-difference stencil when grad is needed). */
static void compute(struct ctx *c, const double *u, int grad)
{
	int nv = c->nv, nc = c->nc, np = 1;
	double X[(2 * OPTIM_MAX_VAR + 1) * OPTIM_MAX_VAR];
	double F[2 * OPTIM_MAX_VAR + 1], CV[2 * OPTIM_MAX_VAR + 1];
	double G[(2 * OPTIM_MAX_VAR + 1) * OPTIM_MAX_CON];
	double up[OPTIM_MAX_VAR], hp[OPTIM_MAX_VAR], hm[OPTIM_MAX_VAR];
	double h = c->o->fd_step;

	if (c->have && memcmp(u, c->u, nv * sizeof(double)) == 0 &&
	    (c->have_grad || !grad))
		return;
	to_x(c, u, X);
	if (grad) {
		for (int i = 0; i < nv; i++) {
			/* central inside, one-sided at a bound */
			hp[i] = u[i] + h <= 1 ? h : 0;
			hm[i] = u[i] - h >= 0 ? h : 0;
			if (hp[i] == 0 && hm[i] == 0)
				hm[i] = u[i];
			memcpy(up, u, nv * sizeof(double));
			up[i] = u[i] + hp[i];
			to_x(c, up, X + (size_t)np++ * nv);
			up[i] = u[i] - hm[i];
			to_x(c, up, X + (size_t)np++ * nv);
		}
	}
	optim_eval_points(c->ev, np, X, NULL, F, G, CV);
	memcpy(c->u, u, nv * sizeof(double));
	c->have = 1;
	c->have_grad = grad;
	c->f = F[0];
	c->cv = CV[0];
	memcpy(c->g, G, nc * sizeof(double));
	for (int i = 0; grad && i < nv; i++) {
		int a = 1 + 2 * i, b = 2 + 2 * i;
		double span = hp[i] + hm[i];
		int bad = !(span > 0) || F[a] >= OPTIM_FAILED || F[b] >= OPTIM_FAILED;
		c->df[i] = bad ? 0 : (F[a] - F[b]) / span;
		for (int j = 0; j < nc; j++)
			c->dg[(size_t)j * nv + i] = bad ? 0 :
				(G[(size_t)a * nc + j] - G[(size_t)b * nc + j]) / span;
	}
	if (!c->bset || optim_better(c->f, c->cv, c->bf, c->bcv) < 0) {
		memcpy(c->bu, u, nv * sizeof(double));
		c->bf = c->f;
		c->bcv = c->cv;
		c->bset = 1;
	}
	if (optim_eval_stopped(c->ev))
		nlopt_force_stop(c->opt);
}

static double objective(unsigned n, const double *u, double *grad, void *ud)
{
	struct ctx *c = ud;
	compute(c, u, grad != NULL);
	if (grad)
		memcpy(grad, c->df, n * sizeof(double));
	return c->f;
}

/* BOBYQA: bounds only, the constraints as an exact penalty. */
static double penalised(unsigned n, const double *u, double *grad, void *ud)
{
	struct ctx *c = ud;
	(void)n;
	(void)grad;
	compute(c, u, 0);
	return c->f >= OPTIM_FAILED ? OPTIM_FAILED : c->f + c->rho * c->cv;
}

static void constraints(unsigned m, double *res, unsigned n, const double *u,
			double *grad, void *ud)
{
	struct ctx *c = ud;
	compute(c, u, grad != NULL);
	memcpy(res, c->g, m * sizeof(double));
	if (grad)
		memcpy(grad, c->dg, (size_t)m * n * sizeof(double));
}

int sqp_local(struct optim_eval *ev, const struct sqp_opts *o,
	      const double *x0, struct sqp_point *out)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	struct ctx c;
	double u[OPTIM_MAX_VAR], tol[OPTIM_MAX_CON], fmin = 0;
	int rc = 0, method;

	memset(&c, 0, sizeof(c));
	memset(out, 0, sizeof(*out));
	c.ev = ev;
	c.p = p;
	c.o = o;
	c.nv = p->n_var;
	c.nc = p->n_con;
	memcpy(out->x0, x0, c.nv * sizeof(double));
	for (int i = 0; i < c.nv; i++) {
		double w = p->hi[i] - p->lo[i];
		u[i] = w > 0 ? optim_clamp((x0[i] - p->lo[i]) / w, 0, 1) : 0;
	}
	method = sqp_method(p, o);
	c.opt = nlopt_create(method == SQP_COBYLA ? NLOPT_LN_COBYLA :
			     method == SQP_BOBYQA ? NLOPT_LN_BOBYQA :
			     NLOPT_LD_SLSQP, c.nv);
	if (!c.opt) {
		out->status = NLOPT_OUT_OF_MEMORY;
		return -1;
	}
	nlopt_set_lower_bounds1(c.opt, 0);
	nlopt_set_upper_bounds1(c.opt, 1);
	for (int j = 0; j < c.nc; j++)
		tol[j] = OPTIM_CV_TOL / (c.nc ? c.nc : 1);
	if (method == SQP_BOBYQA) {
		compute(&c, u, 0);
		c.rho = 1e3 * (1 + (c.f < OPTIM_FAILED ? fabs(c.f) : 0));
		nlopt_set_min_objective(c.opt, penalised, &c);
	} else {
		nlopt_set_min_objective(c.opt, objective, &c);
		if (c.nc)
			nlopt_add_inequality_mconstraint(c.opt, c.nc, constraints,
							 &c, tol);
	}
	nlopt_set_xtol_abs1(c.opt, o->xtol);
	nlopt_set_ftol_rel(c.opt, o->ftol_rel);
	if (method == SQP_SLSQP) {
		nlopt_set_maxeval(c.opt, o->max_iter);
	} else {
		/* the budget of max_iter gradient batches, one point at a time */
		nlopt_set_maxeval(c.opt, o->max_iter * (2 * c.nv + 1));
		nlopt_set_initial_step1(c.opt, o->init_step);
	}
	out->status = nlopt_optimize(c.opt, u, &fmin);
	out->iterations = nlopt_get_numevals(c.opt);
	if (!c.bset) {
		compute(&c, u, 0);
		rc = out->status < 0 && out->status != NLOPT_FORCED_STOP &&
		     out->status != NLOPT_ROUNDOFF_LIMITED ? -1 : 0;
	}
	to_x(&c, c.bu, out->x);
	out->f = c.bf;
	out->cv = c.bcv;
	nlopt_destroy(c.opt);
	return rc;
}

void sqp_start_point(const struct optim_problem *p, const struct sqp_opts *o,
		     int k, double *x0)
{
	int n = o->starts > 0 ? o->starts : 1;
	int *perm;
	struct rng r;

	if (k == 0 && o->x0) {
		memcpy(x0, o->x0, p->n_var * sizeof(double));
		return;
	}
	perm = xmalloc((size_t)n * sizeof(int));

	for (int i = 0; i < p->n_var; i++) {
		/* variable i's permutation of the strata (Fisher-Yates), the
		 * same for every k; start k's place in its stratum from its own
		 * stream, so a resumed run draws start k alike */
		rng_init(&r, o->seed, o->stream, 0x4c48530000000000ull + (uint64_t)i);
		for (int j = 0; j < n; j++)
			perm[j] = j;
		for (int j = n - 1; j > 0; j--) {
			int t = rng_int(&r, j + 1), s = perm[j];
			perm[j] = perm[t];
			perm[t] = s;
		}
		rng_init(&r, o->seed, o->stream, (uint64_t)k * OPTIM_MAX_VAR + i);
		x0[i] = p->lo[i] + (perm[k % n] + rng_uniform(&r)) / n *
			(p->hi[i] - p->lo[i]);
		x0[i] = optim_clamp(x0[i], p->lo[i], p->hi[i]);
	}
	free(perm);
}

int sqp_best(const struct sqp_point *pts, int n)
{
	int b = 0;
	for (int i = 1; i < n; i++)
		if (optim_better(pts[i].f, pts[i].cv, pts[b].f, pts[b].cv) < 0)
			b = i;
	return b;
}

int sqp_multistart(struct optim_eval *ev, const struct sqp_opts *o,
		   struct sqp_point *pts)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	double x0[OPTIM_MAX_VAR];
	int k;

	for (k = 0; k < o->starts && !optim_eval_stopped(ev); k++) {
		sqp_start_point(p, o, k, x0);
		sqp_local(ev, o, x0, &pts[k]);
	}
	return sqp_best(pts, k > 0 ? k : 1);
}

void sqp_opts_from(const struct algo_opts *a, struct sqp_opts *o)
{
	sqp_opts_default(o);
	o->method = a->local;
	o->x0 = a->has_x0 ? a->x0 : NULL;
	o->starts = a->starts;
	o->max_iter = a->max_iter;
	o->seed = a->seed;
	o->stream = a->stream;
}

void sqp_start_record(const struct optim_problem *p, const struct sqp_point *pt,
		      struct algo_start *s)
{
	memset(s, 0, sizeof(*s));
	memcpy(s->x0, pt->x0, p->n_var * sizeof(double));
	memcpy(s->x, pt->x, p->n_var * sizeof(double));
	/* a weighted sum has no metric units: reported as minimised */
	s->objective = p->weighted ? pt->f : pt->f * p->obj_sign[0];
	s->feasible = pt->cv <= 0;
	snprintf(s->status, sizeof(s->status), "%s", sqp_status_name(pt->status));
	s->iterations = pt->iterations;
}

static void sqp_save(const struct algo_host *h, const struct sqp_point *pts,
		     int k)
{
	int nv = optim_eval_problem(h->ev)->n_var;
	struct strbuf sb = STRBUF_INIT;

	algo_state_begin(&sb, h->ev, "sqp");
	blob_put_i64(&sb, k);
	for (int i = 0; i < k; i++) {
		blob_put_f64s(&sb, pts[i].x0, nv);
		blob_put_f64s(&sb, pts[i].x, nv);
		blob_put_f64(&sb, pts[i].f);
		blob_put_f64(&sb, pts[i].cv);
		blob_put_i64(&sb, pts[i].status);
		blob_put_i64(&sb, pts[i].iterations);
	}
	/* the later starts hit points of the earlier ones (at the bounds):
	 * the whole cache, so a resumed run counts as an uninterrupted one */
	algo_put_cache(&sb, h->ev);
	h->save(h->ud, &sb);
	strbuf_release(&sb);
}

/* The starts a checkpoint had done: their count (0: none that fit), with
 * the cache as it was. */
static int sqp_resume(const struct algo_host *h, struct sqp_point *pts, int n)
{
	int nv = optim_eval_problem(h->ev)->n_var;
	struct blob_reader br;
	long req, comp;
	int64_t k;

	if (!algo_state_resume(h, "sqp", &br, &req, &comp))
		return 0;
	k = blob_get_i64(&br);
	if (k < 0 || k > n)
		return 0;
	for (int i = 0; i < k; i++) {
		blob_get_f64s(&br, pts[i].x0, nv);
		blob_get_f64s(&br, pts[i].x, nv);
		pts[i].f = blob_get_f64(&br);
		pts[i].cv = blob_get_f64(&br);
		pts[i].status = (int)blob_get_i64(&br);
		pts[i].iterations = (int)blob_get_i64(&br);
	}
	if (!blob_ok(&br) || algo_get_cache(&br, h->ev))
		return 0;
	optim_eval_set_counts(h->ev, req, comp);
	return (int)k;
}

int sqp_drive(const struct algo_host *h, struct algo_result *out)
{
	const struct optim_problem *p = optim_eval_problem(h->ev);
	struct sqp_opts o;
	struct sqp_point *pts;
	struct algo_point best;
	int k0, b, rc = 0;

	sqp_opts_from(h->o, &o);
	pts = xcalloc(o.starts, sizeof(*pts));
	k0 = sqp_resume(h, pts, o.starts);
	for (int k = k0; k < o.starts; k++) {
		double x0[OPTIM_MAX_VAR];
		sqp_start_point(p, &o, k, x0);
		sqp_local(h->ev, &o, x0, &pts[k]);
		if (optim_eval_stopped(h->ev)) {
			rc = -1;
			goto out;
		}
		b = sqp_best(pts, k + 1);
		sqp_save(h, pts, k + 1);
		algo_point_of(h->ev, pts[b].x, pts[b].cv, &best);
		h->report(h->ud, k + 1, &best, 1, 0, 0);
	}
	b = sqp_best(pts, o.starts);
	out->n_starts = o.starts;
	out->starts = xcalloc(o.starts, sizeof(*out->starts));
	for (int k = 0; k < o.starts; k++)
		sqp_start_record(p, &pts[k], &out->starts[k]);
	out->has_best = 1;
	algo_point_of(h->ev, pts[b].x, pts[b].cv, &out->best);
out:
	free(pts);
	return rc;
}
