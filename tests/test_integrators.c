/*
 * Cross-validation of the fast integrator (Dormand-Prince 5(4), dopri.c)
 * against the reference (CVODE Adams at rtol 1e-9, atol 1e-11: 1000x
 * tighter than the defaults) on every registered model at 35, 56 and
 * 80 km/h with its default design, and at the published designs:
 *   eidv  lambda1 0.3, lambda2 0.1, mu1 2, mu2 3 (SPEC 8's optimum)
 *   iv    lambda1 0.1, mu1 1.2
 *   id, ed  alpha, beta, gamma all 0 (no damper) and all 25 (the damping
 *         study's far corner)
 * Tolerances (issue 12): every scalar metric within 0.1 % of the
 * reference, every sampled history (each mass's x, v, a; deformation,
 * excursion; each element's force, stroke, stored, dissipated and viscous
 * energy) within 0.2 % of that history's peak magnitude, and the energy
 * balance of the fast run within 1e-5 of the initial kinetic energy, and
 * the same stops reached.  (Switch counts are printed, not compared: CVODE
 * may report one switch of the kamal models again at the instant of its
 * restart, e.g. three times at 65.979 ms at 80 km/h.)
 * The fast run must have been the fast integrator (no stiff fallback),
 * else the comparison would be CVODE against CVODE.  First, both
 * integrators against a closed-form solution with two switches.
 *
 * The load cases of SPEC 12 (models/collision.h), every model as the
 * subject at 56 km/h: against a 1.6x heavier bl head-on at 56 km/h, a
 * rigid 1400 kg trolley at 50 km/h, the MPDB face on it, the ODB face on
 * the fixed wall; and every model as the partner of bl.  The same metric
 * tolerance (0.1 %) on the subject's and the partner's metrics, the
 * energy balance over both sides within 1e-5.  The vehicle-to-vehicle
 * contact plate is stiff against damped fronts: there DP5 hands the run
 * to CVODE BDF (solve.c's fallback), which is then compared with CVODE
 * Adams at 1e-9; the count of such runs is printed.
 */
#include <stddef.h>
#include <string.h>
#include "test.h"
#include "../models/model.h"
#include "../models/solve.h"
#include "../models/metrics.h"
#include "../models/dopri.h"
#include "../models/collision.h"

#define METRIC_REL 1e-3     /* issue 12: metrics within 0.1 % */
#define PULSE_OF_PEAK 2e-3  /* issue 12: samples within 0.2 % of peak */
#define BALANCE_MAX 1e-5    /* issue 12: energy balance */

struct design_case {
	const char *model;
	int n;
	const char *name[4];
	double value[4];
};

static const struct design_case published[] = {
	{"eidv", 4, {"lambda1", "lambda2", "mu1", "mu2"}, {0.3, 0.1, 2, 3}},
	{"iv", 2, {"lambda1", "mu1"}, {0.1, 1.2}},
	{"id", 3, {"alpha", "beta", "gamma"}, {0, 0, 0}},
	{"ed", 3, {"alpha", "beta", "gamma"}, {0, 0, 0}},
	{"id", 3, {"alpha", "beta", "gamma"}, {25, 25, 25}},
	{"ed", 3, {"alpha", "beta", "gamma"}, {25, 25, 25}},
};

static double worst_metric, worst_pulse, worst_balance;

static int run(struct solver *s, const struct model *m, double v,
	       const double *des, const struct solve_opts *o,
	       struct trace *tr, struct metrics *mx)
{
	struct model_inst mi;
	struct target_pulse tp;
	struct err e;

	model_inst_prepare(&mi, m, v, 0, NULL, NULL, des, NULL);
	if (solve_run(s, &mi, o, tr, &e)) {
		CHECK(0, "%s %g km/h: %s", m->id, v, e.msg);
		return -1;
	}
	target_pulse_default(v, &tp);
	metrics_compute(&mi, tr, &tp, mx);
	return 0;
}

static void compare_metrics(const char *what, const struct metrics *a,
			    const struct metrics *b)
{
	for (int k = 0; metric_names[k]; k++) {
		double x, y;
		if (strcmp(metric_names[k], "energy_balance_error") == 0)
			continue; /* a residual, not a result: checked below */
		metric_get(a, metric_names[k], &x);
		metric_get(b, metric_names[k], &y);
		double rel = y != 0 ? fabs(x - y) / fabs(y) : fabs(x);
		if (rel > worst_metric)
			worst_metric = rel;
		CHECK(fabs(x - y) <= METRIC_REL * fabs(y),
		      "%s: %s %.9g vs reference %.9g (off %.3g %%)", what,
		      metric_names[k], x, y, 100 * rel);
	}
}

/* Column c of a history of n rows and w columns. */
static void compare_column(const char *what, const char *col, int k,
			   const double *a, const double *b, int n, int w)
{
	double peak = 0, off = 0;

	for (int i = 0; i < n; i++) {
		peak = fmax(peak, fabs(b[i * w + k]));
		off = fmax(off, fabs(a[i * w + k] - b[i * w + k]));
	}
	double rel = peak > 0 ? off / peak : off;
	if (rel > worst_pulse)
		worst_pulse = rel;
	if (rel > 1e-3)
		printf("  note %s: %s[%d] %.3g %% of peak\n", what, col, k, 100 * rel);
	CHECK(off <= PULSE_OF_PEAK * peak, "%s: %s[%d] off by %.3g %% of its peak %.6g",
	      what, col, k, 100 * rel, peak);
}

static void compare_pulses(const char *what, const struct trace *a,
			   const struct trace *b)
{
	int nm = b->n_masses, ne = b->n_elems, n = b->n;

	CHECK(a->n == n, "%s: %d samples vs %d", what, a->n, n);
	if (a->n != n)
		return;
	const struct { const char *name; const double *a, *b; int w; } col[] = {
		{"x", a->x, b->x, nm}, {"v", a->v, b->v, nm}, {"a", a->a, b->a, nm},
		{"deformation", a->deformation, b->deformation, 1},
		{"excursion", a->excursion, b->excursion, 1},
		{"force", a->force, b->force, ne}, {"stroke", a->stroke, b->stroke, ne},
		{"stored", a->stored, b->stored, ne}, {"diss", a->diss, b->diss, ne},
		{"visc", a->visc, b->visc, ne},
	};
	for (size_t c = 0; c < sizeof(col) / sizeof(*col); c++)
		for (int k = 0; k < col[c].w; k++)
			compare_column(what, col[c].name, k, col[c].a, col[c].b, n,
				       col[c].w);
}

static void cross_check(struct solver *s, const struct model *m, double v,
			const double *des, const char *label)
{
	struct solve_opts fast, ref;
	struct trace ta, tb;
	struct metrics ma, mb;
	char what[128];

	solve_opts_default(&fast);
	fast.integrator = SOLVE_DOPRI5;
	ref = fast;
	ref.integrator = SOLVE_CVODE;
	ref.rtol = 1e-9;
	ref.atol = 1e-11;
	trace_init(&ta);
	trace_init(&tb);
	snprintf(what, sizeof(what), "%s %s %g km/h", m->id, label, v);
	if (run(s, m, v, des, &fast, &ta, &ma) == 0 &&
	    run(s, m, v, des, &ref, &tb, &mb) == 0) {
		CHECK(strcmp(ta.method, "dopri5") == 0, "%s: fast run used %s",
		      what, ta.method);
		printf("%-28s dopri5 %4ld steps %5ld rhs %3ld switches | cvode %5ld "
		       "steps %3ld switches | HIC15 %9.4f / %9.4f  balance %+.1e\n",
		       what, ta.steps, ta.rhs_evals, ta.switches, tb.steps,
		       tb.switches, ma.hic15.value, mb.hic15.value,
		       ma.energy_balance_error);
		compare_metrics(what, &ma, &mb);
		compare_pulses(what, &ta, &tb);
		double bal = fabs(ma.energy_balance_error);
		worst_balance = fmax(worst_balance, bal);
		CHECK(bal <= BALANCE_MAX, "%s: energy balance %.3g", what,
		      ma.energy_balance_error);
		CHECK(ta.flags_any == tb.flags_any, "%s: stops reached %#x vs %#x",
		      what, ta.flags_any, tb.flags_any);
	}
	trace_release(&ta);
	trace_release(&tb);
}

static void design_of(const struct design_case *c, const struct model *m,
		      double *des)
{
	for (int k = 0; k < m->n_design; k++)
		des[k] = m->design[k].def;
	for (int k = 0; k < c->n; k++) {
		int i = model_design_index(m, c->name[k]);
		CHECK(i >= 0, "%s has design factor %s", m->id, c->name[k]);
		if (i >= 0)
			des[i] = c->value[k];
	}
}


/*
 * A model with a closed-form solution, to test the integrators
 * themselves: a unit mass on a spring, loaded from x = 0 at v0, unloading
 * on a stiffer line from its maximum crush, leaving the spring at the set:
 *   0 <= t <= t1:  x'' = -w0^2 x;     x = (v0 / w0) sin(w0 t)
 *                  t1 = pi / (2 w0) at v = 0 (root v, falls), x1 = v0 / w0
 *   t1 <= t <= t2: x'' = -w0^2 x1 - w1^2 (x - x1);   x = xp + A cos(w1 (t - t1))
 *                  with the set xp = x1 (1 - w0^2 / w1^2), A = x1 - xp;
 *                  t2 = t1 + pi / (2 w1) at x = xp (root x - xp, falls)
 *   t >= t2:       x'' = 0;  x = xp - A w1 (t - t2)
 * and a meter E' = v^2 (the element's "dissipated power", not acting on
 * the motion) whose integral is closed-form too:
 *   phase 1: v0^2 (t / 2 + sin(2 w0 t) / (4 w0))
 *   phase 2: + A^2 w1^2 (u / 2 - sin(2 w1 u) / (4 w1)), u = t - t1
 *   phase 3: + A^2 w1^2 (t - t2)
 * 10 Hz loading, 40 Hz unloading, 15 m/s: a crash pulse's scales.
 */
#define OSC_W0 (2 * M_PI * 10)
#define OSC_W1 (2 * M_PI * 40)
#define OSC_V0 15.0

static double osc_switch_t[4];
static int osc_switches;

static const struct model_elem osc_elems[] = {{"spring", "test spring", 0, 0, NULL, NULL}};
static const char *const osc_masses[] = {"mass"};

static double osc_x1(void) { return OSC_V0 / OSC_W0; }
static double osc_xp(void) { return osc_x1() * (1 - OSC_W0 * OSC_W0 / (OSC_W1 * OSC_W1)); }

static int osc_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	mi->mass[0] = 1;
	y[0] = 0;
	y[1] = mi->v0;
	md->s[0] = 0;
	osc_switches = 0;
	return 0;
}

static double osc_acc(const struct model_mode *md, const double *y)
{
	double x1 = osc_x1();
	if (md->s[0] == 0)
		return -OSC_W0 * OSC_W0 * y[0];
	if (md->s[0] == 1)
		return -OSC_W0 * OSC_W0 * x1 - OSC_W1 * OSC_W1 * (y[0] - x1);
	return 0;
}

static int osc_rhs(const struct model_inst *mi, const struct model_mode *md,
		   double t, const double *y, double *ydot)
{
	(void)mi, (void)t;
	ydot[0] = y[1];
	ydot[1] = osc_acc(md, y);
	return 0;
}

static void osc_roots(const struct model_inst *mi, const struct model_mode *md,
		      double t, const double *y, double *g)
{
	(void)mi, (void)t;
	g[0] = md->s[0] == 0 ? y[1] : 1;
	g[1] = md->s[0] == 1 ? y[0] - osc_xp() : 1;
}

static void osc_on_root(const struct model_inst *mi, struct model_mode *md,
			double t, double *y, const int *found)
{
	(void)mi, (void)y;
	if (found[0] < 0 || found[1] < 0) {
		md->s[0]++;
		if (osc_switches < 4)
			osc_switch_t[osc_switches++] = t;
	}
}

static void osc_outputs(const struct model_inst *mi, const struct model_mode *md,
			double t, const double *y, struct model_out *o)
{
	(void)mi, (void)t;
	memset(o, 0, sizeof(*o));
	o->acc[0] = osc_acc(md, y);
	o->deformation = y[0];
	o->stroke[0] = y[0];
	o->pdiss[0] = o->pvisc[0] = y[1] * y[1];
}

static const struct model osc_model = {
	.id = "osc", .title = "test oscillator", .version = "test",
	.n_masses = 1, .mass_names = osc_masses, .n_state = 2,
	.n_elems = 1, .elems = osc_elems, .n_roots = 2,
	.init = osc_init, .rhs = osc_rhs, .roots = osc_roots,
	.on_root = osc_on_root, .outputs = osc_outputs,
};

static void osc_exact(double t, double *x, double *e)
{
	double t1 = M_PI / (2 * OSC_W0), t2 = t1 + M_PI / (2 * OSC_W1);
	double xp = osc_xp(), A = osc_x1() - xp, w1 = OSC_W1, v0 = OSC_V0;
	double e1 = v0 * v0 * t1 / 2, e2 = A * A * w1 * w1 * (t2 - t1) / 2;

	if (t <= t1) {
		*x = v0 / OSC_W0 * sin(OSC_W0 * t);
		*e = v0 * v0 * (t / 2 + sin(2 * OSC_W0 * t) / (4 * OSC_W0));
	} else if (t <= t2) {
		double u = t - t1;
		*x = xp + A * cos(w1 * u);
		*e = e1 + A * A * w1 * w1 * (u / 2 - sin(2 * w1 * u) / (4 * w1));
	} else {
		*x = xp - A * w1 * (t - t2);
		*e = e1 + e2 + A * A * w1 * w1 * (t - t2);
	}
}

/* Against the closed form: the switch times, every sample of x and of the
 * meter's integral.  Tolerances: switch times to 1e-8 s (the root finder
 * works to 100 eps (t + h) on the dense output, whose error in v at
 * rtol 1e-8 is ~1e-7 m/s, over |v'| ~ 100 m/s^2: ~1e-9 s); samples to
 * 1e-6 of their peak (rtol 1e-8, global error ~100 x local). */
static void osc_check(struct solver *s, int integrator, double rtol)
{
	struct solve_opts o;
	struct model_inst mi;
	struct trace tr;
	struct err e;
	double t1 = M_PI / (2 * OSC_W0), t2 = t1 + M_PI / (2 * OSC_W1);
	double xmax = 0, emax = 0, xoff = 0, eoff = 0;

	solve_opts_default(&o);
	solve_opts_set_integrator(&o, integrator);
	o.rtol = rtol;
	o.atol = rtol * 1e-2;
	o.end_time_s = 0.05;
	memset(&mi, 0, offsetof(struct model_inst, priv));
	mi.m = &osc_model;
	mi.v0 = OSC_V0;
	trace_init(&tr);
	CHECK(solve_run(s, &mi, &o, &tr, &e) == 0, "oscillator runs: %s", e.msg);
	CHECK(osc_switches == 2, "%s: 2 switches, got %d", tr.method, osc_switches);
	CHECK(fabs(osc_switch_t[0] - t1) <= 1e-8, "%s: unload at %.12f s, exact %.12f",
	      tr.method, osc_switch_t[0], t1);
	CHECK(fabs(osc_switch_t[1] - t2) <= 1e-8, "%s: set at %.12f s, exact %.12f",
	      tr.method, osc_switch_t[1], t2);
	for (int i = 0; i < tr.n; i++) {
		double x, en;
		osc_exact(tr.t[i], &x, &en);
		xmax = fmax(xmax, fabs(x));
		emax = fmax(emax, fabs(en));
		xoff = fmax(xoff, fabs(tr.x[i] - x));
		eoff = fmax(eoff, fabs(tr.diss[i] - en));
	}
	printf("oscillator, %s at rtol %g: switches off %.2g / %.2g s, x off %.2g of "
	       "peak, meter off %.2g of peak, %ld steps\n", tr.method, rtol,
	       osc_switch_t[0] - t1, osc_switch_t[1] - t2, xoff / xmax,
	       eoff / emax, tr.steps);
	CHECK(xoff <= 1e-6 * xmax, "%s: x off by %.3g of its peak", tr.method, xoff / xmax);
	CHECK(eoff <= 1e-6 * emax, "%s: meter off by %.3g of its peak", tr.method,
	      eoff / emax);
	trace_release(&tr);
}


static double worst_lc_metric, worst_lc_balance;
static int lc_runs, lc_fallbacks;

static int lc_run(struct solver *s, const char *subject, const char *partner,
		  const struct collision_spec *sp, int integrator, double rtol,
		  struct metrics *mx, struct metrics *px, double *balance,
		  const char **method)
{
	static struct model_inst side[2], mi;
	static struct collision c;
	struct solve_opts o;
	struct trace tr, st;
	struct target_pulse tp;
	struct metrics all;
	struct err e;
	int rc = -1;

	trace_init(&tr);
	trace_init(&st);
	model_inst_prepare(&side[0], model_find(subject), 56, 0, NULL, NULL, NULL, NULL);
	if (partner)
		model_inst_prepare(&side[1], model_find(partner), 56,
				   strcmp(partner, "bl") == 0 ? 2400 : 0, NULL, NULL,
				   NULL, NULL);
	if (collision_prepare(&c, sp, &side[0], partner ? &side[1] : NULL, &mi, &e)) {
		CHECK(0, "%s vs %s: %s", subject, partner ? partner : "barrier", e.msg);
		goto out;
	}
	solve_opts_default(&o);
	solve_opts_set_integrator(&o, integrator);
	if (rtol > 0) {
		o.rtol = rtol;
		o.atol = rtol * 1e-2;
	}
	if (solve_run(s, &mi, &o, &tr, &e)) {
		CHECK(0, "%s vs %s: %s", subject, partner ? partner : "barrier", e.msg);
		goto out;
	}
	*method = tr.method;
	target_pulse_default(56, &tp);
	memset(&all, 0, sizeof(all));
	metrics_compute(&mi, &tr, &tp, &all);
	*balance = all.energy_balance_error;
	collision_side_trace(&c, &tr, 0, &st);
	memset(mx, 0, sizeof(*mx));
	metrics_compute(&side[0], &st, &tp, mx);
	memset(px, 0, sizeof(*px));
	if (partner) {
		collision_side_trace(&c, &tr, 1, &st);
		metrics_compute(&side[1], &st, &tp, px);
	}
	rc = 0;
out:
	trace_release(&tr);
	trace_release(&st);
	return rc;
}

static double lc_diff(const struct metrics *a, const struct metrics *b,
		      const char **which)
{
	double w = 0;
	for (int k = 0; metric_names[k]; k++) {
		double x, y;
		if (strcmp(metric_names[k], "energy_balance_error") == 0)
			continue;
		metric_get(a, metric_names[k], &x);
		metric_get(b, metric_names[k], &y);
		double rel = y != 0 ? fabs(x - y) / fabs(y) : fabs(x);
		/* a rebound velocity that is ~0 m/s is compared absolutely */
		if (fabs(y) < 1e-3)
			rel = fabs(x - y);
		if (rel > w) {
			w = rel;
			*which = metric_names[k];
		}
	}
	return w;
}

static void lc_cross_check(struct solver *s, const char *subject,
			   const char *partner, const struct collision_spec *sp,
			   const char *what)
{
	struct metrics fa, fp, ra, rp;
	double bal_fast, bal_ref;
	const char *mf = "", *mr = "", *w1 = "", *w2 = "";

	if (lc_run(s, subject, partner, sp, SOLVE_DOPRI5, 0, &fa, &fp, &bal_fast, &mf) ||
	    lc_run(s, subject, partner, sp, SOLVE_CVODE, 1e-9, &ra, &rp, &bal_ref, &mr))
		return;
	lc_runs++;
	lc_fallbacks += strcmp(mf, "dopri5") != 0;
	double d1 = lc_diff(&fa, &ra, &w1), d2 = partner ? lc_diff(&fp, &rp, &w2) : 0;
	worst_lc_metric = fmax(worst_lc_metric, fmax(d1, d2));
	worst_lc_balance = fmax(worst_lc_balance, fabs(bal_fast));
	CHECK(d1 <= METRIC_REL && d2 <= METRIC_REL,
	      "%s %s (%s vs %s): %s off %.3g, partner %s off %.3g", subject, what,
	      mf, mr, w1, d1, w2, d2);
	CHECK(fabs(bal_fast) <= BALANCE_MAX, "%s %s (%s): balance %.3g", subject,
	      what, mf, bal_fast);
}

static void lc_cross_checks(struct solver *s)
{
	struct collision_spec vtv = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 56};
	struct collision_spec trolley = {.type = COLLISION_MOVING_BARRIER,
					 .trolley_mass_kg = 1400, .partner_speed_kmh = 50};
	struct collision_spec mpdb = trolley, odb = {.type = COLLISION_DEFORMABLE_BARRIER};

	collision_face_preset("mpdb", &mpdb.face);
	collision_face_preset("odb", &odb.face);
	for (int k = 0; model_table[k]; k++) {
		const char *id = model_table[k]->id;
		lc_cross_check(s, id, "bl", &vtv, "VTV vs bl 2400 kg");
		lc_cross_check(s, "bl", id, &vtv, "bl vs it (VTV)");
		lc_cross_check(s, id, NULL, &trolley, "trolley 1400 kg");
		lc_cross_check(s, id, NULL, &mpdb, "MPDB");
		lc_cross_check(s, id, NULL, &odb, "ODB");
	}
	printf("load cases: %d comparisons (%d where DP5 handed over to CVODE BDF), "
	       "worst metric %.3g %% (limit 0.1 %%), worst energy balance %.3g "
	       "(limit 1e-5)\n", lc_runs, lc_fallbacks, 100 * worst_lc_metric,
	       worst_lc_balance);
}

int main(void)
{
	struct solver *s = solver_new();
	const double speeds[] = {35, 56, 80};
	double des[MODEL_MAX_DESIGN];
	char label[96];

	CHECK(solve_integrator_find("dopri5") == SOLVE_DOPRI5 &&
	      solve_integrator_find("cvode") == SOLVE_CVODE &&
	      solve_integrator_find("rk4") == -1, "integrator names");
	osc_check(s, SOLVE_DOPRI5, DOPRI_RTOL);
	osc_check(s, SOLVE_CVODE, 1e-9);

	for (int k = 0; model_table[k]; k++)
		for (int j = 0; j < 3; j++)
			cross_check(s, model_table[k], speeds[j], NULL, "default");
	for (size_t c = 0; c < sizeof(published) / sizeof(*published); c++) {
		const struct model *m = model_find(published[c].model);
		int len = 0;
		design_of(&published[c], m, des);
		for (int k = 0; k < published[c].n; k++)
			len += snprintf(label + len, sizeof(label) - (size_t)len,
					"%s%s=%g", k ? "," : "", published[c].name[k],
					published[c].value[k]);
		for (int j = 0; j < 3; j++)
			cross_check(s, m, speeds[j], des, label);
	}
	lc_cross_checks(s);
	printf("worst: metric %.3g %% (limit 0.1 %%), pulse %.3g %% of peak "
	       "(limit 0.2 %%), energy balance %.3g (limit 1e-5)\n",
	       100 * worst_metric, 100 * worst_pulse, worst_balance);
	solver_free(s);
	TEST_MAIN_END();
}
