/*
 * optim_quality: how often each optimiser of the algorithm table reaches
 * the known optimum of analytic problems, and at what cost; and NSGA-II's
 * fronts against the true fronts of ZDT1, ZDT2 and DTLZ2 (3 objectives).
 * Printed by bench/optim_quality.sh (make bench).
 *
 * Single-objective problems (minimised, known optima):
 *   rosen-disc  Rosenbrock in the disc x^2 + y^2 <= 1 on [-2, 2]^2:
 *               f* = 0.045675 at (0.7864, 0.6177) (a narrow curved ridge
 *               ending on the constraint)
 *   rosen4      Rosenbrock in 4-D on [-2, 2]^4 with sum x <= 3.5 (active:
 *               the free optimum (1, 1, 1, 1) sums to 4): f* the best any
 *               run reached (*)
 *   g06         Floudas' G06: min (x1-10)^3 + (x2-20)^3, (x1-5)^2 +
 *               (x2-5)^2 >= 100, (x1-6)^2 + (x2-5)^2 <= 82.81, x1 in
 *               [13, 100], x2 in [0, 100]: f* = -6961.81388 (a sliver)
 *   rastrigin   10 n + sum (x^2 - 10 cos 2 pi x), n = 3 on [-5.12, 5.12]^3,
 *               x1 + x2 >= 1 (many local minima; the best near (1, 0, 0),
 *               f just under 1): f* the best any run reached (*)
 *   spike       max 1 + 0.1 x + (a spike of height 2, width 0.04, at 0.3)
 *               on [0, 1]: f* = -3.03
 * "reached": f <= f* + tol, tol = 1e-3 max(1, |f*|), and feasible.
 * Fronts: NSGA-II 100 x 250 (ZDT1, ZDT2: 30 variables) and 100 x 200
 * (DTLZ2: 12 variables, 3 objectives), the mean and worst distance of the
 * front's points to the true front and the hypervolume against (1.1, ...)
 * as a share of the true front's (a dense sample of it).
 *
 *   optim_quality [SEEDS]   (5)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../optim/algo.h"
#include "../optim/front.h"
#include "../optim/problem.h"

static int rosen_disc(void *ud, void *t, const double *x, double *raw)
{
	(void)ud, (void)t;
	raw[0] = 100 * pow(x[1] - x[0] * x[0], 2) + pow(1 - x[0], 2);
	raw[1] = x[0] * x[0] + x[1] * x[1];
	return 0;
}

static int rosen4(void *ud, void *t, const double *x, double *raw)
{
	(void)ud, (void)t;
	raw[0] = 0;
	raw[1] = 0;
	for (int i = 0; i < 3; i++)
		raw[0] += 100 * pow(x[i + 1] - x[i] * x[i], 2) + pow(1 - x[i], 2);
	for (int i = 0; i < 4; i++)
		raw[1] += x[i];
	return 0;
}

static int g06(void *ud, void *t, const double *x, double *raw)
{
	(void)ud, (void)t;
	raw[0] = pow(x[0] - 10, 3) + pow(x[1] - 20, 3);
	raw[1] = pow(x[0] - 5, 2) + pow(x[1] - 5, 2);
	raw[2] = pow(x[0] - 6, 2) + pow(x[1] - 5, 2);
	return 0;
}

static int rastrigin(void *ud, void *t, const double *x, double *raw)
{
	(void)ud, (void)t;
	raw[0] = 30;
	for (int i = 0; i < 3; i++)
		raw[0] += x[i] * x[i] - 10 * cos(2 * M_PI * x[i]);
	raw[1] = x[0] + x[1];
	return 0;
}

static int spike(void *ud, void *t, const double *x, double *raw)
{
	(void)ud, (void)t;
	raw[0] = 1 + 0.1 * x[0] + (fabs(x[0] - 0.3) < 0.02 ? 2 - 50 * fabs(x[0] - 0.3) : 0);
	return 0;
}

static void h_save(void *ud, const struct strbuf *s) { (void)ud, (void)s; }
static void h_report(void *ud, int g, const struct algo_point *p, int n, int f,
		     int force)
{
	(void)ud, (void)g, (void)p, (void)n, (void)f, (void)force;
}
static int h_due(void *ud, int g) { (void)ud, (void)g; return 0; }

static void opts(struct algo_opts *o, const struct algo *a, uint64_t seed)
{
	memset(o, 0, sizeof(*o));
	o->pop = a->default_pop;
	o->gens = a->default_gens;
	o->starts = 8;
	o->max_iter = 100;
	o->stall = 30;
	o->tol = 1e-6;
	o->cx = 0.8;
	o->seed = seed;
	o->has_ref = 0;
}

/* One run: 0 with the best f (minimised) and its feasibility. */
static int run1(const struct algo *a, const struct optim_problem *p,
		uint64_t seed, double *f, int *feas, long *evals)
{
	struct optim_eval *ev = optim_eval_new(p, 1);
	struct algo_opts o;
	struct algo_host h;
	struct algo_result r;
	struct optim_problem q = *p;
	int rc;

	opts(&o, a, seed);
	memset(&h, 0, sizeof(h));
	h.ev = ev;
	h.o = &o;
	h.save = h_save;
	h.report = h_report;
	h.report_due = h_due;
	algo_result_init(&r);
	if (a->prepare)
		a->prepare(&q, &r);
	rc = a->run(&h, &r);
	if (rc == 0 && r.has_best) {
		double F[1], CV[1];
		optim_eval_points(ev, 1, r.best.x, NULL, F, NULL, CV);
		*f = F[0];
		*feas = CV[0] <= 0;
	} else {
		rc = -1;
	}
	*evals = optim_eval_requested(ev);
	algo_result_release(&r);
	optim_eval_free(ev);
	return rc;
}

static void con(struct optim_problem *p, int raw, double lo, double hi)
{
	p->con_raw[p->n_con] = raw;
	p->con_lo[p->n_con] = lo;
	p->con_hi[p->n_con] = hi;
	p->n_con++;
}

static void box(struct optim_problem *p, int n, double lo, double hi,
		int (*fn)(void *, void *, const double *, double *), int n_raw)
{
	memset(p, 0, sizeof(*p));
	p->n_var = n;
	for (int i = 0; i < n; i++) {
		p->lo[i] = lo;
		p->hi[i] = hi;
	}
	p->n_obj = 1;
	p->obj_sign[0] = 1;
	p->obj_scale[0] = 1;
	p->obj_weight[0] = 1;
	p->eval = fn;
	p->n_raw = n_raw;
}

/* ---- fronts ---- */

static int zdt(void *ud, void *t, const double *x, double *raw)
{
	int kind = *(int *)ud, n = 30;
	double g = 0;
	(void)t;
	for (int i = 1; i < n; i++)
		g += x[i];
	g = 1 + 9 * g / (n - 1);
	raw[0] = x[0];
	raw[1] = g * (1 - (kind == 1 ? sqrt(x[0] / g) : pow(x[0] / g, 2)));
	return 0;
}

static int dtlz2(void *ud, void *t, const double *x, double *raw)
{
	double g = 0;
	(void)ud, (void)t;
	for (int i = 2; i < 12; i++)
		g += (x[i] - 0.5) * (x[i] - 0.5);
	raw[0] = (1 + g) * cos(x[0] * M_PI / 2) * cos(x[1] * M_PI / 2);
	raw[1] = (1 + g) * cos(x[0] * M_PI / 2) * sin(x[1] * M_PI / 2);
	raw[2] = (1 + g) * sin(x[0] * M_PI / 2);
	return 0;
}

/* Distance of a point to the true front. */
static double front_dist(int kind, const double *f)
{
	if (kind == 3) /* the unit sphere's positive octant */
		return fabs(sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - 1);
	double best = INFINITY;
	for (int k = 0; k <= 2000; k++) {
		double a = k / 2000.0, b = kind == 1 ? 1 - sqrt(a) : 1 - a * a;
		double d = hypot(f[0] - a, f[1] - b);
		if (d < best)
			best = d;
	}
	return best;
}

static void front_case(const char *name, int kind, int seeds)
{
	const struct algo *a = algo_find("nsga2");
	struct optim_problem p;
	int nv = kind == 3 ? 12 : 30, m = kind == 3 ? 3 : 2;
	/* the true fronts' hypervolumes against ref (1.1, ...): ZDT1 2/3 +
	 * 0.1 * 1.1 * 2 - 0.01 ... computed numerically below */
	double ref[3] = {1.1, 1.1, 1.1}, hv_true = 0;

	memset(&p, 0, sizeof(p));
	p.n_var = nv;
	for (int i = 0; i < nv; i++)
		p.hi[i] = 1;
	p.n_obj = m;
	for (int i = 0; i < m; i++) {
		p.obj_raw[i] = i;
		p.obj_sign[i] = 1;
		p.obj_scale[i] = 1;
		p.obj_weight[i] = 1;
	}
	p.n_raw = m;
	p.eval = kind == 3 ? dtlz2 : zdt;
	p.ud = &kind;
	/* the true front's hypervolume: a dense sample of it */
	{
		int nt = kind == 3 ? 60 : 4000, k = 0;
		double *tf = malloc(sizeof(double) * m * (size_t)(nt + 1) * (nt + 1));
		if (kind == 3) {
			for (int i = 0; i <= nt; i++)
				for (int j = 0; j <= nt; j++, k++) {
					double u = i * M_PI / 2 / nt, v = j * M_PI / 2 / nt;
					tf[k * 3] = cos(u) * cos(v);
					tf[k * 3 + 1] = cos(u) * sin(v);
					tf[k * 3 + 2] = sin(u);
				}
		} else {
			for (int i = 0; i <= nt; i++, k++) {
				double a0 = (double)i / nt;
				tf[k * 2] = a0;
				tf[k * 2 + 1] = kind == 1 ? 1 - sqrt(a0) : 1 - a0 * a0;
			}
		}
		hv_true = front_hypervolume(tf, k, m, ref);
		free(tf);
	}
	for (int s = 1; s <= seeds; s++) {
		struct optim_eval *ev = optim_eval_new(&p, 1);
		struct algo_opts o;
		struct algo_host h;
		struct algo_result r;
		double gd = 0, worst = 0, hv = 0;

		opts(&o, a, (uint64_t)s);
		o.pop = 100;
		o.gens = kind == 3 ? 200 : 250;
		memset(&h, 0, sizeof(h));
		h.ev = ev;
		h.o = &o;
		h.save = h_save;
		h.report = h_report;
		h.report_due = h_due;
		algo_result_init(&r);
		if (a->run(&h, &r) == 0 && r.has_front && r.n_front > 0) {
			double *f = malloc(sizeof(double) * m * r.n_front);
			for (int i = 0; i < r.n_front; i++) {
				for (int j = 0; j < m; j++)
					f[i * m + j] = r.front[i].raw[j];
				double d = front_dist(kind, f + i * m);
				gd += d;
				if (d > worst)
					worst = d;
			}
			gd /= r.n_front;
			hv = front_hypervolume(f, r.n_front, m, ref);
			free(f);
		}
		printf("front %-6s nsga2 seed %d: %3d points, mean distance to the true front "
		       "%.2e (worst %.2e), hypervolume %.5f of the true %.5f (%.2f %%), "
		       "%ld evaluations\n", name, s, r.n_front, gd, worst, hv, hv_true,
		       100 * hv / hv_true, optim_eval_requested(ev));
		algo_result_release(&r);
		optim_eval_free(ev);
	}
}

int main(int argc, char **argv)
{
	int seeds = argc > 1 ? atoi(argv[1]) : 5;
	struct {
		const char *name;
		struct optim_problem p;
		double fstar;
	} cases[5];
	int nc = 0;

	box(&cases[nc].p, 2, -2, 2, rosen_disc, 2);
	con(&cases[nc].p, 1, NAN, 1);
	cases[nc].name = "rosen-disc";
	cases[nc++].fstar = 0.045675;

	box(&cases[nc].p, 4, -2, 2, rosen4, 2);
	con(&cases[nc].p, 1, NAN, 3.5);
	cases[nc].name = "rosen4";
	cases[nc++].fstar = NAN; /* from the runs: the best any reached */

	box(&cases[nc].p, 2, 0, 100, g06, 3);
	cases[nc].p.lo[0] = 13;
	con(&cases[nc].p, 1, 100, NAN);
	con(&cases[nc].p, 2, NAN, 82.81);
	cases[nc].name = "g06";
	cases[nc++].fstar = -6961.81388;

	box(&cases[nc].p, 3, -5.12, 5.12, rastrigin, 2);
	con(&cases[nc].p, 1, 1, NAN);
	cases[nc].name = "rastrigin";
	cases[nc++].fstar = NAN; /* two minima at x1 + x2 = 1: from the runs */

	box(&cases[nc].p, 1, 0, 1, spike, 1);
	cases[nc].p.obj_sign[0] = -1;
	cases[nc].name = "spike";
	cases[nc++].fstar = -3.03;

	printf("analytic problems, %d seeds each; reached: feasible and f <= f* + "
	       "1e-3 max(1, |f*|) (f* known, or the best of every run where marked *)\n",
	       seeds);
	for (int c = 0; c < nc; c++) {
		double fs[8][32];
		int fe[8][32];
		long ev[8][32];
		int na = 0;
		const struct algo *al[8];
		double fstar = cases[c].fstar;

		for (int k = 0; k < algo_count; k++) {
			const struct algo *a = &algo_table[k];
			if (a->min_obj > 1 || (a->flags & ALGO_WEIGHTS))
				continue;
			al[na] = a;
			for (int s = 0; s < seeds && s < 32; s++)
				if (run1(a, &cases[c].p, (uint64_t)s + 1, &fs[na][s], &fe[na][s],
					 &ev[na][s]))
					fe[na][s] = 0;
			na++;
		}
		int star = isnan(fstar);
		if (star)
			for (int k = 0; k < na; k++)
				for (int s = 0; s < seeds && s < 32; s++)
					if (fe[k][s] && (isnan(fstar) || fs[k][s] < fstar))
						fstar = fs[k][s];
		for (int k = 0; k < na; k++) {
			int hit = 0;
			double mev = 0, worst = -INFINITY;
			for (int s = 0; s < seeds && s < 32; s++) {
				double tol = 1e-3 * (fabs(fstar) > 1 ? fabs(fstar) : 1);
				hit += fe[k][s] && fs[k][s] <= fstar + tol;
				mev += ev[k][s];
				if (fs[k][s] > worst)
					worst = fs[k][s];
			}
			printf("%-10s %-7s reached %d/%d  f* %.6g%s  worst %.6g  evaluations %.0f\n",
			       cases[c].name, al[k]->name, hit, seeds, fstar, star ? "*" : "",
			       worst, mev / seeds);
		}
	}
	front_case("zdt1", 1, seeds < 3 ? seeds : 3);
	front_case("zdt2", 2, seeds < 3 ? seeds : 3);
	front_case("dtlz2", 3, seeds < 3 ? seeds : 3);
	return 0;
}
