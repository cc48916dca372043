/*
 * Load cases beyond the rigid wall (SPEC 12, issue 21).
 *
 * Part 1, plastic unloading of the chain models' structure:
 *   - a linear structure (k_NL = 0) with the occupant made negligible
 *     (m_o 1 kg, no restraint damping) gives back F_max^2 / (2 k_u) of its
 *     work: the closed-form restitution sqrt(KE_end / KE_0) = sqrt(k / k_u),
 *     within 0.5 % (the 1 kg occupant's share), with both integrators;
 *   - bl at 56 km/h with the documented default slope rebounds with a
 *     restitution (centre-of-mass velocity at the end over the impact
 *     speed) between 0.05 and 0.35 (real tests 0.1-0.3);
 *   - the energy balance of every chain model, plastic, at 35/56/80 km/h,
 *     within 1e-5 of the initial kinetic energy with DP5 at its defaults
 *     and with CVODE at rtol 1e-8 (at CVODE's historical 1e-6 bl at
 *     80 km/h reaches 2.2e-5: the 50 MN/m unloading line is stiff; that
 *     figure is printed, not held);
 *   - the elastic default is the instance's default: a run asking for it
 *     explicitly equals the default run bit for bit (and the default runs'
 *     outputs were compared bit for bit with the tree before the change:
 *     docs/load_cases.md);
 *   - DP5 and CVODE (rtol 1e-9) agree on the plastic runs' metrics within
 *     0.1 % (the cross-validation tolerance of test_integrators.c).
 */
#include <string.h>
#include "test.h"
#include "../models/model.h"
#include "../models/solve.h"
#include "../models/metrics.h"

#define RESTITUTION_CLOSED_REL 5e-3
#define BALANCE_MAX 1e-5
#define XVAL_REL 1e-3

static const char *const chain_models[] = {"bl", "id", "iv", "ed", "eidv",
					   "evis", NULL};

/* Centre-of-mass velocity of masses [k0, k1) at sample i. */
static double cm_velocity(const struct model_inst *mi, const struct trace *tr,
			  int k0, int k1, int i)
{
	double p = 0, m = 0;
	for (int k = k0; k < k1; k++) {
		p += mi->mass[k] * tr->v[i * tr->n_masses + k];
		m += mi->mass[k];
	}
	return p / m;
}

static int run_one(struct solver *s, struct model_inst *mi, int integrator,
		   double rtol, struct trace *tr, struct metrics *mx)
{
	struct solve_opts o;
	struct target_pulse tp;
	struct err e;

	solve_opts_default(&o);
	solve_opts_set_integrator(&o, integrator);
	if (rtol > 0) {
		o.rtol = rtol;
		o.atol = rtol * 1e-2;
	}
	if (solve_run(s, mi, &o, tr, &e)) {
		CHECK(0, "%s: %s", mi->m->id, e.msg);
		return -1;
	}
	target_pulse_default(mi->v0 * 3.6, &tp);
	metrics_compute(mi, tr, &tp, mx);
	return 0;
}

static void test_plastic_closed_form(struct solver *s)
{
	const struct model *m = model_find("bl");
	double p[MODEL_MAX_PARAMS];
	unsigned char set[MODEL_MAX_PARAMS] = {0};
	const double k = 1e5, ku = 1e6;
	struct trace tr;
	struct metrics mx;

	trace_init(&tr);
	set[model_param_index(m, "k_NL")] = 1;
	p[model_param_index(m, "k_NL")] = 0;
	set[model_param_index(m, "m_o")] = 1;
	p[model_param_index(m, "m_o")] = 1;
	set[model_param_index(m, "c_o")] = 1;
	p[model_param_index(m, "c_o")] = 0;
	for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
		struct model_inst *mi = malloc(sizeof(*mi));
		model_inst_prepare(mi, m, 30, 0, p, set, NULL, NULL);
		model_inst_set_structure(mi, 1, ku);
		memset(&mx, 0, sizeof(mx));
		/* 1500 kg on 100 kN/m: a quarter period of 0.19 s; run 1 s */
		struct solve_opts o;
		struct target_pulse tp;
		struct err e;
		solve_opts_default(&o);
		solve_opts_set_integrator(&o, integ);
		o.end_time_s = 1.0;
		o.sample_rate_hz = 2000;
		CHECK(solve_run(s, mi, &o, &tr, &e) == 0, "closed form run: %s", e.msg);
		target_pulse_default(30, &tp);
		metrics_compute(mi, &tr, &tp, &mx);
		double eE = sqrt(mx.energy_kinetic_end_j / mx.energy_initial_j);
		CHECK_NEAR(eE, sqrt(k / ku), RESTITUTION_CLOSED_REL,
			   "plastic linear structure: restitution sqrt(k/k_u)");
		/* the permanent crush: the peak minus F_max / k_u */
		double dmax = mi->v0 * sqrt(1501.0 / k);
		CHECK_NEAR(tr.deformation[tr.n - 1], dmax * (1 - k / ku), 5e-3,
			   "permanent crush d_max (1 - k/k_u)");
		CHECK(fabs(mx.energy_balance_error) <= BALANCE_MAX,
		      "closed form balance %g", mx.energy_balance_error);
		free(mi);
	}
	trace_release(&tr);
}

static void test_bl_restitution(struct solver *s)
{
	const struct model *m = model_find("bl");
	struct model_inst *mi = malloc(sizeof(*mi));
	struct trace tr;
	struct metrics mx;

	trace_init(&tr);
	for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
		model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
		model_inst_set_structure(mi, 1, 0);
		CHECK(mi->structure_unload_k == STRUCTURE_UNLOAD_K_DEFAULT,
		      "default slope at 1500 kg");
		memset(&mx, 0, sizeof(mx));
		if (run_one(s, mi, integ, 0, &tr, &mx))
			continue;
		double e = -cm_velocity(mi, &tr, 0, 2, tr.n - 1) / mi->v0;
		printf("bl 56 km/h plastic (k_u %.3g N/m, %s): restitution %.4f, "
		       "permanent crush %.4f m, balance %.2e\n",
		       mi->structure_unload_k, tr.method, e,
		       tr.deformation[tr.n - 1], mx.energy_balance_error);
		CHECK(e >= 0.05 && e <= 0.35, "bl 56 plastic restitution %g", e);
		CHECK(fabs(mx.energy_balance_error) <= BALANCE_MAX,
		      "bl 56 plastic balance %g", mx.energy_balance_error);
	}
	/* elastic, for the contrast the README states */
	model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
	memset(&mx, 0, sizeof(mx));
	if (run_one(s, mi, SOLVE_DOPRI5, 0, &tr, &mx) == 0) {
		double e = -cm_velocity(mi, &tr, 0, 2, tr.n - 1) / mi->v0;
		printf("bl 56 km/h elastic: restitution %.4f\n", e);
		CHECK(e > 0.9, "elastic bl rebounds almost at impact speed: %g", e);
	}
	free(mi);
	trace_release(&tr);
}

static void test_plastic_all_chain(struct solver *s)
{
	struct model_inst *mi = malloc(sizeof(*mi));
	struct trace tr, tr2;
	struct metrics a, b;
	double worst_bal = 0, worst_x = 0;

	trace_init(&tr);
	trace_init(&tr2);
	for (int k = 0; chain_models[k]; k++) {
		const struct model *m = model_find(chain_models[k]);
		const double speeds[] = {35, 56, 80};
		for (int iv = 0; iv < 3; iv++) {
			for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
				model_inst_prepare(mi, m, speeds[iv], 0, NULL, NULL, NULL, NULL);
				model_inst_set_structure(mi, 1, 0);
				memset(&a, 0, sizeof(a));
				if (run_one(s, mi, integ, integ == SOLVE_CVODE ? 1e-8 : 0,
					    &tr, &a))
					continue;
				worst_bal = fmax(worst_bal, fabs(a.energy_balance_error));
				CHECK(fabs(a.energy_balance_error) <= BALANCE_MAX,
				      "%s %g km/h plastic (%s) balance %g", m->id,
				      speeds[iv], tr.method, a.energy_balance_error);
			}
			/* DP5 against CVODE at rtol 1e-9 */
			model_inst_prepare(mi, m, speeds[iv], 0, NULL, NULL, NULL, NULL);
			model_inst_set_structure(mi, 1, 0);
			memset(&a, 0, sizeof(a));
			memset(&b, 0, sizeof(b));
			if (run_one(s, mi, SOLVE_DOPRI5, 0, &tr, &a) ||
			    run_one(s, mi, SOLVE_CVODE, 1e-9, &tr2, &b))
				continue;
			for (int q = 0; metric_names[q]; q++) {
				double x, y;
				if (strcmp(metric_names[q], "energy_balance_error") == 0)
					continue;
				metric_get(&a, metric_names[q], &x);
				metric_get(&b, metric_names[q], &y);
				double rel = fabs(y) > 1e-9 ? fabs(x - y) / fabs(y) : fabs(x - y);
				worst_x = fmax(worst_x, rel);
				CHECK(rel <= XVAL_REL, "%s %g km/h plastic %s: dopri %.9g cvode %.9g",
				      m->id, speeds[iv], metric_names[q], x, y);
			}
		}
	}
	printf("plastic chain models: worst energy balance %.2e, worst DP5-CVODE "
	       "metric %.2e\n", worst_bal, worst_x);
	model_inst_prepare(mi, model_find("bl"), 80, 0, NULL, NULL, NULL, NULL);
	model_inst_set_structure(mi, 1, 0);
	memset(&a, 0, sizeof(a));
	if (run_one(s, mi, SOLVE_CVODE, 0, &tr, &a) == 0)
		printf("bl 80 km/h plastic, CVODE at its default rtol 1e-6: "
		       "balance %.2e (not held)\n", a.energy_balance_error);
	free(mi);
	trace_release(&tr);
	trace_release(&tr2);
}

static void test_elastic_default(struct solver *s)
{
	struct model_inst *mi = malloc(sizeof(*mi));
	struct trace a, b;
	struct metrics ma, mb;

	trace_init(&a);
	trace_init(&b);
	for (int k = 0; chain_models[k]; k++) {
		const struct model *m = model_find(chain_models[k]);
		model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
		CHECK(mi->structure_plastic == 0, "%s: elastic by default", m->id);
		memset(&ma, 0, sizeof(ma));
		run_one(s, mi, SOLVE_DOPRI5, 0, &a, &ma);
		model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
		model_inst_set_structure(mi, 0, 123e6);
		memset(&mb, 0, sizeof(mb));
		run_one(s, mi, SOLVE_DOPRI5, 0, &b, &mb);
		CHECK(a.n == b.n && memcmp(a.a, b.a, sizeof(double) * (size_t)(a.n * a.n_masses)) == 0 &&
		      memcmp(a.deformation, b.deformation, sizeof(double) * (size_t)a.n) == 0 &&
		      a.steps == b.steps,
		      "%s: elastic explicitly = default, bit for bit", m->id);
	}
	free(mi);
	trace_release(&a);
	trace_release(&b);
}

int main(void)
{
	struct solver *s = solver_new();

	test_plastic_closed_form(s);
	test_bl_restitution(s);
	test_plastic_all_chain(s);
	test_elastic_default(s);
	solver_free(s);
	TEST_MAIN_END();
}
