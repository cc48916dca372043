/*
 * The kamal models (models/kamal.c): the member law's hysteresis driven
 * through the model callbacks on a prescribed motion, the energy balance
 * of full runs, the exact scaling laws of SPEC 7, and the add-ons on the
 * model scaled to 1500 kg.
 */
#include <string.h>
#include "test.h"
#include "../models/model.h"
#include "../models/solve.h"
#include "../models/metrics.h"

/* ---- hysteresis: member F2 (front frame, barrier to cross-member,
 * d = x3) driven by a prescribed x3(t), switches located by bisection on
 * the motion exactly as the solver would with CVODE's root finding. ---- */

struct drive {
	const struct model *m;
	struct model_inst mi;
	struct model_mode md;
	double y[MODEL_MAX_STATE];
	double d, rate;          /* x3 and its rate, m, m/s */
	double diss;             /* integral of pdiss of F2 (J) */
	double work;             /* integral of F2 dd (J) */
};

static void drive_state(struct drive *dv, double d, double rate)
{
	memset(dv->y, 0, sizeof(dv->y));
	dv->y[6] = d;
	dv->y[7] = rate;
}

static void drive_out(struct drive *dv, double d, double rate,
		      struct model_out *o)
{
	drive_state(dv, d, rate);
	dv->m->outputs(&dv->mi, &dv->md, 0, dv->y, o);
}

/* Move x3 at `rate` to `to` in steps of h, switching where a root
 * function of the model changes sign. */
static void drive_to(struct drive *dv, double to, double rate, double h)
{
	double g0[MODEL_MAX_ROOTS], g1[MODEL_MAX_ROOTS];
	int nr = dv->m->n_roots, found[MODEL_MAX_ROOTS];
	struct model_out o0, o1;

	/* a reversal of the motion is a switch of the rate root */
	drive_state(dv, dv->d, dv->rate);
	dv->m->roots(&dv->mi, &dv->md, 0, dv->y, g0);
	drive_state(dv, dv->d, rate);
	dv->m->roots(&dv->mi, &dv->md, 0, dv->y, g1);
	for (int i = 0; i < nr; i++)
		found[i] = (g0[i] > 0 && g1[i] <= 0) ? -1 : (g0[i] < 0 && g1[i] >= 0);
	dv->m->on_root(&dv->mi, &dv->md, 0, dv->y, found);
	dv->rate = rate;
	while ((rate > 0 && dv->d < to) || (rate < 0 && dv->d > to)) {
		double a = dv->d, b = a + (rate > 0 ? h : -h);
		if ((rate > 0 && b > to) || (rate < 0 && b < to))
			b = to;
		drive_state(dv, a, rate);
		dv->m->roots(&dv->mi, &dv->md, 0, dv->y, g0);
		drive_state(dv, b, rate);
		dv->m->roots(&dv->mi, &dv->md, 0, dv->y, g1);
		int any = 0;
		for (int i = 0; i < nr; i++)
			any |= (g0[i] > 0) != (g1[i] > 0) && g0[i] != 0;
		if (any) {
			double lo = a, hi = b;
			for (int it = 0; it < 80; it++) {
				double mid = 0.5 * (lo + hi), gm[MODEL_MAX_ROOTS];
				int cross = 0;
				drive_state(dv, mid, rate);
				dv->m->roots(&dv->mi, &dv->md, 0, dv->y, gm);
				for (int i = 0; i < nr; i++)
					cross |= (g0[i] > 0) != (gm[i] > 0) && g0[i] != 0;
				if (cross)
					hi = mid;
				else
					lo = mid;
			}
			b = hi;
			drive_state(dv, b, rate);
			dv->m->roots(&dv->mi, &dv->md, 0, dv->y, g1);
		}
		drive_out(dv, a, rate, &o0);
		drive_out(dv, b, rate, &o1);
		double dt = (b - a) / rate;
		dv->diss += 0.5 * (o0.pdiss[1] + o1.pdiss[1]) * dt;
		dv->work += 0.5 * (o0.force[1] + o1.force[1]) * (b - a);
		dv->d = b;
		if (any) {
			for (int i = 0; i < nr; i++)
				found[i] = (g0[i] > 0) == (g1[i] > 0) || g0[i] == 0 ? 0 :
					   (g1[i] > 0 ? 1 : -1);
			drive_state(dv, b, rate);
			dv->m->on_root(&dv->mi, &dv->md, 0, dv->y, found);
		}
	}
}

/* Area under the static envelope of F2 from 0 to x (piecewise linear,
 * exact), with the curve read from the prepared instance. */
static double env_area(const struct model_inst *mi, double x, double *fx)
{
	const struct model *m = mi->m;
	char name[32];
	int n;

	n = (int)mi->p[model_param_index(m, "F2_n")];
	double d0 = 0, f0 = 0, area = 0;
	for (int i = 1; i <= n + 1; i++) {
		double d1, f1;
		if (i <= n) {
			snprintf(name, sizeof(name), "F2_d%d", i);
			d1 = mi->p[model_param_index(m, name)];
			snprintf(name, sizeof(name), "F2_f%d", i);
			f1 = mi->p[model_param_index(m, name)];
		} else {
			d1 = 1e9;
			f1 = f0;
		}
		if (x <= d1) {
			double fxv = f0 + (f1 - f0) * (x - d0) / (d1 - d0);
			area += 0.5 * (f0 + fxv) * (x - d0);
			*fx = fxv;
			return area;
		}
		area += 0.5 * (f0 + f1) * (d1 - d0);
		d0 = d1;
		f0 = f1;
	}
	return area;
}

static void test_hysteresis(double dlf)
{
	struct drive dv = {.m = model_find("kamal")};
	double params[MODEL_MAX_PARAMS] = {0};
	unsigned char set[MODEL_MAX_PARAMS] = {0};
	struct model_out o;
	double rate = 2.0, f_env, fmax, area, S, dmax = 0.35;
	int ik = model_param_index(dv.m, "dlf_pct_per_kmh");
	char what[96];

	CHECK(ik >= 0, "kamal has a dynamic load factor parameter");
	params[ik] = dlf;
	set[ik] = 1;
	model_inst_prepare(&dv.mi, dv.m, 0, 0, params, set, NULL, NULL);
	CHECK(dv.m->init(&dv.mi, dv.y, &dv.md) == 0, "kamal init: %s", dv.mi.why);
	S = dv.mi.p[model_param_index(dv.m, "F2_S")];
	double K = dlf * 0.036;

	/* loading along the envelope times the dynamic factor */
	drive_to(&dv, 0.2, rate, 1e-4);
	area = env_area(&dv.mi, 0.2, &f_env);
	drive_out(&dv, 0.2, rate, &o);
	snprintf(what, sizeof(what), "K %g: loading force on the envelope", dlf);
	CHECK_NEAR(o.force[1], f_env * (1 + K * rate), 1e-12, what);
	drive_to(&dv, dmax, rate, 1e-4);
	area = env_area(&dv.mi, dmax, &fmax);

	/* unloading: elastic line of slope S from the max-crush point */
	double dset = dmax - fmax / S;
	double mid = 0.5 * (dmax + dset);
	drive_to(&dv, mid, -rate, 1e-4);
	drive_out(&dv, mid, -rate, &o);
	snprintf(what, sizeof(what), "K %g: unloading on the elastic line", dlf);
	CHECK_NEAR(o.force[1], fmax - S * (dmax - mid), 1e-9, what);
	snprintf(what, sizeof(what), "K %g: stored energy on the unloading line", dlf);
	CHECK_NEAR(o.stored[1], 0.5 * o.force[1] * o.force[1] / S, 1e-9, what);

	/* past the permanent set: no tension */
	drive_to(&dv, 0.2, -rate, 1e-4);
	drive_out(&dv, 0.2, -rate, &o);
	CHECK(o.force[1] == 0 && o.stored[1] == 0,
	      "K %g: no tension past the set (force %g)", dlf, o.force[1]);
	/* the loop closed at zero force: dissipated = loop area */
	double loop = area - 0.5 * fmax * fmax / S;
	snprintf(what, sizeof(what), "K %g: dissipated energy = loop area", dlf);
	if (dlf == 0)
		CHECK_NEAR(dv.diss, loop, 1e-6, what);
	else
		CHECK(dv.diss > loop, "K %g: rate work adds to the loop area "
		      "(%g > %g)", dlf, dv.diss, loop);
	CHECK_NEAR(dv.work, dv.diss, 1e-6, "work done = dissipated once unloaded");
	double diss_unloaded = dv.diss;

	/* reloading: elastic from the set, back on the envelope at d_max */
	drive_to(&dv, 0.5 * (dmax + dset), rate, 1e-4);
	drive_out(&dv, 0.5 * (dmax + dset), rate, &o);
	snprintf(what, sizeof(what), "K %g: reloading on the elastic line", dlf);
	CHECK_NEAR(o.force[1], fmax - S * (dmax - mid), 1e-9, what);
	CHECK_NEAR(dv.diss, diss_unloaded, 1e-9,
		   "no dissipation on the elastic reloading");
	drive_to(&dv, 0.40, rate, 1e-4);
	env_area(&dv.mi, 0.40, &f_env);
	drive_out(&dv, 0.40, rate, &o);
	snprintf(what, sizeof(what), "K %g: reload returns to the envelope", dlf);
	CHECK_NEAR(o.force[1], f_env * (1 + K * rate), 1e-12, what);
	if (dlf == 0) {
		double a40 = env_area(&dv.mi, 0.40, &f_env);
		CHECK_NEAR(dv.diss + o.stored[1], a40, 1e-6,
			   "energy after a full cycle = area under the envelope");
	}
}

/* ---- full runs ---- */

static int run(struct solver *s, struct model_inst *mi, const char *id,
	       double v, double vm, const double *params,
	       const unsigned char *set, const double *design,
	       const struct solve_opts *o, struct trace *tr, struct metrics *mx)
{
	struct err e;

	model_inst_prepare(mi, model_find(id), v, vm, params, set, design, NULL);
	if (solve_run(s, mi, o, tr, &e)) {
		CHECK(0, "%s at %g km/h runs: %s", id, v, e.msg);
		return -1;
	}
	metrics_compute(mi, tr, NULL, mx);
	return 0;
}

static void test_energy(struct solver *s)
{
	static const char *const ids[] = {"kamal", "kamal_iv", "kamal_eidv"};
	static const double speeds[] = {35, 48, 56};
	struct solve_opts o;
	struct trace tr;
	struct model_inst mi;
	struct metrics mx;

	solve_opts_default(&o);
	trace_init(&tr);
	for (int seat = 0; seat <= 1; seat++) {
		for (int k = 0; k < 3; k++) {
			const struct model *m = model_find(ids[k]);
			double params[MODEL_MAX_PARAMS] = {0};
			unsigned char set[MODEL_MAX_PARAMS] = {0};
			int is = model_param_index(m, "seat");
			params[is] = seat;
			set[is] = 1;
			for (int j = 0; j < 3; j++) {
				if (run(s, &mi, ids[k], speeds[j], 0, params, set,
					NULL, &o, &tr, &mx))
					continue;
				printf("%-10s seat %d %2.0f km/h: body %6.2f g  crush %.4f m  "
				       "occ %6.2f g  HIC15 %6.2f  balance %+.2e  switches %ld\n",
				       ids[k], seat, speeds[j], mx.peak_vehicle_decel_g,
				       mx.max_deformation_m, mx.peak_occupant_decel_g,
				       mx.hic15.value, mx.energy_balance_error, tr.switches);
				/* issue 6: energy balance within 0.5 % */
				CHECK(fabs(mx.energy_balance_error) <= 0.005,
				      "%s seat %d %g km/h: energy balance %.3g", ids[k],
				      seat, speeds[j], mx.energy_balance_error);
			}
		}
	}
	trace_release(&tr);
}

/* SPEC 7: a model scaled by B (occupant scaled too, so similarity is
 * exact) gives deceleration / B, lengths x B, times x B.  Sampling at
 * rate / B puts the scaled samples at B times the full model's. */
static void test_scaling(struct solver *s)
{
	static const char *const ids[] = {"kamal", "kamal_eidv"};
	struct solve_opts o, os;
	struct trace tr, ts;
	struct model_inst mi, ms;
	struct metrics mx, mxs;

	trace_init(&tr);
	trace_init(&ts);
	for (int k = 0; k < 2; k++) {
		const struct model *m = model_find(ids[k]);
		double M = model_own_mass(m), vm = 1500, B = cbrt(vm / M);
		double params[MODEL_MAX_PARAMS] = {0};
		unsigned char set[MODEL_MAX_PARAMS] = {0};
		static const char *const occ[] = {"m_o", "k_o", "c_o", "delta_oc"};
		static const double occ_exp[] = {3, 1, 2, 1};
		for (int i = 0; i < 4; i++) {
			int ip = model_param_index(m, occ[i]);
			params[ip] = m->params[ip].def * pow(B, occ_exp[i]);
			set[ip] = 1;
		}
		solve_opts_default(&o);
		os = o;
		os.end_time_s = o.end_time_s * B;
		os.sample_rate_hz = o.sample_rate_hz / B;
		if (run(s, &mi, ids[k], 56, 0, NULL, NULL, NULL, &o, &tr, &mx) ||
		    run(s, &ms, ids[k], 56, vm, params, set, NULL, &os, &ts, &mxs))
			continue;
		char what[96];
		snprintf(what, sizeof(what), "%s: scaled peak decel x B", ids[k]);
		CHECK_NEAR(mxs.peak_vehicle_decel_g * B, mx.peak_vehicle_decel_g, 1e-3, what);
		snprintf(what, sizeof(what), "%s: scaled peak time / B", ids[k]);
		CHECK_NEAR(mxs.peak_vehicle_decel_t_s / B, mx.peak_vehicle_decel_t_s, 1e-3, what);
		snprintf(what, sizeof(what), "%s: scaled crush / B", ids[k]);
		CHECK_NEAR(mxs.max_deformation_m / B, mx.max_deformation_m, 1e-3, what);
		snprintf(what, sizeof(what), "%s: scaled time of max crush / B", ids[k]);
		CHECK_NEAR(mxs.max_deformation_t_s / B, mx.max_deformation_t_s, 1e-3, what);
		snprintf(what, sizeof(what), "%s: scaled occupant peak x B", ids[k]);
		CHECK_NEAR(mxs.peak_occupant_decel_g * B, mx.peak_occupant_decel_g, 1e-3, what);
		snprintf(what, sizeof(what), "%s: scaled rebound speed", ids[k]);
		CHECK_NEAR(mxs.rebound_velocity_kmh, mx.rebound_velocity_kmh, 1e-3, what);
		/* the whole pulse, sample by sample */
		double worst = 0, amax = 0;
		int n = tr.n < ts.n ? tr.n : ts.n;
		for (int i = 0; i < n; i++) {
			double a = tr.a[i * tr.n_masses], b = ts.a[i * ts.n_masses] * B;
			worst = fmax(worst, fabs(a - b));
			amax = fmax(amax, fabs(a));
		}
		CHECK(worst <= 1e-3 * amax, "%s: scaled body pulse x B matches "
		      "sample by sample (worst %.3g of %.3g m/s^2)", ids[k], worst, amax);
		printf("%s scaled to %g kg (B %.4f): peak %.3f g -> %.3f g, crush "
		       "%.4f -> %.4f m, pulse worst %.2e rel\n", ids[k], vm, B,
		       mx.peak_vehicle_decel_g, mxs.peak_vehicle_decel_g,
		       mx.max_deformation_m, mxs.max_deformation_m, worst / amax);
	}
	trace_release(&tr);
	trace_release(&ts);
}

/* Add-on absorbers on the model scaled to 1500 kg lower its deformation
 * at 56 km/h (issue 6), with the source's designs. */
static void test_addons(struct solver *s)
{
	struct solve_opts o;
	struct trace tr;
	struct model_inst mi;
	struct metrics base, iv, eidv;
	const double d_iv[] = {0.1, 1.65}, d_eidv[] = {0.3, 0.1, 2.0, 3.33};

	solve_opts_default(&o);
	trace_init(&tr);
	if (!run(s, &mi, "kamal", 56, 1500, NULL, NULL, NULL, &o, &tr, &base) &&
	    !run(s, &mi, "kamal_iv", 56, 1500, NULL, NULL, d_iv, &o, &tr, &iv) &&
	    !run(s, &mi, "kamal_eidv", 56, 1500, NULL, NULL, d_eidv, &o, &tr, &eidv)) {
		printf("1500 kg, 56 km/h: crush kamal %.4f, kamal_iv %.4f, kamal_eidv %.4f m\n",
		       base.max_deformation_m, iv.max_deformation_m, eidv.max_deformation_m);
		CHECK(iv.max_deformation_m < base.max_deformation_m,
		      "IV lowers deformation (%g < %g)", iv.max_deformation_m,
		      base.max_deformation_m);
		CHECK(eidv.max_deformation_m < base.max_deformation_m,
		      "EIDV lowers deformation (%g < %g)", eidv.max_deformation_m,
		      base.max_deformation_m);
	}
	/* the add-on nominal values hold at 1500 kg (SPEC 7) */
	const struct model *m = model_find("kamal_eidv");
	model_inst_prepare(&mi, m, 56, 1500, NULL, NULL, NULL, NULL);
	CHECK_NEAR(mi.p[model_param_index(m, "k_eqv")], 441.2e3, 1e-12, "k_eqv at 1500 kg");
	CHECK_NEAR(mi.p[model_param_index(m, "d_L")], 16000, 1e-12, "d_L at 1500 kg");
	CHECK_NEAR(mi.p[model_param_index(m, "m_b")], 50, 1e-12, "m_b at 1500 kg");
	CHECK_NEAR(mi.p[model_param_index(m, "s0_ext")], 0.35, 1e-12, "s0_ext at 1500 kg");
	trace_release(&tr);
}

int main(void)
{
	struct solver *s = solver_new();

	test_hysteresis(0);
	test_hysteresis(0.621);
	test_energy(s);
	test_scaling(s);
	test_addons(s);
	solver_free(s);
	TEST_MAIN_END();
}
