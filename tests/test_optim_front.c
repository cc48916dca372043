/*
 * optim/front.c: dominance, non-dominated sorting, crowding, and the
 * exact hypervolume in 2-D and 3-D against cases computed by hand and a
 * Monte Carlo estimate; and the evaluator's cache (a point asked for
 * twice is computed once, on any number of threads).
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/front.h"
#include "../optim/problem.h"
#include "../optim/rng.h"

static int calls;

static int sq(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	__atomic_add_fetch(&calls, 1, __ATOMIC_RELAXED);
	raw[0] = x[0] * x[0];
	return 0;
}

int main(void)
{
	const double a[2] = {1, 2}, b[2] = {2, 1}, c[2] = {2, 2};
	CHECK(front_dominates(a, c, 2) && !front_dominates(c, a, 2),
	      "(1,2) dominates (2,2)");
	CHECK(!front_dominates(a, b, 2) && !front_dominates(b, a, 2),
	      "(1,2) and (2,1) incomparable");
	CHECK(!front_dominates(a, a, 2), "a point does not dominate itself");
	CHECK(front_cdominates(c, 0, a, 0.5, 2), "feasible beats infeasible");
	CHECK(front_cdominates(c, 0.1, a, 0.5, 2), "smaller violation wins");

	/* 2-D: (1,2), (2,1), (2,2) against (3,3): 2 + 2 - 1 = 3 */
	double f2[6] = {1, 2, 2, 1, 2, 2};
	const double r2[2] = {3, 3};
	CHECK_NEAR(front_hypervolume(f2, 3, 2, r2), 3.0, 1e-12, "2-D hypervolume");
	int keep[3], rank[3];
	CHECK(front_filter(f2, 3, 2, keep) == 2 && !keep[2], "filter drops (2,2)");
	CHECK(front_sort(f2, NULL, 3, 2, rank) == 2 && rank[0] == 0 &&
	      rank[1] == 0 && rank[2] == 1, "two fronts");
	int idx[2] = {0, 1};
	double d[2];
	front_crowding(f2, 2, idx, 2, d);
	CHECK(isinf(d[0]) && isinf(d[1]), "front ends are infinitely crowded-apart");

	/* 3-D: boxes [1,3]x[2,3]x[2,3] ... against (3,3,3):
	 * (1,2,2): 2*1*1 = 2; (2,1,2): 1*2*1 = 2; (2,2,1): 1*1*2 = 2;
	 * pairwise overlaps: each [2,3]^2 x [.,3] union = 1 each, triple 1:
	 * 6 - 3 + 1 = 4 */
	double f3[9] = {1, 2, 2, 2, 1, 2, 2, 2, 1};
	const double r3[3] = {3, 3, 3};
	CHECK_NEAR(front_hypervolume(f3, 3, 3, r3), 4.0, 1e-12, "3-D hypervolume");
	/* a point outside the reference adds nothing */
	double f4[12] = {1, 2, 2, 2, 1, 2, 2, 2, 1, 0, 0, 5};
	CHECK_NEAR(front_hypervolume(f4, 4, 3, r3), 4.0, 1e-12,
		   "point past the reference ignored");
	/* 3-D random set vs Monte Carlo (1e6 samples: ~0.2 % standard error) */
	{
		struct rng r;
		double pts[30 * 3], ref[3] = {1, 1, 1};
		rng_init(&r, 3, 0, 0);
		for (int i = 0; i < 30; i++) {
			double u = rng_uniform(&r), v = rng_uniform(&r);
			pts[3 * i] = u * 0.8;
			pts[3 * i + 1] = v * 0.8;
			pts[3 * i + 2] = 0.9 - 0.5 * (u + v) * 0.8 + 0.05 * rng_uniform(&r);
		}
		long hit = 0, n = 1000000;
		for (long s = 0; s < n; s++) {
			double q[3] = {rng_uniform(&r), rng_uniform(&r), rng_uniform(&r)};
			for (int i = 0; i < 30; i++)
				if (pts[3 * i] <= q[0] && pts[3 * i + 1] <= q[1] &&
				    pts[3 * i + 2] <= q[2]) {
					hit++;
					break;
				}
		}
		double hv = front_hypervolume(pts, 30, 3, ref);
		printf("3-D hypervolume %.5f, Monte Carlo %.5f\n", hv, (double)hit / n);
		CHECK_NEAR(hv, (double)hit / n, 0.01, "3-D hypervolume vs Monte Carlo");
	}

	/* cache: 8 points with 3 distinct values, on 2 threads */
	struct optim_problem p;
	memset(&p, 0, sizeof(p));
	p.n_var = 1;
	p.lo[0] = -1;
	p.hi[0] = 1;
	p.n_raw = 1;
	p.n_obj = 1;
	p.obj_sign[0] = -1;
	p.eval = sq;
	struct optim_eval *ev = optim_eval_new(&p, 2);
	double x[8] = {0.5, -0.5, 0.5, 0.25, 0.25, -0.5, 0.5, 0.5}, f[8];
	optim_eval_points(ev, 8, x, NULL, f, NULL, NULL);
	CHECK(calls == 3 && optim_eval_computed(ev) == 3 &&
	      optim_eval_requested(ev) == 8, "3 distinct of 8 computed (%d)", calls);
	CHECK(f[0] == -0.25 && f[3] == -0.0625, "maximised objective negated");
	optim_eval_points(ev, 8, x, NULL, f, NULL, NULL);
	CHECK(calls == 3, "second batch served from the cache");
	double raw;
	int ok;
	CHECK(optim_eval_lookup(ev, x + 3, &raw, &ok) && ok && raw == 0.0625,
	      "lookup");
	optim_eval_free(ev);
	TEST_MAIN_END();
}
