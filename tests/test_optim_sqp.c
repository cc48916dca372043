/*
 * SLSQP (optim/sqp.c) on problems with known answers:
 *  - a bound-constrained quadratic, min (x-1)^2 + (y-2)^2 on [-5, 5]^2
 *    with x + y <= 1: optimum (0, 1), f = 2 (the constraint is active);
 *  - the same with x >= 2 forced by the box [2, 5] x [-5, 5] and the
 *    constraint x^2 + y^2 <= 9 (a lower bound on a raw output used as
 *    "min"): optimum (2, 2), f = 1;
 *  - Rosenbrock in 2-D on [-2, 2]^2, optimum (1, 1), f = 0;
 *  - Rosenbrock in the unit disc x^2 + y^2 <= 1 (the constrained example
 *    of MATLAB's fmincon docs): optimum (0.7864, 0.6177), f = 0.045675.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/problem.h"
#include "../optim/sqp.h"

static int quad(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
	raw[1] = x[0] + x[1];
	raw[2] = x[0] * x[0] + x[1] * x[1];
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

static void box(struct optim_problem *p, double lo0, double hi0, double lo1,
		double hi1)
{
	p->n_var = 2;
	p->lo[0] = lo0;
	p->hi[0] = hi0;
	p->lo[1] = lo1;
	p->hi[1] = hi1;
	p->n_obj = 1;
	p->obj_raw[0] = 0;
	p->obj_sign[0] = 1;
}

static void con(struct optim_problem *p, int raw, double lo, double hi)
{
	p->con_raw[p->n_con] = raw;
	p->con_lo[p->n_con] = lo;
	p->con_hi[p->n_con] = hi;
	p->n_con++;
}

int main(void)
{
	struct optim_problem p;
	struct optim_eval *ev;
	struct sqp_opts o;
	struct sqp_point pts[8];
	int b;

	sqp_opts_default(&o);

	memset(&p, 0, sizeof(p));
	box(&p, -5, 5, -5, 5);
	p.eval = quad;
	p.n_raw = 3;
	con(&p, 1, NAN, 1);
	ev = optim_eval_new(&p, 2);
	b = sqp_multistart(ev, &o, pts);
	/* tolerances: SLSQP with central differences (exact for quadratics)
	 * converges to ~1e-6 in x */
	CHECK(fabs(pts[b].x[0] - 0) < 1e-4 && fabs(pts[b].x[1] - 1) < 1e-4,
	      "quadratic + linear constraint: x = (%g, %g), want (0, 1)",
	      pts[b].x[0], pts[b].x[1]);
	CHECK_NEAR(pts[b].f, 2.0, 1e-5, "quadratic optimum f");
	CHECK(pts[b].cv == 0, "quadratic optimum feasible (cv %g)", pts[b].cv);
	for (int k = 0; k < o.starts; k++)
		CHECK(fabs(pts[k].f - 2.0) < 1e-4,
		      "convex problem: every start ends at the optimum (start %d: %g)",
		      k, pts[k].f);
	CHECK(optim_eval_computed(ev) < optim_eval_requested(ev) ||
	      optim_eval_computed(ev) == optim_eval_requested(ev),
	      "computed <= requested");
	optim_eval_free(ev);

	memset(&p, 0, sizeof(p));
	box(&p, 2, 5, -5, 5);
	p.eval = quad;
	p.n_raw = 3;
	con(&p, 2, NAN, 9);
	con(&p, 1, 3.5, NAN); /* x + y >= 3.5 with x = 2 at the bound: y >= 1.5 */
	ev = optim_eval_new(&p, 1);
	b = sqp_multistart(ev, &o, pts);
	CHECK(fabs(pts[b].x[0] - 2) < 1e-4 && fabs(pts[b].x[1] - 2) < 1e-4,
	      "quadratic on a bound: x = (%g, %g), want (2, 2)", pts[b].x[0],
	      pts[b].x[1]);
	CHECK_NEAR(pts[b].f, 1.0, 1e-5, "bound optimum f");
	optim_eval_free(ev);

	memset(&p, 0, sizeof(p));
	box(&p, -2, 2, -2, 2);
	p.eval = rosen;
	p.n_raw = 2;
	o.max_iter = 400;
	ev = optim_eval_new(&p, 2);
	b = sqp_multistart(ev, &o, pts);
	/* finite differences with h = 1e-4 of the range: ~1e-4 in x */
	CHECK(fabs(pts[b].x[0] - 1) < 1e-3 && fabs(pts[b].x[1] - 1) < 2e-3,
	      "rosenbrock: x = (%g, %g), want (1, 1)", pts[b].x[0], pts[b].x[1]);
	CHECK(pts[b].f < 1e-6, "rosenbrock: f = %g, want < 1e-6", pts[b].f);
	optim_eval_free(ev);

	con(&p, 1, NAN, 1.0);
	ev = optim_eval_new(&p, 2);
	b = sqp_multistart(ev, &o, pts);
	CHECK(fabs(pts[b].x[0] - 0.7864) < 1e-3 && fabs(pts[b].x[1] - 0.6177) < 1e-3,
	      "rosenbrock in the unit disc: x = (%g, %g), want (0.7864, 0.6177)",
	      pts[b].x[0], pts[b].x[1]);
	CHECK_NEAR(pts[b].f, 0.045675, 1e-3, "rosenbrock in the unit disc f");
	CHECK(pts[b].cv == 0, "rosenbrock in the unit disc feasible");
	printf("rosenbrock disc: (%.6f, %.6f) f %.6g status %s iters %d, %ld evaluations\n",
	       pts[b].x[0], pts[b].x[1], pts[b].f, sqp_status_name(pts[b].status),
	       pts[b].iterations, optim_eval_computed(ev));
	optim_eval_free(ev);
	TEST_MAIN_END();
}
