/*
 * Global search and the derivative-free local methods (optim/de.c,
 * optim/sqp.c, optim/hybrid.c) on problems with known answers:
 *  - the Latin hypercube of the multi-start: each variable's range cut
 *    into `starts` strata, one start in each;
 *  - COBYLA (local_method) on min (x-1)^2 + (y-2)^2, x + y <= 1: optimum
 *    (0, 1), f = 2 (tolerance 1e-3 in x: COBYLA's linear models end at
 *    xtol 1e-6 in the unit box, to ~1e-4 in practice); BOBYQA on the same
 *    without the constraint: (1, 2);
 *  - a kink: min |x - 0.3| + 2 |y + 0.2| on [-1, 1]^2, optimum (0.3, -0.2),
 *    f = 0, where SLSQP's finite differences have no gradient to follow;
 *    COBYLA (auto, the problem marked non-smooth) gets within 1e-3;
 *  - the narrow constrained Rosenbrock ridge (fmincon's example):
 *    min 100 (y - x^2)^2 + (1 - x)^2 in the disc x^2 + y^2 <= 1, on
 *    [-2, 2]^2: optimum (0.7864, 0.6177), f = 0.045675; de, 40 x 150, seeds
 *    1..5, each within 2e-3 of f* (feasibility first: every answer
 *    feasible), and the hybrid within 1e-4 (its polish is SLSQP);
 *  - a spike beside a plateau (the shape of the add-on energy ratio over
 *    mu2): max f = plateau 1 + 0.1 x on [0, 1], plus a spike of height 2
 *    and width 0.04 at x = 0.3: de (30 x 60) finds the spike (f > 2.2) for
 *    at least 4 of 5 seeds.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/algo.h"
#include "../optim/problem.h"
#include "../optim/sqp.h"

static int quad(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
	raw[1] = x[0] + x[1];
	return 0;
}

static int kink(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = fabs(x[0] - 0.3) + 2 * fabs(x[1] + 0.2);
	return 0;
}

static int rosen(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = 100 * pow(x[1] - x[0] * x[0], 2) + pow(1 - x[0], 2);
	raw[1] = x[0] * x[0] + x[1] * x[1];
	return 0;
}

static int spike(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = 1 + 0.1 * x[0] + (fabs(x[0] - 0.3) < 0.02 ? 2 - 50 * fabs(x[0] - 0.3) : 0);
	return 0;
}

static void box2(struct optim_problem *p, double lo, double hi)
{
	memset(p, 0, sizeof(*p));
	p->n_var = 2;
	p->lo[0] = p->lo[1] = lo;
	p->hi[0] = p->hi[1] = hi;
	p->n_obj = 1;
	p->obj_raw[0] = 0;
	p->obj_sign[0] = 1;
	p->obj_scale[0] = 1;
	p->obj_weight[0] = 1;
}

static void h_save(void *ud, const struct strbuf *s) { (void)ud; (void)s; }
static void h_report(void *ud, int g, const struct algo_point *p, int n, int f,
		     int force)
{
	(void)ud; (void)g; (void)p; (void)n; (void)f; (void)force;
}
static int h_due(void *ud, int g) { (void)ud; (void)g; return 0; }

/* Run algorithm name on p: the best point's x and f (minimised), its
 * feasibility. */
static int drive(const char *name, const struct optim_problem *p, int pop,
		 int gens, uint64_t seed, double *x, double *f, long *evals)
{
	const struct algo *a = algo_find(name);
	struct optim_eval *ev = optim_eval_new(p, 2);
	struct algo_opts o;
	struct algo_host h;
	struct algo_result r;
	double F[1], CV[1];
	int feasible = 0;

	memset(&o, 0, sizeof(o));
	o.pop = pop;
	o.gens = gens;
	o.starts = 8;
	o.max_iter = 100;
	o.stall = 1000;
	o.tol = 1e-9;
	o.cx = 0.9;
	o.seed = seed;
	memset(&h, 0, sizeof(h));
	h.ev = ev;
	h.o = &o;
	h.save = h_save;
	h.report = h_report;
	h.report_due = h_due;
	algo_result_init(&r);
	if (a && a->run(&h, &r) == 0 && r.has_best) {
		memcpy(x, r.best.x, p->n_var * sizeof(double));
		optim_eval_points(ev, 1, x, NULL, F, NULL, CV);
		*f = F[0];
		feasible = r.best.feasible;
	}
	*evals = optim_eval_requested(ev);
	algo_result_release(&r);
	optim_eval_free(ev);
	return feasible;
}

int main(void)
{
	struct optim_problem p;
	struct optim_eval *ev;
	struct sqp_opts o;
	struct sqp_point pts[8];
	double x[OPTIM_MAX_VAR], f;
	long evals;
	int b;

	/* the Latin hypercube */
	box2(&p, -5, 5);
	p.n_var = 3;
	p.lo[2] = 0;
	p.hi[2] = 1;
	sqp_opts_default(&o);
	o.starts = 10;
	for (int i = 0; i < 3; i++) {
		int hit[10] = {0}, once = 1;
		for (int k = 0; k < 10; k++) {
			sqp_start_point(&p, &o, k, x);
			int s = (int)floor((x[i] - p.lo[i]) / (p.hi[i] - p.lo[i]) * 10);
			if (s >= 0 && s < 10)
				hit[s]++;
		}
		for (int s = 0; s < 10; s++)
			once &= hit[s] == 1;
		CHECK(once, "Latin hypercube: variable %d has one start in each of 10 strata", i);
	}

	/* COBYLA on the constrained quadratic */
	box2(&p, -5, 5);
	p.eval = quad;
	p.n_raw = 2;
	p.n_con = 1;
	p.con_raw[0] = 1;
	p.con_lo[0] = NAN;
	p.con_hi[0] = 1;
	ev = optim_eval_new(&p, 2);
	sqp_opts_default(&o);
	o.method = SQP_COBYLA;
	b = sqp_multistart(ev, &o, pts);
	CHECK(fabs(pts[b].x[0]) < 1e-3 && fabs(pts[b].x[1] - 1) < 1e-3 && pts[b].cv <= 0,
	      "cobyla: constrained quadratic x = (%g, %g), want (0, 1)", pts[b].x[0],
	      pts[b].x[1]);
	CHECK(fabs(pts[b].f - 2.0) < 4e-3, "cobyla: constrained quadratic f %g, want 2",
	      pts[b].f);
	optim_eval_free(ev);
	/* BOBYQA: bounds only (a constraint is a penalty, not exact: not
	 * tested as exact), the unconstrained optimum (1, 2) */
	p.n_con = 0;
	ev = optim_eval_new(&p, 2);
	o.method = SQP_BOBYQA;
	b = sqp_multistart(ev, &o, pts);
	CHECK(fabs(pts[b].x[0] - 1) < 1e-3 && fabs(pts[b].x[1] - 2) < 1e-3,
	      "bobyqa: quadratic x = (%g, %g), want (1, 2)", pts[b].x[0], pts[b].x[1]);
	optim_eval_free(ev);

	/* the kink: auto picks COBYLA on a problem marked non-smooth */
	box2(&p, -1, 1);
	p.eval = kink;
	p.n_raw = 1;
	p.nonsmooth = 1;
	sqp_opts_default(&o);
	CHECK(sqp_method(&p, &o) == SQP_COBYLA, "auto: COBYLA on a non-smooth problem");
	p.nonsmooth = 0;
	CHECK(sqp_method(&p, &o) == SQP_SLSQP, "auto: SLSQP on a smooth one");
	p.nonsmooth = 1;
	ev = optim_eval_new(&p, 2);
	b = sqp_multistart(ev, &o, pts);
	CHECK(fabs(pts[b].x[0] - 0.3) < 1e-3 && fabs(pts[b].x[1] + 0.2) < 1e-3,
	      "kink: COBYLA x = (%g, %g), want (0.3, -0.2)", pts[b].x[0], pts[b].x[1]);
	printf("kink: COBYLA f %.2e, %ld evaluations\n", pts[b].f, optim_eval_requested(ev));
	optim_eval_free(ev);

	/* the narrow constrained ridge */
	box2(&p, -2, 2);
	p.eval = rosen;
	p.n_raw = 2;
	p.n_con = 1;
	p.con_raw[0] = 1;
	p.con_lo[0] = NAN;
	p.con_hi[0] = 1;
	for (uint64_t seed = 1; seed <= 5; seed++) {
		int feas = drive("de", &p, 40, 150, seed, x, &f, &evals);
		CHECK(feas && fabs(f - 0.045675) < 2e-3,
		      "de seed %d: constrained Rosenbrock f %.6f at (%.4f, %.4f), want "
		      "0.045675", (int)seed, f, x[0], x[1]);
		printf("de seed %d: f %.6f at (%.4f, %.4f), %ld evaluations\n", (int)seed,
		       f, x[0], x[1], evals);
	}
	{
		int feas = drive("hybrid", &p, 40, 40, 1, x, &f, &evals);
		CHECK(feas && fabs(f - 0.045675) < 1e-4 && fabs(x[0] - 0.7864) < 1e-3 &&
		      fabs(x[1] - 0.6177) < 1e-3,
		      "hybrid: constrained Rosenbrock f %.6f at (%.4f, %.4f)", f, x[0], x[1]);
	}

	/* the spike beside a plateau (maximised) */
	memset(&p, 0, sizeof(p));
	p.n_var = 1;
	p.lo[0] = 0;
	p.hi[0] = 1;
	p.n_obj = 1;
	p.obj_sign[0] = -1;
	p.obj_scale[0] = 1;
	p.obj_weight[0] = 1;
	p.n_raw = 1;
	p.eval = spike;
	{
		int found = 0;
		for (uint64_t seed = 1; seed <= 5; seed++) {
			drive("de", &p, 30, 60, seed, x, &f, &evals);
			found += -f > 2.2;
		}
		CHECK(found >= 4, "de finds the spike for %d of 5 seeds (want >= 4)", found);
	}
	TEST_MAIN_END();
}
