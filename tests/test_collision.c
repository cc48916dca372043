/*
 * Load cases beyond the rigid wall (SPEC 12, issue 21).
 *
 * Part 2, the two-body collision (models/collision.h), tolerances in the
 * #defines below: total momentum of all masses within 1e-6 of the
 * initial on every model as subject and as partner (VTV, rigid trolley,
 * MPDB) with DP5 and CVODE; the energy balance over both sides within
 * 1e-5 (ODB too); two identical vehicles at equal speeds head-on equal
 * the rigid wall (every metric of both within 1e-4, the interface never
 * moves); a 1e7 kg trolley equals it within 5e-3, its difference falling
 * as 1/M; a perfectly plastic (k_u 1e11 N/m) two-mass collision ends at
 * the closed-form common velocity with 1/2 mu v_rel^2 absorbed; 1500 vs
 * 2400 kg head-on: the lighter takes the larger delta-v, in the inverse
 * mass ratio; halving the contact plate moves no metric by 0.1 %; the
 * default interface (the plate on its slow manifold) equals the plate
 * integrated within 0.1 % on every metric of both sides and the
 * collision figures, on every model vs a 2400 kg bl, as its partner and
 * against itself at 56/50 km/h, and keeps eidv vs bl with DP5; the
 * fronts never pass through each other over every model's design box;
 * overlap 0.5 equals the halved force laws; a kamal offset equals its
 * members scaled by their engaged share 1 - s (1 - w) (lateral share s,
 * bit for bit), overlap 1 with any shares the full-width run, and its
 * momentum and energy hold as above; bad specs are refused naming
 * the field.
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
#include "../models/collision.h"
#include "../models/kamal_vehicle.h"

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


/* ---- Part 2: the two-body collision ---- */

#define MOMENTUM_REL 1e-6       /* of the initial momentum */
#define MIRROR_REL 1e-4         /* identical head-on vs the rigid wall */
#define TROLLEY_REL 5e-3        /* a 1e7 kg trolley vs the rigid wall: the
				 * trolley takes ~3e-3 m/s, which the ground-
				 * frame rebound velocity shows (measured
				 * 1.1e-3 to 3.3e-3); the difference must
				 * fall as 1/M: 1e6 kg -> 1e7 kg by 10x, to
				 * within 30 %.  A small metric (the PHD of
				 * a plastic stop, 1.5 g) may reach
				 * 2 TROLLEY_REL if it falls so */
#define PLATE_REL 1e-3          /* halving the contact plate */
#define SLOW_REL 1e-3           /* the plate on its slow manifold vs the
				 * plate integrated (SPEC 12's 0.1 %) */
#define FRONT_TOL_M 1e-6        /* fronts never pass through each other */

static const char *const all_models[] = {"bl", "id", "iv", "ed", "eidv",
					 "evis", "kamal", "kamal_iv",
					 "kamal_eidv", NULL};

struct side_cfg {
	const char *model;
	double speed_kmh, mass_kg;
	const double *design;
	int plastic;
	double ku;
	const double *params;
	const unsigned char *set;
	double overlap;                 /* 0: full width */
	const double *data;             /* a kamal vehicle's data, NULL: the table's */
};

struct crun {
	struct model_inst side[2];
	struct model_inst mi;
	struct collision c;
	struct trace tr;
	struct metrics mx;      /* the composite's (both sides' energy) */
};

static struct crun *crun_new(void)
{
	struct crun *r = calloc(1, sizeof(*r));
	trace_init(&r->tr);
	return r;
}

static void crun_free(struct crun *r)
{
	trace_release(&r->tr);
	free(r);
}

static void prep_side(struct model_inst *mi, const struct side_cfg *s)
{
	model_inst_prepare(mi, model_find(s->model), s->speed_kmh, s->mass_kg,
			   s->params, s->set, s->design, s->data);
	model_inst_set_structure(mi, s->plastic, s->ku);
	if (s->overlap > 0 && s->overlap < 1)
		mi->overlap = s->overlap;
}

static int crun_go(struct solver *sv, struct crun *r, const struct side_cfg *a,
		   const struct side_cfg *b, const struct collision_spec *spec,
		   int integrator, double rtol)
{
	struct err e;
	struct solve_opts o;
	struct target_pulse tp;

	prep_side(&r->side[0], a);
	if (b)
		prep_side(&r->side[1], b);
	if (collision_prepare(&r->c, spec, &r->side[0], b ? &r->side[1] : NULL,
			      &r->mi, &e)) {
		CHECK(0, "prepare %s: %s", a->model, e.msg);
		return -1;
	}
	solve_opts_default(&o);
	solve_opts_set_integrator(&o, integrator);
	if (rtol > 0) {
		o.rtol = rtol;
		o.atol = rtol * 1e-2;
	}
	if (solve_run(sv, &r->mi, &o, &r->tr, &e)) {
		CHECK(0, "run %s vs %s: %s", a->model, b ? b->model : "barrier", e.msg);
		return -1;
	}
	target_pulse_default(a->speed_kmh, &tp);
	memset(&r->mx, 0, sizeof(r->mx));
	metrics_compute(&r->mi, &r->tr, &tp, &r->mx);
	return 0;
}

/* Side k's metrics out of a collision run. */
static void side_metrics(struct crun *r, int k, struct metrics *mx)
{
	struct trace st;
	struct target_pulse tp;

	trace_init(&st);
	collision_side_trace(&r->c, &r->tr, k, &st);
	target_pulse_default(r->side[k].v0 * 3.6, &tp);
	memset(mx, 0, sizeof(*mx));
	metrics_compute(&r->side[k], &st, &tp, mx);
	trace_release(&st);
}

static double worst_momentum(struct crun *r)
{
	double p0 = collision_momentum(&r->c, &r->tr, 0), w = 0;
	for (int i = 1; i < r->tr.n; i++)
		w = fmax(w, fabs(collision_momentum(&r->c, &r->tr, i) - p0));
	return w / fabs(p0);
}

/* Worst relative difference over the named metrics (energy balance and
 * the add-on ratio's normalisation excluded: the energy balance is a
 * residual, compared separately). */
static double metrics_diff(const struct metrics *a, const struct metrics *b,
			   const char **which)
{
	double w = 0;
	for (int q = 0; metric_names[q]; q++) {
		double x, y;
		if (strcmp(metric_names[q], "energy_balance_error") == 0)
			continue;
		metric_get(a, metric_names[q], &x);
		metric_get(b, metric_names[q], &y);
		double rel = fabs(y) > 1e-6 ? fabs(x - y) / fabs(y) : fabs(x - y);
		if (rel > w) {
			w = rel;
			if (which)
				*which = metric_names[q];
		}
	}
	return w;
}

static int rigid_run(struct solver *sv, const struct side_cfg *a,
		     struct trace *tr, struct metrics *mx, struct model_inst *mi)
{
	prep_side(mi, a);
	return run_one(sv, mi, SOLVE_DOPRI5, 0, tr, mx);
}

static void test_momentum_energy(struct solver *sv)
{
	struct crun *r = crun_new();
	struct collision_spec vtv = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 40};
	struct collision_spec trolley = {.type = COLLISION_MOVING_BARRIER,
					 .trolley_mass_kg = 1400, .partner_speed_kmh = 50};
	struct collision_spec mpdb = trolley, odb = {.type = COLLISION_DEFORMABLE_BARRIER};
	double wp = 0, wb = 0;
	int runs = 0;

	collision_face_preset("mpdb", &mpdb.face);
	collision_face_preset("odb", &odb.face);
	for (int k = 0; all_models[k]; k++) {
		struct side_cfg m = {all_models[k], 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg bl = {"bl", 40, 2400, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg ms = m;
		ms.speed_kmh = 40;
		ms.mass_kg = 2400;
		struct side_cfg bl56 = {"bl", 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
		const struct { const struct side_cfg *a, *b; const struct collision_spec *sp; const char *what; } cases[] = {
			{&m, &bl, &vtv, "subject vs bl 2400 kg"},
			{&bl56, &ms, &vtv, "partner (2400 kg) of bl"},
			{&m, NULL, &trolley, "rigid trolley 1400 kg"},
			{&m, NULL, &mpdb, "MPDB"},
			{&m, NULL, &odb, "ODB"},
		};
		for (int c = 0; c < 5; c++) {
			for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
				if (crun_go(sv, r, cases[c].a, cases[c].b, cases[c].sp,
					    integ, integ == SOLVE_CVODE ? 1e-8 : 0))
					continue;
				runs++;
				/* the fixed wall behind the ODB face takes momentum */
				double p = cases[c].sp->type == COLLISION_DEFORMABLE_BARRIER
					   ? 0 : worst_momentum(r);
				double bal = fabs(r->mx.energy_balance_error);
				wp = fmax(wp, p);
				wb = fmax(wb, bal);
				CHECK(p <= MOMENTUM_REL, "%s %s (%s): momentum off %.3g",
				      all_models[k], cases[c].what, r->tr.method, p);
				CHECK(bal <= BALANCE_MAX, "%s %s (%s): balance %.3g",
				      all_models[k], cases[c].what, r->tr.method, bal);
			}
		}
	}
	printf("collisions: %d runs, worst momentum drift %.2e of the initial, "
	       "worst energy balance over both sides %.2e\n", runs, wp, wb);
	crun_free(r);
}

static void test_mirror_and_trolley(struct solver *sv)
{
	struct crun *r = crun_new();
	struct model_inst *mi = malloc(sizeof(*mi));
	struct trace tr;
	struct metrics wall, sm, pm;
	struct collision_spec vtv = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 56};
	struct collision_spec heavy = {.type = COLLISION_MOVING_BARRIER,
				       .trolley_mass_kg = 1e7};
	double wm = 0, wt = 0, wz = 0;

	trace_init(&tr);
	for (int k = 0; all_models[k]; k++) {
		for (int plastic = 0; plastic < 2; plastic++) {
			struct side_cfg a = {all_models[k], 56, 0, NULL, plastic, 0, NULL, NULL, 0, NULL};
			if (plastic && strncmp(all_models[k], "kamal", 5) == 0)
				continue;
			if (rigid_run(sv, &a, &tr, &wall, mi))
				continue;
			if (crun_go(sv, r, &a, &a, &vtv, SOLVE_DOPRI5, 0) == 0) {
				const char *which = "";
				side_metrics(r, 0, &sm);
				side_metrics(r, 1, &pm);
				double d = metrics_diff(&sm, &wall, &which);
				double dp = metrics_diff(&pm, &wall, NULL);
				double z = 0;
				int iz = r->c.m_iface;
				for (int i = 0; i < r->tr.n; i++)
					z = fmax(z, fabs(r->tr.x[i * r->tr.n_masses + iz]));
				wm = fmax(wm, fmax(d, dp));
				wz = fmax(wz, z);
				CHECK(d <= MIRROR_REL && dp <= MIRROR_REL,
				      "%s%s head-on twin vs rigid wall: %s off %.3g (partner %.3g)",
				      all_models[k], plastic ? " plastic" : "", which, d, dp);
				CHECK(z <= 1e-12, "%s: the interface moved %.3g m", all_models[k], z);
				/* the collision figures: each side as into the wall */
				struct collision_summary cs, ws;
				collision_summarize(&r->c, &r->tr, &cs);
				collision_summary_wall(mi, &tr, &ws);
				CHECK_NEAR(cs.closing_speed_kmh, 112, 1e-12, "closing speed");
				CHECK_NEAR(cs.restitution, ws.restitution, MIRROR_REL,
					   "twin restitution = the wall's");
				CHECK_NEAR(cs.delta_v_kmh[1], ws.delta_v_kmh[0], MIRROR_REL,
					   "twin partner delta-v = the wall's");
				CHECK_NEAR(cs.ees_kmh[0], ws.ees_kmh[0], MIRROR_REL,
					   "twin EES = the wall's");
				CHECK_NEAR(cs.energy_absorbed_j[1], ws.energy_absorbed_j[0],
					   MIRROR_REL, "twin partner absorbed = the wall's");
				CHECK_NEAR(cs.final_velocity_kmh[1], -ws.final_velocity_kmh[0],
					   MIRROR_REL, "twin partner final velocity");
			}
			heavy.trolley_mass_kg = 1e7;
			if (crun_go(sv, r, &a, NULL, &heavy, SOLVE_DOPRI5, 0) == 0) {
				const char *which = "";
				struct metrics m7;
				side_metrics(r, 0, &sm);
				m7 = sm;
				double d = metrics_diff(&sm, &wall, &which);
				double rb7 = sm.rebound_velocity_kmh - wall.rebound_velocity_kmh;
				wt = fmax(wt, d);
				heavy.trolley_mass_kg = 1e6;
				if (crun_go(sv, r, &a, NULL, &heavy, SOLVE_DOPRI5, 0) == 0) {
					side_metrics(r, 0, &sm);
					/* a metric over TROLLEY_REL (a small one, e.g. the
					 * 1.5 g PHD of a plastic stop) passes only as the
					 * finite mass: its difference falls 10x (within
					 * 30 %) from 1e6 to 1e7 kg, and is under
					 * 2 TROLLEY_REL */
					const char *bad = "";
					double worst = 0, ratio = 10;
					for (int q = 0; metric_names[q]; q++) {
						double x7, x6, y;
						if (!strcmp(metric_names[q], "energy_balance_error"))
							continue;
						metric_get(&m7, metric_names[q], &x7);
						metric_get(&sm, metric_names[q], &x6);
						metric_get(&wall, metric_names[q], &y);
						double s = fabs(y) > 1e-6 ? fabs(y) : 1;
						double e7 = fabs(x7 - y) / s, e6 = fabs(x6 - y) / s;
						if (e7 <= TROLLEY_REL)
							continue;
						double rt = e6 / e7;
						if (e7 > 2 * TROLLEY_REL || fabs(rt - 10) > 3) {
							bad = metric_names[q];
							worst = e7;
							ratio = rt;
						}
					}
					CHECK(!bad[0], "%s%s vs 1e7 kg trolley: %s off %.3g (worst %s "
					      "%.3g), falling %.3gx from 1e6 kg", all_models[k],
					      plastic ? " plastic" : "", bad, worst, which, d, ratio);
					double rb6 = sm.rebound_velocity_kmh - wall.rebound_velocity_kmh;
					CHECK(fabs(rb6 / rb7 - 10) <= 3,
					      "%s%s: rebound velocity off the wall's by %.4g km/h "
					      "(1e6 kg) and %.4g (1e7 kg): not 1/M",
					      all_models[k], plastic ? " plastic" : "", rb6, rb7);
				}
			}
		}
	}
	printf("identical vehicles head-on vs the rigid wall: worst metric %.2e, "
	       "interface travel %.2e m; 1e7 kg trolley: worst metric %.2e\n",
	       wm, wz, wt);
	free(mi);
	trace_release(&tr);
	crun_free(r);
}

static void test_plastic_two_mass(struct solver *sv)
{
	const struct model *m = model_find("bl");
	double p[MODEL_MAX_PARAMS];
	unsigned char set[MODEL_MAX_PARAMS] = {0};
	struct crun *r = crun_new();

	set[model_param_index(m, "m_o")] = 1;
	p[model_param_index(m, "m_o")] = 1;
	set[model_param_index(m, "c_o")] = 1;
	p[model_param_index(m, "c_o")] = 0;
	struct side_cfg a = {"bl", 56, 0, NULL, 1, 1e11, p, set, 0, NULL};
	const double M = 2400, vp = 30 / 3.6;
	struct collision_spec sp = {.type = COLLISION_MOVING_BARRIER,
				    .trolley_mass_kg = M, .partner_speed_kmh = 30};
	for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
		if (crun_go(sv, r, &a, NULL, &sp, integ, integ == SOLVE_CVODE ? 1e-8 : 0))
			continue;
		double ms = r->side[0].mass[0] + r->side[0].mass[1];
		double v0 = 56 / 3.6, vrel = v0 + vp;
		double vc = (ms * v0 - M * vp) / (ms + M);
		double mu = ms * M / (ms + M);
		int last = r->tr.n - 1, nm = r->tr.n_masses;
		double vs = (r->side[0].mass[0] * r->tr.v[last * nm] +
			     r->side[0].mass[1] * r->tr.v[last * nm + 1]) / ms;
		double vt = r->tr.v[last * nm + r->c.m_iface];
		double absorbed = r->mx.energy_initial_j - r->mx.energy_kinetic_end_j;
		printf("plastic two-mass (%s): vehicle %.5f, trolley %.5f, closed form "
		       "%.5f m/s; absorbed %.1f J, 1/2 mu v_rel^2 %.1f J\n",
		       r->tr.method, vs, vt, vc, absorbed, 0.5 * mu * vrel * vrel);
		/* k_u 1e11 N/m gives back F^2 / (2 k_u) ~ 1 J of ~1e5 J: the
		 * velocities stay within 0.5 % of v_rel of the common one */
		CHECK(fabs(vs - vc) <= 5e-3 * vrel && fabs(vt - vc) <= 5e-3 * vrel,
		      "common velocity: %g %g vs %g", vs, vt, vc);
		CHECK_NEAR(absorbed, 0.5 * mu * vrel * vrel, 1e-3,
			   "absorbed energy 1/2 mu v_rel^2");
		struct collision_summary cs;
		collision_summarize(&r->c, &r->tr, &cs);
		CHECK(cs.restitution >= 0 && cs.restitution < 0.01,
		      "perfectly plastic: restitution %g", cs.restitution);
		CHECK_NEAR(cs.energy_absorbed_j[0] + cs.energy_absorbed_j[1],
			   0.5 * mu * vrel * vrel, 1e-3, "absorbed per side, summed");
		CHECK_NEAR(cs.delta_v_kmh[0] * ms, cs.delta_v_kmh[1] * M, 1e-6,
			   "delta-v in the inverse mass ratio");
		CHECK_NEAR(cs.closing_speed_kmh, 86, 1e-12, "closing speed 56 + 30");
		printf("  summary: restitution %.4f, delta-v %.3f / %.3f km/h, EES %.2f km/h\n",
		       cs.restitution, cs.delta_v_kmh[0], cs.delta_v_kmh[1], cs.ees_kmh[0]);
	}
	crun_free(r);
}

static void test_mass_ratio(struct solver *sv)
{
	struct crun *r = crun_new();
	struct side_cfg light = {"bl", 56, 1500, NULL, 1, 0, NULL, NULL, 0, NULL};
	struct side_cfg heavy = {"bl", 56, 2400, NULL, 1, 0, NULL, NULL, 0, NULL};
	struct collision_spec sp = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 56};

	if (crun_go(sv, r, &light, &heavy, &sp, SOLVE_DOPRI5, 0) == 0) {
		int last = r->tr.n - 1, nm = r->tr.n_masses;
		double ms = 0, mp = 0, ps = 0, pp = 0;
		for (int j = 0; j < r->c.nm[0]; j++) {
			ms += r->side[0].mass[j];
			ps += r->side[0].mass[j] * r->tr.v[last * nm + r->c.mass0[0] + j];
		}
		for (int j = 0; j < r->c.nm[1]; j++) {
			mp += r->side[1].mass[j];
			pp += r->side[1].mass[j] * r->tr.v[last * nm + r->c.mass0[1] + j];
		}
		double v0 = 56 / 3.6;
		double dvs = v0 - ps / ms, dvp = (pp / mp) - (-v0);
		/* the 0.1 kg plate holds the rest of the momentum */
		double pl = r->c.iface_kg * (r->tr.v[last * nm + r->c.m_iface] -
					     r->tr.v[r->c.m_iface]);
		CHECK(fabs(ms * dvs - mp * dvp - pl) <= 1e-9 * ms * v0,
		      "momentum exchanged: %.9g vs %.9g + plate %.3g", ms * dvs,
		      mp * dvp, pl);
		printf("1500 vs 2400 kg head-on at 56 km/h: delta-v %.3f and %.3f km/h, "
		       "ratio %.6f (mass ratio %.6f)\n", 3.6 * dvs, 3.6 * dvp,
		       dvs / dvp, mp / ms);
		CHECK(dvs > dvp, "the lighter car takes the larger delta-v");
		/* within the plate's share of the momentum (0.1 kg of 1566) */
		CHECK_NEAR(dvs / dvp, mp / ms, 1e-4, "delta-v ratio = inverse mass ratio");
	}
	crun_free(r);
}

static void test_plate_mass(struct solver *sv)
{
	struct crun *r = crun_new();
	struct metrics a0, a1, b0, b1;
	const double d_eidv[] = {0.3, 0.1, 2, 3};
	double worst = 0;
	const char *which = "";
	const struct { const char *m; const double *d; } subj[] = {
		{"bl", NULL}, {"eidv", d_eidv}, {"kamal", NULL}};

	for (int k = 0; k < 3; k++) {
		struct side_cfg a = {subj[k].m, 56, 0, subj[k].d, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg b = {"bl", 56, 2400, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct collision_spec sp = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 56};
		if (crun_go(sv, r, &a, &b, &sp, SOLVE_CVODE, 1e-9))
			continue;
		side_metrics(r, 0, &a0);
		side_metrics(r, 1, &a1);
		sp.interface_mass_kg = 0.5 * COLLISION_INTERFACE_KG;
		if (crun_go(sv, r, &a, &b, &sp, SOLVE_CVODE, 1e-9))
			continue;
		side_metrics(r, 0, &b0);
		side_metrics(r, 1, &b1);
		const char *w0 = "", *w1 = "";
		double d0 = metrics_diff(&b0, &a0, &w0), d1 = metrics_diff(&b1, &a1, &w1);
		if (fmax(d0, d1) > worst) {
			worst = fmax(d0, d1);
			which = d0 > d1 ? w0 : w1;
		}
		CHECK(d0 <= PLATE_REL && d1 <= PLATE_REL,
		      "%s vs bl 2400: halving the plate moved %s by %.3g / %s by %.3g",
		      subj[k].m, w0, d0, w1, d1);
	}
	printf("contact plate %g kg -> %g kg: worst metric moved %.2e (%s)\n",
	       COLLISION_INTERFACE_KG, 0.5 * COLLISION_INTERFACE_KG, worst, which);
	crun_free(r);
}

/* Worst relative difference of the collision figures: each side's
 * delta-v and absorbed energy, the restitution (against 0.01 at least). */
static double summary_diff(const struct collision_summary *a,
			   const struct collision_summary *b)
{
	double d = fabs(a->restitution - b->restitution) /
		   fmax(fabs(b->restitution), 1e-2);
	for (int q = 0; q < 2; q++) {
		d = fmax(d, fabs(a->delta_v_kmh[q] - b->delta_v_kmh[q]) / b->delta_v_kmh[q]);
		d = fmax(d, fabs(a->energy_absorbed_j[q] - b->energy_absorbed_j[q]) /
			    b->energy_absorbed_j[q]);
	}
	return d;
}

/* The default vehicle-partner interface (the 0.1 kg plate on its slow
 * manifold, collision.h) against the plate integrated in full
 * (interface_mass_kg set: CVODE at rtol 1e-9): every metric of both
 * sides and the collision figures within SLOW_REL, on every model as
 * subject against a 2400 kg bl, as the 2400 kg partner of a bl, and
 * head-on against itself at 56 vs 50 km/h, wherever the run used it (a
 * run DP5 hands to CVODE BDF is the plate's, unchanged).  And it is what
 * makes the damped fronts cheap: eidv against the 2400 kg bl stays with
 * DP5 (the full plate is handed to CVODE BDF). */
static void test_slow_interface(struct solver *sv)
{
	struct crun *r = crun_new();
	struct metrics a0, a1, b0, b1;
	struct collision_summary sa, sb;
	double worst = 0;
	const char *which = "";
	int pairs = 0, dp5 = 0;

	for (int k = 0; all_models[k]; k++) {
		struct side_cfg m = {all_models[k], 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg m50 = m, m2400 = m;
		struct side_cfg bl = {"bl", 56, 2400, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg bl56 = {"bl", 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
		m50.speed_kmh = 50;
		m2400.mass_kg = 2400;
		const struct { const struct side_cfg *a, *b; double vp; const char *what; } cs[] = {
			{&m, &bl, 56, "vs bl 2400 kg"},
			{&bl56, &m2400, 56, "as the 2400 kg partner of bl"},
			{&m, &m50, 50, "vs itself at 50 km/h"},
		};
		for (int c = 0; c < 3; c++) {
			struct collision_spec sp = {.type = COLLISION_VEHICLE,
						    .partner_speed_kmh = cs[c].vp};
			if (crun_go(sv, r, cs[c].a, cs[c].b, &sp, SOLVE_DOPRI5, 0))
				continue;
			/* a run DP5 found stiff is the plate's from the start
			 * (collision.h): nothing new to compare */
			int slow = r->c.massless;
			const char *method = r->tr.method;
			if (!slow) {
				CHECK(strcmp(method, "dopri5") != 0 ||
				      strcmp(all_models[k], "eidv") != 0 || c != 0,
				      "eidv vs bl 2400 off the slow manifold");
				continue;
			}
			side_metrics(r, 0, &a0);
			side_metrics(r, 1, &a1);
			collision_summarize(&r->c, &r->tr, &sa);
			sp.interface_mass_kg = COLLISION_INTERFACE_KG;
			if (crun_go(sv, r, cs[c].a, cs[c].b, &sp, SOLVE_CVODE, 1e-9))
				continue;
			CHECK(!r->c.massless, "an interface mass asked for: the plate");
			side_metrics(r, 0, &b0);
			side_metrics(r, 1, &b1);
			collision_summarize(&r->c, &r->tr, &sb);
			const char *w0 = "", *w1 = "";
			double d0 = metrics_diff(&a0, &b0, &w0), d1 = metrics_diff(&a1, &b1, &w1);
			double ds = summary_diff(&sa, &sb);
			CHECK(d0 <= SLOW_REL && d1 <= SLOW_REL && ds <= SLOW_REL,
			      "%s %s: slow-manifold interface vs the plate: %s off %.3g, "
			      "partner %s %.3g, collision figures %.3g", all_models[k],
			      cs[c].what, w0, d0, w1, d1, ds);
			double d = fmax(fmax(d0, d1), ds);
			if (d > worst) {
				worst = d;
				which = d == d0 ? w0 : d == d1 ? w1 : "collision figures";
			}
			pairs += slow;
			dp5 += slow && strcmp(method, "dopri5") == 0;
			if (strcmp(all_models[k], "eidv") == 0 && c == 0) {
				CHECK(slow, "eidv vs bl 2400: the interface on its slow manifold");
				CHECK(strcmp(method, "dopri5") == 0,
				      "eidv vs bl 2400: DP5 throughout (%s)", method);
			}
		}
	}
	CHECK(pairs > 0, "some pair ran on the slow manifold");
	printf("slow-manifold interface vs the full plate: %d pairs on it (%d with "
	       "DP5 throughout), worst %.2e (%s)\n", pairs, dp5, worst, which);
	crun_free(r);
}

/* ---- identical vehicles head-on at unequal speeds (issue 21) ---- */

#define TWIN_REL 1e-4           /* each side the other's mirror image */
#define TWIN_DEFORM_M 1e-4      /* the two crushes */

/* Side k's metrics seen from the frame moving at the mean of the two
 * impact speeds (every velocity shifted by that frame's, the positions
 * by its travel): by Galilean invariance two identical vehicles at
 * v_s and v_p head-on are both one at (v_s + v_p) / 2 into its twin, so
 * the metrics that read absolute velocities (the target pulse, the
 * rebound) compare too. */
static void twin_metrics(struct crun *r, int k, double vm_kmh,
			 struct metrics *mx)
{
	struct trace st;
	struct target_pulse tp;
	struct model_inst *mi = malloc(sizeof(*mi));
	double dv = (r->side[k].v0 * 3.6 - vm_kmh) / 3.6;

	trace_init(&st);
	collision_side_trace(&r->c, &r->tr, k, &st);
	for (int i = 0; i < st.n; i++)
		for (int j = 0; j < st.n_masses; j++) {
			st.v[i * st.n_masses + j] -= dv;
			st.x[i * st.n_masses + j] -= dv * st.t[i];
		}
	st.ke0 = 0;
	for (int j = 0; j < st.n_masses; j++)
		st.ke0 += 0.5 * r->side[k].mass[j] * st.v[j] * st.v[j];
	*mi = r->side[k];
	mi->v0 = vm_kmh / 3.6;
	target_pulse_default(vm_kmh, &tp);
	memset(mx, 0, sizeof(*mx));
	metrics_compute(mi, &st, &tp, mx);
	trace_release(&st);
	free(mi);
}

/* Two identical vehicles of every model head-on at 56 and 50 km/h, with
 * DP5 (where it hands the run to CVODE BDF, too) and CVODE at their
 * defaults and CVODE at rtol 1e-9: each side's metrics the other's
 * within TWIN_REL, the crushes within TWIN_DEFORM_M m; and DP5 agreeing
 * with CVODE at rtol 1e-9 within XVAL_REL (the suite's cross-validation,
 * test_plastic_all_chain).  A kamal twin on BDF once unloaded two
 * zero-clearance members of one side only (their rates ~1e-11 m/s,
 * below the tolerances, crossed 0 by the integration's noise) and
 * reloaded them onto the unloading line: 44 g against its twin's 28 g;
 * kamal_iv's twins on CVODE unloaded F2 together and one went back onto
 * the envelope (kamal.c, law_on_root): PHD 14 % apart. */
static void test_twin_unequal(struct solver *sv)
{
	struct crun *r = crun_new();
	struct collision_spec sp = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 50};
	const struct { int integ; double rtol; } runs[] = {
		{SOLVE_DOPRI5, 0}, {SOLVE_CVODE, 0}, {SOLVE_CVODE, 1e-9}};
	struct metrics m[3][2];
	double wm = 0, wd = 0, wx = 0;
	const char *which = "";

	for (int k = 0; all_models[k]; k++) {
		struct side_cfg a = {all_models[k], 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
		struct side_cfg b = a;
		b.speed_kmh = 50;
		int ok = 1;
		for (int j = 0; j < 3 && ok; j++) {
			if (crun_go(sv, r, &a, &b, &sp, runs[j].integ, runs[j].rtol)) {
				ok = 0;
				break;
			}
			const char *w = "";
			twin_metrics(r, 0, 53, &m[j][0]);
			twin_metrics(r, 1, 53, &m[j][1]);
			double d = metrics_diff(&m[j][0], &m[j][1], &w);
			double dd = fabs(m[j][0].max_deformation_m - m[j][1].max_deformation_m);
			if (d > wm) {
				wm = d;
				which = w;
			}
			wd = fmax(wd, dd);
			CHECK(d <= TWIN_REL && dd <= TWIN_DEFORM_M,
			      "%s twins at 56/50 km/h (%s, rtol %g): %s off %.3g between "
			      "the sides, crushes %.6g / %.6g m", all_models[k],
			      r->tr.method, runs[j].rtol, w, d,
			      m[j][0].max_deformation_m, m[j][1].max_deformation_m);
		}
		if (!ok)
			continue;
		for (int q = 0; q < 2; q++) {
			const char *w = "";
			double d = metrics_diff(&m[0][q], &m[2][q], &w);
			wx = fmax(wx, d);
			CHECK(d <= XVAL_REL, "%s twins at 56/50 km/h, %s: DP5 vs CVODE "
			      "(rtol 1e-9) %s off %.3g", all_models[k],
			      q ? "partner" : "subject", w, d);
		}
	}
	printf("identical vehicles head-on at 56/50 km/h: worst side-to-side metric "
	       "%.2e (%s), crushes %.2e m; worst DP5-CVODE %.2e\n", wm, which, wd, wx);
	crun_free(r);
}

/* The mass of side k behind its barrier element i: the one whose local
 * position follows the element's stroke while it carries load
 * (tests/test_barrier.c's reading); -1 if none. */
static double local_x(const struct crun *r, int k, int i, int j)
{
	int nm = r->tr.n_masses;
	double z = r->tr.x[i * nm + r->c.m_iface];
	double x = r->tr.x[i * nm + r->c.mass0[k] + j];
	return k == 0 ? x - z : z - x;
}

static int behind_local(const struct crun *r, int k, int e)
{
	int ne = r->tr.n_elems, best = -1;
	double best_dev = INFINITY;

	for (int j = 0; j < r->c.nm[k]; j++) {
		double dev = 0;
		for (int i = 1; i < r->tr.n; i++)
			if (r->tr.force[i * ne + r->c.elem0[k] + e] > 0)
				dev = fmax(dev, fabs(local_x(r, k, i, j) -
						     r->tr.stroke[i * ne + r->c.elem0[k] + e]));
		if (dev < best_dev) {
			best_dev = dev;
			best = j;
		}
	}
	return best_dev <= 1e-8 ? best : -1;
}

/* Worst penetration (m) of either side's front through the interface:
 * a mass ahead of its barrier member's stroke, in the interface frame. */
static double fronts_penetration(const struct crun *r)
{
	double w = -INFINITY;
	int ne = r->tr.n_elems;

	for (int k = 0; k < r->c.n_sides; k++) {
		const struct model *m = r->side[k].m;
		for (int e = 0; e < m->n_elems; e++) {
			if (!m->elems[e].barrier)
				continue;
			int j = behind_local(r, k, e);
			if (j < 0)
				continue;
			for (int i = 0; i < r->tr.n; i++)
				w = fmax(w, local_x(r, k, i, j) -
					    r->tr.stroke[i * ne + r->c.elem0[k] + e]);
		}
	}
	return w;
}

static void test_fronts_invariant(struct solver *sv)
{
	struct crun *r = crun_new();
	struct collision_spec vtv = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 56};
	struct collision_spec mpdb = {.type = COLLISION_MOVING_BARRIER,
				      .trolley_mass_kg = 1400, .partner_speed_kmh = 50};
	double worst = -INFINITY;
	int runs = 0;

	collision_face_preset("mpdb", &mpdb.face);
	for (int k = 0; all_models[k]; k++) {
		const struct model *m = model_find(all_models[k]);
		int nd = m->n_design, ncorner = 1 << nd;
		for (int cn = 0; cn <= ncorner; cn++) {
			double d[MODEL_MAX_DESIGN];
			for (int q = 0; q < nd; q++) {
				const struct model_param *dp = &m->design[q];
				d[q] = cn == ncorner ? 0.5 * (dp->min + dp->max)
				       : (cn >> q) & 1 ? dp->max : dp->min;
			}
			struct side_cfg a = {all_models[k], 56, 0, nd ? d : NULL, 0, 0, NULL, NULL, 0, NULL};
			struct side_cfg b = {"bl", 56, 2400, NULL, 0, 0, NULL, NULL, 0, NULL};
			struct side_cfg a2 = a, bl = {"bl", 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
			a2.mass_kg = 2400;
			const struct { const struct side_cfg *x, *y; const struct collision_spec *sp; } cs[] = {
				{&a, &b, &vtv}, {&bl, &a2, &vtv}, {&a, NULL, &mpdb}};
			for (int c = 0; c < 3; c++) {
				if (crun_go(sv, r, cs[c].x, cs[c].y, cs[c].sp, SOLVE_DOPRI5, 0))
					continue;
				runs++;
				double p = fronts_penetration(r);
				int nb = 0;
				for (int q = 0; q < r->c.n_sides; q++)
					for (int e = 0; e < r->side[q].m->n_elems; e++)
						nb += r->side[q].m->elems[e].barrier;
				/* kamal's members declare no barrier element:
				 * nothing to follow against the MPDB */
				CHECK(p > -INFINITY || nb == 0, "%s corner %d case %d: "
				      "no front member found in contact", all_models[k],
				      cn, c);
				worst = fmax(worst, p);
				CHECK(p <= FRONT_TOL_M, "%s corner %d case %d: a front passed "
				      "the interface by %.3g m", all_models[k], cn, c, p);
			}
		}
	}
	printf("fronts never pass through each other: %d runs over the design "
	       "boxes, worst %.2e m\n", runs, worst);
	crun_free(r);
}

static void test_overlap(struct solver *sv)
{
	const struct model *m = model_find("eidv");
	struct model_inst *a = malloc(sizeof(*a)), *b = malloc(sizeof(*b));
	struct trace ta, tb;
	struct metrics ma, mb;
	double p[MODEL_MAX_PARAMS];
	unsigned char set[MODEL_MAX_PARAMS] = {0};
	const char *scaled[] = {"k_L", "k_NL", "k_eqv", "d_L", "d_NL", "k_r1", "k_r2"};

	trace_init(&ta);
	trace_init(&tb);
	/* overlap 0.5 = every structure and add-on force law halved */
	model_inst_prepare(a, m, 56, 0, NULL, NULL, NULL, NULL);
	a->overlap = 0.5;
	for (int i = 0; i < 7; i++) {
		int q = model_param_index(m, scaled[i]);
		set[q] = 1;
		p[q] = 0.5 * m->params[q].def;
	}
	model_inst_prepare(b, m, 56, 0, p, set, NULL, NULL);
	memset(&ma, 0, sizeof(ma));
	memset(&mb, 0, sizeof(mb));
	if (run_one(sv, a, SOLVE_DOPRI5, 0, &ta, &ma) == 0 &&
	    run_one(sv, b, SOLVE_DOPRI5, 0, &tb, &mb) == 0) {
		double d = metrics_diff(&ma, &mb, NULL);
		CHECK(d <= 1e-12, "eidv overlap 0.5 = halved force laws: off %.3g", d);
		CHECK(ma.max_deformation_m > 0, "overlap run");
	}
	free(a);
	free(b);
	trace_release(&ta);
	trace_release(&tb);
}

/* ---- kamal offset: the members' lateral shares (kamal_vehicle.h) ---- */

#define KAMAL_EXACT 1e-12       /* the same arithmetic: bit for bit */

/* A kamal model's data: the table's vehicle, each member's lateral share
 * (NULL: the default 1). */
static double *kamal_data(const struct model *m, const double *share)
{
	double *d = calloc(KAMAL_DATA_DOUBLES(m), sizeof(double));
	for (int i = 0; i < m->n_params; i++)
		d[i] = m->params[i].def;
	for (int j = 0; j < KAMAL_NMEM; j++)
		kamal_lateral(m, d)[j] = share ? share[j] : KAMAL_LATERAL_DEFAULT;
	return d;
}

/* kamal at overlap w with the lateral shares `share` (NULL: all 1) vs the
 * full-width kamal whose members' force factors (_scale) and unloading
 * slopes (_S) are each multiplied by 1 - share (1 - w): the same run. */
static void kamal_offset_equiv(struct solver *sv, const char *id, double w,
			       const double *share)
{
	const struct model *m = model_find(id);
	static const char *const mem[KAMAL_NMEM] = {"F1", "F2", "F3", "F4", "F5",
						      "F6", "F7", "F8"};
	struct model_inst *a = malloc(sizeof(*a)), *b = malloc(sizeof(*b));
	double *p = calloc(MODEL_MAX_PARAMS, sizeof(double)), *data = kamal_data(m, share);
	unsigned char set[MODEL_MAX_PARAMS] = {0};
	struct trace ta, tb;
	struct metrics ma, mb;
	char n[32];

	trace_init(&ta);
	trace_init(&tb);
	model_inst_prepare(a, m, 56, 0, NULL, NULL, NULL, data);
	a->overlap = w;
	for (int j = 0; j < KAMAL_NMEM; j++) {
		double f = kamal_engaged(share ? share[j] : 1, w);
		snprintf(n, sizeof(n), "%s_scale", mem[j]);
		int q = model_param_index(m, n);
		set[q] = 1;
		p[q] = f * m->params[q].def;
		snprintf(n, sizeof(n), "%s_S", mem[j]);
		q = model_param_index(m, n);
		set[q] = 1;
		p[q] = m->params[q].def * f;
	}
	/* the add-ons engage w, as the chain models' members do */
	static const char *const addon[] = {"k_eqv", "d_L", "d_NL", "k_r1", "k_r2", NULL};
	for (int i = 0; m->n_design && addon[i]; i++) {
		int q = model_param_index(m, addon[i]);
		set[q] = 1;
		p[q] = m->params[q].def * w;
	}
	model_inst_prepare(b, m, 56, 0, p, set, NULL, NULL);
	memset(&ma, 0, sizeof(ma));
	memset(&mb, 0, sizeof(mb));
	if (run_one(sv, a, SOLVE_DOPRI5, 0, &ta, &ma) == 0 &&
	    run_one(sv, b, SOLVE_DOPRI5, 0, &tb, &mb) == 0) {
		const char *which = "";
		double d = metrics_diff(&ma, &mb, &which);
		CHECK(d <= KAMAL_EXACT, "%s overlap %g (shares %s) = members scaled by "
		      "their engaged share: off %.3g (%s)", id, w, share ? "mixed" : "1",
		      d, which);
		CHECK(ma.max_deformation_m > 0, "%s offset run", id);
	}
	free(a);
	free(b);
	free(p);
	free(data);
	trace_release(&ta);
	trace_release(&tb);
}

static void test_kamal_offset(struct solver *sv)
{
	/* the barrier-face members spread across the width, the inner ones
	 * loaded through the masses, the radiator half and half */
	static const double share[KAMAL_NMEM] = {1, 1, 0, 1, 0, 0.5, 0, 0.25};
	const struct model *m = model_find("kamal_eidv");
	double *d1 = kamal_data(m, NULL), *dm = kamal_data(m, share);
	struct crun *r = crun_new();
	struct collision_spec vtv = {.type = COLLISION_VEHICLE, .partner_speed_kmh = 50};
	struct collision_spec mpdb = {.type = COLLISION_MOVING_BARRIER,
				      .trolley_mass_kg = 1400, .partner_speed_kmh = 50};
	struct metrics m0, m1, m2;

	kamal_offset_equiv(sv, "kamal", 0.5, NULL);
	kamal_offset_equiv(sv, "kamal", 0.4, share);
	kamal_offset_equiv(sv, "kamal_iv", 0.4, share);
	kamal_offset_equiv(sv, "kamal_eidv", 0.4, share);

	/* overlap 1: any shares give the table's full-width run, bit for
	 * bit (the engaged share is exactly 1 and the offset is not even
	 * applied) */
	collision_face_preset("mpdb", &mpdb.face);
	struct side_cfg k0 = {"kamal_eidv", 56, 0, NULL, 0, 0, NULL, NULL, 0, NULL};
	struct side_cfg k1 = k0, k2 = k0;
	k1.overlap = 1;
	k1.data = d1;
	k2.overlap = 1;
	k2.data = dm;
	if (crun_go(sv, r, &k0, NULL, &mpdb, SOLVE_DOPRI5, 0) == 0) {
		side_metrics(r, 0, &m0);
		if (crun_go(sv, r, &k1, NULL, &mpdb, SOLVE_DOPRI5, 0) == 0)
			side_metrics(r, 0, &m1);
		if (crun_go(sv, r, &k2, NULL, &mpdb, SOLVE_DOPRI5, 0) == 0)
			side_metrics(r, 0, &m2);
		CHECK(metrics_diff(&m0, &m1, NULL) == 0 && metrics_diff(&m0, &m2, NULL) == 0 &&
		      m0.energy_balance_error == m2.energy_balance_error,
		      "kamal_eidv overlap 1 with lateral shares = the full-width run");
	}

	/* momentum and both sides' energy with a kamal offset, as subject
	 * (against a bl and the MPDB) and as partner, both integrators */
	struct side_cfg ks = k0, kp = k0, bl = {"bl", 50, 2400, NULL, 0, 0, NULL, NULL, 0, NULL};
	ks.overlap = 0.4;
	ks.data = dm;
	kp.model = "kamal";
	kp.speed_kmh = 50;
	kp.overlap = 0.5;
	struct side_cfg bl56 = {"bl", 56, 0, NULL, 0, 0, NULL, NULL, 0.5, NULL};
	const struct { const struct side_cfg *a, *b; const struct collision_spec *sp; const char *what; } cases[] = {
		{&ks, &bl, &vtv, "kamal_eidv (overlap 0.4, shares) vs bl 2400 kg"},
		{&ks, NULL, &mpdb, "kamal_eidv (overlap 0.4, shares) into the MPDB"},
		{&bl56, &kp, &vtv, "bl vs a kamal partner (overlap 0.5)"},
	};
	double wp = 0, wb = 0, crush[2] = {0};
	for (int c = 0; c < 3; c++)
		for (int integ = 0; integ < SOLVE_N_INTEGRATORS; integ++) {
			if (crun_go(sv, r, cases[c].a, cases[c].b, cases[c].sp, integ,
				    integ == SOLVE_CVODE ? 1e-8 : 0))
				continue;
			double p = worst_momentum(r), bal = fabs(r->mx.energy_balance_error);
			wp = fmax(wp, p);
			wb = fmax(wb, bal);
			CHECK(p <= MOMENTUM_REL, "%s (%s): momentum off %.3g", cases[c].what,
			      r->tr.method, p);
			CHECK(bal <= BALANCE_MAX, "%s (%s): balance %.3g", cases[c].what,
			      r->tr.method, bal);
			if (c == 1 && integ == SOLVE_DOPRI5) {
				side_metrics(r, 0, &m1);
				crush[1] = m1.max_deformation_m;
			}
		}
	/* an offset engages less structure: the front crushes deeper than
	 * at full width */
	crush[0] = m0.max_deformation_m;
	CHECK(crush[1] > crush[0], "kamal_eidv into the MPDB: offset crush %.4g m > "
	      "full width %.4g m", crush[1], crush[0]);
	printf("kamal offset: worst momentum drift %.2e, worst balance %.2e; MPDB "
	       "crush %.3f m full width, %.3f m at overlap 0.4\n", wp, wb, crush[0],
	       crush[1]);
	crun_free(r);
	free(d1);
	free(dm);
}

static void test_bad_input(void)
{
	struct model_inst s, mi;
	struct collision *c = malloc(sizeof(*c));
	struct err e;
	struct collision_spec sp = {.type = COLLISION_MOVING_BARRIER};

	model_inst_prepare(&s, model_find("bl"), 56, 0, NULL, NULL, NULL, NULL);
	sp.trolley_mass_kg = 0;
	CHECK(collision_prepare(c, &sp, &s, NULL, &mi, &e) && e.status == 400 &&
	      strstr(e.msg, "load_case.mass_kg"), "trolley 0 kg: %s", e.msg);
	sp.trolley_mass_kg = 2e8;
	CHECK(collision_prepare(c, &sp, &s, NULL, &mi, &e) && strstr(e.msg, "mass_kg"),
	      "trolley 2e8 kg: %s", e.msg);
	sp.trolley_mass_kg = 1400;
	collision_face_preset("mpdb", &sp.face);
	sp.face.d_m[2] = sp.face.d_m[1];
	CHECK(collision_prepare(c, &sp, &s, NULL, &mi, &e) &&
	      strstr(e.msg, "force_deflection_n[2]"), "curve not increasing: %s", e.msg);
	collision_face_preset("mpdb", &sp.face);
	sp.face.f_n[1] = -1;
	CHECK(collision_prepare(c, &sp, &s, NULL, &mi, &e) &&
	      strstr(e.msg, "force_deflection_n[1]"), "negative force: %s", e.msg);
	collision_face_preset("mpdb", &sp.face);
	sp.face.unload_k = 1e6;
	CHECK(collision_prepare(c, &sp, &s, NULL, &mi, &e) &&
	      strstr(e.msg, "unloading_slope_n_per_m"), "slope below the curve's: %s", e.msg);
	struct collision_spec v = {.type = COLLISION_VEHICLE};
	CHECK(collision_prepare(c, &v, &s, NULL, &mi, &e) && strstr(e.msg, "partner"),
	      "vehicle without partner: %s", e.msg);
	struct collision_face f;
	CHECK(collision_face_preset("nope", &f) == -1, "unknown preset");
	for (int i = 0; collision_face_presets[i]; i++) {
		CHECK(collision_face_preset(collision_face_presets[i], &f) == 0 &&
		      collision_face_check(&f, "load_case.face", &e) == 0 &&
		      collision_face_preset_docs[i] != NULL,
		      "preset %s valid and documented", collision_face_presets[i]);
	}
	free(c);
}

int main(void)
{
	struct solver *s = solver_new();

	test_plastic_closed_form(s);
	test_bl_restitution(s);
	test_plastic_all_chain(s);
	test_elastic_default(s);
	test_momentum_energy(s);
	test_mirror_and_trolley(s);
	test_plastic_two_mass(s);
	test_mass_ratio(s);
	test_plate_mass(s);
	test_slow_interface(s);
	test_twin_unequal(s);
	test_fronts_invariant(s);
	test_overlap(s);
	test_kamal_offset(s);
	test_bad_input();
	solver_free(s);
	TEST_MAIN_END();
}
