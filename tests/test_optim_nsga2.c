/*
 * NSGA-II (optim/nsga2.c) on problems with known fronts:
 *  - ZDT1 and ZDT2 (Zitzler, Deb, Thiele 2000), 30 variables in [0, 1]:
 *    true fronts f2 = 1 - sqrt(f1) and f2 = 1 - f1^2 for f1 in [0, 1];
 *    hypervolume against (1.1, 1.1) is 0.1 + 2/3 + 0.11 = 0.876667 and
 *    0.1 + 1/3 + 0.11 = 0.543333 for the continuous fronts.  A set of N
 *    points cannot reach that (the staircase between points loses ~1/N
 *    of it: 0.6 % and 0.9 % at N = 100), so the run's hypervolume must be
 *    within 1 % of the true front sampled at the same number of points,
 *    evenly in f1, and within 2 % of the continuous one.
 *  - BNH (Binh and Korn 1997), constrained: x1 in [0, 5], x2 in [0, 3],
 *    f1 = 4 x1^2 + 4 x2^2, f2 = (x1 - 5)^2 + (x2 - 5)^2,
 *    (x1 - 5)^2 + x2^2 <= 25, (x1 - 8)^2 + (x2 + 3)^2 >= 7.7: every
 *    point feasible, and the hypervolume within 1 % of that of the
 *    non-dominated feasible points of a 601 x 361 grid.
 *  - TNK (Tanaka 1995), constrained with a disconnected front: every
 *    point feasible, on the boundary c1 = 0, and the hypervolume within
 *    1 % of that of the feasible points of a 1101 x 1101 grid.
 *  - same seed => same population bytes on 1 and 2 threads; a run
 *    restored at generation 10 from its population ends identical.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../common/err.h"
#include "../optim/front.h"
#include "../optim/nsga2.h"
#include "../optim/problem.h"

static int zdt1(void *ud, void *t, const double *x, double *raw)
{
	double g = 0;
	(void)ud;
	(void)t;
	for (int i = 1; i < 30; i++)
		g += x[i];
	g = 1 + 9 * g / 29;
	raw[0] = x[0];
	raw[1] = g * (1 - sqrt(x[0] / g));
	return 0;
}

static int zdt2(void *ud, void *t, const double *x, double *raw)
{
	double g = 0;
	(void)ud;
	(void)t;
	for (int i = 1; i < 30; i++)
		g += x[i];
	g = 1 + 9 * g / 29;
	raw[0] = x[0];
	raw[1] = g * (1 - pow(x[0] / g, 2));
	return 0;
}

static int bnh(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = 4 * x[0] * x[0] + 4 * x[1] * x[1];
	raw[1] = pow(x[0] - 5, 2) + pow(x[1] - 5, 2);
	raw[2] = pow(x[0] - 5, 2) + x[1] * x[1];
	raw[3] = pow(x[0] - 8, 2) + pow(x[1] + 3, 2);
	return 0;
}

static int tnk(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = x[0];
	raw[1] = x[1];
	raw[2] = x[0] * x[0] + x[1] * x[1] - 1 -
		 0.1 * cos(16 * atan2(x[0], x[1]));
	raw[3] = pow(x[0] - 0.5, 2) + pow(x[1] - 0.5, 2);
	return 0;
}

static void two_obj(struct optim_problem *p, int nv, double lo, double hi)
{
	memset(p, 0, sizeof(*p));
	p->n_var = nv;
	for (int i = 0; i < nv; i++) {
		p->lo[i] = lo;
		p->hi[i] = hi;
	}
	p->n_raw = 2;
	p->n_obj = 2;
	p->obj_raw[0] = 0;
	p->obj_raw[1] = 1;
	p->obj_sign[0] = p->obj_sign[1] = 1;
}

static void con(struct optim_problem *p, int raw, double lo, double hi)
{
	p->con_raw[p->n_con] = raw;
	p->con_lo[p->n_con] = lo;
	p->con_hi[p->n_con] = hi;
	p->n_con++;
}

/* Hypervolume of the final population's feasible non-dominated points. */
static double final_hv(const struct nsga2 *s, const double *ref, int *n_front,
		       int *all_feasible)
{
	int *keep = xmalloc(s->n * sizeof(int));
	double *f = xmalloc((size_t)s->n * s->nf * sizeof(double));
	int k = 0;
	*all_feasible = 1;
	for (int i = 0; i < s->n; i++) {
		if (s->cv[i] > 0) {
			*all_feasible = 0;
			continue;
		}
		memcpy(f + (size_t)k++ * s->nf, s->f + (size_t)i * s->nf,
		       s->nf * sizeof(double));
	}
	*n_front = front_filter(f, k, s->nf, keep);
	double hv = front_hypervolume(f, k, s->nf, ref);
	free(keep);
	free(f);
	return hv;
}

/* Hypervolume of the true front f2 = front(f1) sampled at n points. */
static double sampled_hv(double (*front)(double), int n, const double *ref)
{
	double *f = xmalloc((size_t)n * 2 * sizeof(double));
	for (int i = 0; i < n; i++) {
		f[2 * i] = (double)i / (n - 1);
		f[2 * i + 1] = front(f[2 * i]);
	}
	double hv = front_hypervolume(f, n, 2, ref);
	free(f);
	return hv;
}

static double zdt1_front(double f1)
{
	return 1 - sqrt(f1);
}

static double zdt2_front(double f1)
{
	return 1 - f1 * f1;
}

static void solve(const struct optim_problem *p, const struct nsga2_opts *o,
		  int workers, struct nsga2 *s, struct optim_eval **ev)
{
	*ev = optim_eval_new(p, workers);
	nsga2_init(s, *ev, o);
	nsga2_start(s);
	while (!nsga2_done(s))
		nsga2_step(s);
}

int main(void)
{
	struct optim_problem p;
	struct nsga2_opts o;
	struct nsga2 s, s2;
	struct optim_eval *ev, *ev2;
	const double ref[2] = {1.1, 1.1};
	int nfront, feas;
	double hv;

	nsga2_opts_default(&o);
	o.pop = 100;
	o.generations = 250;

	two_obj(&p, 30, 0, 1);
	p.eval = zdt1;
	solve(&p, &o, 2, &s, &ev);
	hv = final_hv(&s, ref, &nfront, &feas);
	double hv_true = sampled_hv(zdt1_front, nfront, ref);
	printf("zdt1: hypervolume %.6f (true front: %.6f at %d points, 0.876667 continuous), %ld evaluations\n",
	       hv, hv_true, nfront, optim_eval_computed(ev));
	CHECK_NEAR(hv, hv_true, 0.01, "zdt1 hypervolume vs the sampled true front");
	CHECK_NEAR(hv, 0.1 + 2.0 / 3 + 0.11, 0.02, "zdt1 hypervolume vs the continuous front");
	CHECK(nfront >= 90, "zdt1: %d non-dominated points of 100", nfront);
	nsga2_release(&s);
	optim_eval_free(ev);

	p.eval = zdt2;
	solve(&p, &o, 2, &s, &ev);
	hv = final_hv(&s, ref, &nfront, &feas);
	hv_true = sampled_hv(zdt2_front, nfront, ref);
	printf("zdt2: hypervolume %.6f (true front: %.6f at %d points, 0.543333 continuous)\n",
	       hv, hv_true, nfront);
	CHECK_NEAR(hv, hv_true, 0.01, "zdt2 hypervolume vs the sampled true front");
	CHECK_NEAR(hv, 0.1 + 1.0 / 3 + 0.11, 0.02, "zdt2 hypervolume vs the continuous front");
	nsga2_release(&s);
	optim_eval_free(ev);

	/* BNH against a brute-force grid front */
	two_obj(&p, 2, 0, 5);
	p.hi[1] = 3;
	p.n_raw = 4;
	p.eval = bnh;
	con(&p, 2, NAN, 25);
	con(&p, 3, 7.7, NAN);
	{
		int ng = 601 * 361, k = 0;
		double *f = xmalloc((size_t)ng * 2 * sizeof(double));
		const double bref[2] = {140, 50};
		for (int i = 0; i < 601; i++)
			for (int j = 0; j < 361; j++) {
				double x[2] = {5.0 * i / 600, 3.0 * j / 360}, r[4];
				bnh(NULL, NULL, x, r);
				if (r[2] <= 25 && r[3] >= 7.7) {
					f[2 * k] = r[0];
					f[2 * k + 1] = r[1];
					k++;
				}
			}
		double hv_grid = front_hypervolume(f, k, 2, bref);
		free(f);
		o.generations = 100;
		solve(&p, &o, 2, &s, &ev);
		hv = final_hv(&s, bref, &nfront, &feas);
		printf("bnh: hypervolume %.3f, grid front %.3f, %d points\n", hv,
		       hv_grid, nfront);
		CHECK(feas, "bnh: every final point feasible");
		CHECK_NEAR(hv, hv_grid, 0.01, "bnh hypervolume vs grid front");
		nsga2_release(&s);
		optim_eval_free(ev);
	}

	/* TNK: x in [0, pi]^2, c1 >= 0, c2 <= 0.5 */
	two_obj(&p, 2, 1e-12, M_PI);
	p.n_raw = 4;
	p.eval = tnk;
	con(&p, 2, 0, NAN);
	con(&p, 3, NAN, 0.5);
	/* population 200: a front of N points loses ~1/N to the staircase
	 * against the dense grid, and TNK keeps only ~3/4 of them */
	o.generations = 150;
	o.pop = 200;
	solve(&p, &o, 2, &s, &ev);
	hv = final_hv(&s, ref, &nfront, &feas);
	{
		int near = 0;
		for (int i = 0; i < s.n; i++) {
			double r[4];
			tnk(NULL, NULL, s.x + 2 * i, r);
			near += fabs(r[2]) < 0.02;
		}
		int ng = 1101, k = 0;
		double *f = xmalloc((size_t)ng * ng * 2 * sizeof(double));
		for (int i = 0; i < ng; i++)
			for (int j = 0; j < ng; j++) {
				double x[2] = {1e-12 + 1.1 * i / (ng - 1),
					       1e-12 + 1.1 * j / (ng - 1)}, r[4];
				tnk(NULL, NULL, x, r);
				if (r[2] >= 0 && r[3] <= 0.5) {
					f[2 * k] = r[0];
					f[2 * k + 1] = r[1];
					k++;
				}
			}
		double hv_grid = front_hypervolume(f, k, 2, ref);
		free(f);
		printf("tnk: hypervolume %.4f, grid front %.4f, %d points, %d on the boundary\n",
		       hv, hv_grid, nfront, near);
		CHECK(feas, "tnk: every final point feasible");
		/* |c1| < 0.02: on the boundary, where the TNK front lies */
		CHECK(near >= 180, "tnk: %d of 200 on the constraint boundary", near);
		CHECK_NEAR(hv, hv_grid, 0.01, "tnk hypervolume vs grid front");
	}
	nsga2_release(&s);
	optim_eval_free(ev);

	/* reproducibility across threads and through a restore */
	two_obj(&p, 30, 0, 1);
	p.eval = zdt1;
	o.generations = 30;
	o.pop = 100;
	o.seed = 5;
	solve(&p, &o, 1, &s, &ev);
	solve(&p, &o, 2, &s2, &ev2);
	CHECK(memcmp(s.x, s2.x, (size_t)s.n * s.nv * sizeof(double)) == 0 &&
	      optim_eval_computed(ev) == optim_eval_computed(ev2),
	      "same seed: same population on 1 and 2 threads");
	nsga2_release(&s2);
	optim_eval_free(ev2);
	{
		struct nsga2 a;
		struct optim_eval *eva = optim_eval_new(&p, 2);
		struct nsga2_opts oa = o;
		nsga2_init(&a, eva, &oa);
		nsga2_start(&a);
		while (a.gen < 10)
			nsga2_step(&a);
		double *x10 = xmalloc((size_t)a.n * a.nv * sizeof(double));
		memcpy(x10, a.x, (size_t)a.n * a.nv * sizeof(double));
		nsga2_release(&a);
		optim_eval_free(eva);
		eva = optim_eval_new(&p, 1);
		nsga2_init(&a, eva, &oa);
		nsga2_restore(&a, 10, x10);
		while (!nsga2_done(&a))
			nsga2_step(&a);
		CHECK(memcmp(s.x, a.x, (size_t)s.n * s.nv * sizeof(double)) == 0,
		      "restored at generation 10: same final population");
		free(x10);
		nsga2_release(&a);
		optim_eval_free(eva);
	}
	nsga2_release(&s);
	optim_eval_free(ev);
	TEST_MAIN_END();
}
