/*
 * The damped models implement SPEC 3 exactly, with SPEC 2's defaults (two
 * rails, two absorbers).  Each model's equations are written out again
 * here, independently of models/, straight from SPEC 3, and integrated
 * with a classical fixed-step RK4 (dt = 2 us, test-only code); the
 * library's CVODE result must agree up to the time of peak deformation
 * (before any member leaves the barrier, where the two need no contact
 * logic): deformation, bumper travel and vehicle deceleration within
 * 0.1 % of their peak values, for the default and a non-default design.
 */
#include <string.h>
#include "test.h"
#include "../api/scenario.h"

/* SPEC 2 */
static const double MV = 1500, MO = 65.7, MB = 50, KO = 98.1e3, CO = 2.54e3,
	DOC = 0.005, KL = 100e3, KNL = 2000e3, KEQV = 441.2e3, DL = 16000,
	D2 = 200, DNL = 40, KR1 = 1500e3, KR2 = 15e6;

static double stop(double s, double s0, double s1)
{
	if (s < s0)
		return 0;
	if (s < s1)
		return KR1 * (s - s0);
	return KR1 * (s1 - s0) + KR2 * (s - s1);
}

static double fstr(double d)
{
	return KL * d + KNL * d * d * d;
}

struct ref {
	const char *model;
	double d[4]; /* design factors in the model's table order */
};

/* y = xv, vv, xo, vo, xb, vb; returns accelerations in a[] (v, o, b) */
static void rhs(const struct ref *r, const double *y, double *a)
{
	double rel = y[2] - y[0], relv = y[3] - y[1];
	double frest = rel >= DOC ? KO * (rel - DOC) + CO * relv : 0;
	double xv = y[0], vv = y[1], xb = y[4], vb = y[5];
	const double *d = r->d;

	a[1] = -frest / MO;
	a[2] = 0;
	if (!strcmp(r->model, "id")) {
		double fd = d[0] * DL * vv + d[1] * D2 * vv * fabs(vv) +
			    d[2] * DNL * vv * vv * vv + stop(xv, 0.65, 0.70);
		a[0] = (-fstr(xv) - fd + frest) / MV;
	} else if (!strcmp(r->model, "iv")) {
		double f1 = d[0] * KEQV * xv + d[1] * (DL * vv + DNL * vv * vv * vv) +
			    stop(xv, 0.65, 0.70);
		a[0] = (-fstr(xv) - f1 + frest) / MV;
	} else if (!strcmp(r->model, "ed")) {
		double fd = d[0] * DL * vb + d[1] * D2 * vb * fabs(vb) +
			    d[2] * DNL * vb * vb * vb + stop(xb, 0.35, 0.40);
		a[2] = (fstr(xv - xb) - fd) / MB;
		a[0] = (-fstr(xv - xb) + frest) / MV;
	} else { /* eidv: lambda1, lambda2, mu1, mu2; evis: lambda2, mu1, mu2 */
		int evis = !strcmp(r->model, "evis");
		double l1 = evis ? 0 : d[0], l2 = evis ? d[0] : d[1];
		double m1 = evis ? d[1] : d[2], m2 = evis ? d[2] : d[3];
		double s = xv - xb, sd = vv - vb;
		double f1 = l1 * KEQV * s + m1 * (DL * sd + DNL * sd * sd * sd) +
			    stop(s, 0.65, 0.70);
		double f2 = l2 * KEQV * xb + m2 * (DL * vb + DNL * vb * vb * vb) +
			    stop(xb, 0.35, 0.40);
		a[2] = (fstr(s) + f1 - f2) / MB;
		a[0] = (-fstr(s) - f1 + frest) / MV;
	}
}

static void deriv(const struct ref *r, const double *y, double *dy)
{
	double a[3];
	rhs(r, y, a);
	dy[0] = y[1];
	dy[1] = a[0];
	dy[2] = y[3];
	dy[3] = a[1];
	dy[4] = y[5];
	dy[5] = a[2];
}

static void check(const struct ref *r, double v_kmh)
{
	struct scenario sc;
	struct sim sim;
	struct err e;
	struct solver *s = solver_new();
	json_t *j = json_pack("{s:s, s:f}", "model", r->model, "speed_kmh", v_kmh);
	char what[96];

	sim_init(&sim);
	scenario_from_json(j, NULL, &sc, &e);
	json_decref(j);
	for (int k = 0; k < sc.model->n_design; k++)
		sc.design[k] = r->d[k];
	if (sim_run(&sc, s, &sim, &e)) {
		CHECK(0, "%s: %s", r->model, e.msg);
		return;
	}
	const struct trace *tr = &sim.tr;
	int nm = tr->n_masses, three = nm == 3;
	double y[6] = {0, v_kmh / 3.6, 0, v_kmh / 3.6, 0, three ? v_kmh / 3.6 : 0};
	double h = 2e-6, t = 0, err_def = 0, err_acc = 0, err_xb = 0;
	double peak_def = sim.mx.max_deformation_m, peak_acc = 0;
	int steps_per_sample = (int)lround(1e-4 / h);

	for (int i = 0; i < tr->n && tr->t[i] <= sim.mx.max_deformation_t_s; i++) {
		if (i > 0) {
			for (int k = 0; k < steps_per_sample; k++) {
				double k1[6], k2[6], k3[6], k4[6], yt[6];
				deriv(r, y, k1);
				for (int q = 0; q < 6; q++) yt[q] = y[q] + 0.5 * h * k1[q];
				deriv(r, yt, k2);
				for (int q = 0; q < 6; q++) yt[q] = y[q] + 0.5 * h * k2[q];
				deriv(r, yt, k3);
				for (int q = 0; q < 6; q++) yt[q] = y[q] + h * k3[q];
				deriv(r, yt, k4);
				for (int q = 0; q < 6; q++)
					y[q] += h / 6 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q]);
				t += h;
			}
		}
		double a[3];
		rhs(r, y, a);
		double def = three ? y[0] - y[4] : y[0];
		err_def = fmax(err_def, fabs(def - tr->deformation[i]));
		err_acc = fmax(err_acc, fabs(a[0] - tr->a[i * nm]));
		peak_acc = fmax(peak_acc, fabs(a[0]));
		if (three)
			err_xb = fmax(err_xb, fabs(y[4] - tr->x[i * nm + 2]));
	}
	snprintf(what, sizeof(what), "%s %g km/h", r->model, v_kmh);
	CHECK(err_def <= 1e-3 * peak_def, "%s: deformation off by %.3g m (peak %.3g)",
	      what, err_def, peak_def);
	CHECK(err_acc <= 1e-3 * peak_acc, "%s: vehicle deceleration off by %.3g m/s^2 "
	      "(peak %.3g)", what, err_acc, peak_acc);
	CHECK(err_xb <= 1e-3 * 0.4, "%s: bumper travel off by %.3g m", what, err_xb);
	printf("%-5s %g km/h: max |def - ref| %.2e m, max |a - ref| %.2e m/s^2 (peak %.1f)\n",
	       r->model, v_kmh, err_def, err_acc, peak_acc);
	sim_release(&sim);
	solver_free(s);
}

/* A free member's relaxation rate solves its viscous law: for laws with
 * each term alone, all three and none, over forces of 1e-3 N to 1e6 N of
 * both signs, visc(v) = -fk to 1e-12 relative and v has the sign of -fk. */
static void check_visc_rate(void)
{
	const double law[][3] = {
		{16000, 0, 0}, {0, 200, 0}, {0, 0, 40}, {16000, 200, 40},
		{1, 1e6, 0}, {1e6, 0, 1e-3}, {0, 0, 0},
	};
	int bad = 0, n = 0;

	for (size_t l = 0; l < sizeof law / sizeof *law; l++)
		for (double f = 1e-3; f <= 1e6; f *= 3.7)
			for (int sgn = -1; sgn <= 1; sgn += 2, n++) {
				const double *c = law[l];
				double fk = sgn * f, v = elem_visc_rate(fk, c[0], c[1], c[2]);
				double got = elem_visc_force(v, c[0], c[1], c[2]);
				int none = c[0] <= 0 && c[1] <= 0 && c[2] <= 0;
				if (none ? v != 0 : (fabs(got + fk) > 1e-12 * f ||
						    (v < 0) != (fk > 0)))
					bad++;
			}
	CHECK(bad == 0, "elem_visc_rate solves the law: %d of %d wrong", bad, n);
}

int main(void)
{
	check_visc_rate();
	const struct ref refs[] = {
		{"id", {1, 0, 1}}, {"id", {8, 2.5, 14}},
		{"iv", {0.1, 1.65}}, {"iv", {0.6, 4}},
		{"ed", {1, 0, 1}}, {"ed", {6, 1, 20}},
		{"eidv", {0.3, 0.1, 2.0, 3.0}}, {"eidv", {0.15, 0.25, 0.5, 4.5}},
		{"evis", {0.1, 2.0, 3.0}}, {"evis", {0.3, 0.4, 1.2}},
	};
	/* SPEC 2: two rails, two absorbers */
	const struct model *m = model_find("eidv");
	const double want[] = {KL, KNL, KEQV, DL, DNL};
	const char *names[] = {"k_L", "k_NL", "k_eqv", "d_L", "d_NL"};
	for (int k = 0; k < 5; k++)
		CHECK(m->params[model_param_index(m, names[k])].def == want[k],
		      "default %s", names[k]);
	const struct model *mid = model_find("id");
	CHECK(mid->params[model_param_index(mid, "d_2")].def == D2, "default d_2");
	for (size_t k = 0; k < sizeof(refs) / sizeof(*refs); k++) {
		check(&refs[k], 56);
		check(&refs[k], 80);
	}
	TEST_MAIN_END();
}
