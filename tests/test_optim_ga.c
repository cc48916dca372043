/*
 * The real-coded GA (optim/ga.c) on problems with known answers:
 *  - 2-D Rastrigin on [-5.12, 5.12]^2, global minimum f = 0 at the origin
 *    among ~100 local minima: GA alone, then hybrid (GA + SLSQP);
 *  - a constrained quadratic, min x^2 + y^2 with x + y >= 1 (optimum
 *    (0.5, 0.5), f = 0.5), checking feasibility-first selection;
 *  - same seed => same result whatever the number of threads; stopping
 *    on stall.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../optim/ga.h"
#include "../optim/problem.h"
#include "../optim/sqp.h"

static int rastrigin(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = 20;
	for (int i = 0; i < 2; i++)
		raw[0] += x[i] * x[i] - 10 * cos(2 * M_PI * x[i]);
	return 0;
}

static int quad(void *ud, void *t, const double *x, double *raw)
{
	(void)ud;
	(void)t;
	raw[0] = x[0] * x[0] + x[1] * x[1];
	raw[1] = x[0] + x[1];
	return 0;
}

static void run(struct optim_problem *p, const struct ga_opts *o, int workers,
		double *best, double *fbest, int *gens, int *state, long *evals)
{
	struct optim_eval *ev = optim_eval_new(p, workers);
	struct ga s;
	ga_init(&s, ev, o);
	ga_start(&s);
	while (!ga_done(&s))
		ga_step(&s);
	int b = ga_best(&s);
	memcpy(best, s.x + (size_t)b * s.nv, s.nv * sizeof(double));
	*fbest = s.f[b];
	*gens = s.gen;
	*state = s.state;
	*evals = optim_eval_computed(ev);
	ga_release(&s);
	optim_eval_free(ev);
}

int main(void)
{
	struct optim_problem p;
	struct ga_opts o;
	double x[2], x2[2], f, f2;
	int gens, gens2, st, st2;
	long ev1, ev2;

	memset(&p, 0, sizeof(p));
	p.n_var = 2;
	p.lo[0] = p.lo[1] = -5.12;
	p.hi[0] = p.hi[1] = 5.12;
	p.n_raw = 1;
	p.n_obj = 1;
	p.obj_sign[0] = 1;
	p.eval = rastrigin;
	ga_opts_default(&o);
	o.pop = 100;
	o.generations = 150;
	o.stall_generations = 50;
	int hits = 0;
	for (int seed = 1; seed <= 5; seed++) {
		o.seed = seed;
		run(&p, &o, 1, x, &f, &gens, &st, &ev1);
		printf("rastrigin seed %d: (%.5f, %.5f) f %.3g after %d generations (%s), %ld evaluations\n",
		       seed, x[0], x[1], f, gens, ga_state_name(st), ev1);
		/* within tolerance: the global basin (|x| < 0.05) and f < 0.01 */
		hits += fabs(x[0]) < 0.05 && fabs(x[1]) < 0.05 && f < 0.01;
	}
	CHECK(hits >= 4, "rastrigin 2-D: GA reached the global minimum for %d of 5 seeds", hits);

	/* hybrid: SLSQP from the GA's best polishes to ~1e-6 */
	{
		struct optim_eval *ev = optim_eval_new(&p, 2);
		struct sqp_opts so;
		struct sqp_point sp;
		o.seed = 1;
		run(&p, &o, 2, x, &f, &gens, &st, &ev1);
		sqp_opts_default(&so);
		sqp_local(ev, &so, x, &sp);
		CHECK(fabs(sp.x[0]) < 1e-4 && fabs(sp.x[1]) < 1e-4 && sp.f < 1e-6,
		      "hybrid on rastrigin: (%g, %g) f %g", sp.x[0], sp.x[1], sp.f);
		optim_eval_free(ev);
	}

	/* the same seed on 1 and 2 threads: identical */
	o.seed = 7;
	run(&p, &o, 1, x, &f, &gens, &st, &ev1);
	run(&p, &o, 2, x2, &f2, &gens2, &st2, &ev2);
	CHECK(memcmp(x, x2, sizeof(x)) == 0 && f == f2 && gens == gens2 && ev1 == ev2,
	      "same seed, 1 vs 2 threads: identical (%g vs %g, %ld vs %ld evaluations)",
	      f, f2, ev1, ev2);
	o.seed = 8;
	run(&p, &o, 1, x2, &f2, &gens2, &st2, &ev2);
	CHECK(memcmp(x, x2, sizeof(x)) != 0, "another seed: another run");

	/* stall: a flat problem stops after stall_generations */
	o.generations = 500;
	o.stall_generations = 30;
	p.eval = quad;
	p.n_raw = 2;
	p.n_con = 1;
	p.con_raw[0] = 1;
	p.con_lo[0] = 1;
	p.con_hi[0] = NAN;
	p.lo[0] = p.lo[1] = -2;
	p.hi[0] = p.hi[1] = 2;
	o.tolerance = 1e-6;
	o.seed = 1;
	run(&p, &o, 2, x, &f, &gens, &st, &ev1);
	printf("constrained quadratic: (%.5f, %.5f) f %.6f after %d generations (%s)\n",
	       x[0], x[1], f, gens, ga_state_name(st));
	/* GA alone: 1e-2 on f, and feasible */
	CHECK(fabs(f - 0.5) < 1e-2 && x[0] + x[1] >= 1 - 1e-6,
	      "constrained quadratic: f %g, x + y = %g", f, x[0] + x[1]);
	CHECK(st == GA_STALL && gens < 500, "stopped on stall (%s after %d)",
	      ga_state_name(st), gens);
	TEST_MAIN_END();
}
