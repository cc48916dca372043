/*
 * This file contains the occupant injury criteria of SPEC 13 (Nij, the
 * peaks of a channel, the US NCAP frontal risk); definitions and sources
 * are in injury.h.
 */
#include <math.h>
#include <string.h>
#include "injury.h"
#include "../models/metrics.h"

static const struct nij_intercepts intercepts[] = {
	{"H3", "Hybrid III 50th percentile male", 6806, 6160, 310, 135, 0.01778, 0},
	{"HF", "Hybrid III 5th percentile female", 4287, 3880, 155, 67, 0.01778, 1},
};

const struct nij_intercepts *nij_intercepts_find(const char dummy[2])
{
	for (size_t i = 0; i < sizeof(intercepts) / sizeof(*intercepts); i++)
		if (!strncmp(intercepts[i].dummy, dummy, 2))
			return &intercepts[i];
	return NULL;
}

void nij_compute(const double *fz, const double *my, const double *fx, int n, double t0_s,
		 double dt_s, const struct nij_intercepts *c, struct nij *r)
{
	memset(r, 0, sizeof(*r));
	r->mode = "NTE";
	r->t_s = t0_s;
	r->tension_t_s = r->compression_t_s = t0_s;
	for (int i = 0; i < n; i++) {
		double moc = my[i] - (fx ? c->oc_offset_m * fx[i] : 0), t = t0_s + i * dt_s;
		int tension = fz[i] >= 0, flexion = moc >= 0;
		double v = fabs(fz[i]) / (tension ? c->tension_n : c->compression_n) +
			   fabs(moc) / (flexion ? c->flexion_nm : c->extension_nm);
		double *slot = tension ? (flexion ? &r->ntf : &r->nte) : (flexion ? &r->ncf : &r->nce);
		*slot = fmax(*slot, v);
		if (v > r->value) {
			r->value = v;
			r->t_s = t;
			r->mode = tension ? (flexion ? "NTF" : "NTE") : (flexion ? "NCF" : "NCE");
		}
		if (fz[i] > r->tension_n) {
			r->tension_n = fz[i];
			r->tension_t_s = t;
		}
		if (-fz[i] > r->compression_n) {
			r->compression_n = -fz[i];
			r->compression_t_s = t;
		}
	}
}

double injury_peak(const double *y, int n, double t0_s, double dt_s, int sign, double *t_s)
{
	double best = 0;

	*t_s = t0_s;
	for (int i = 0; i < n; i++)
		if (sign * y[i] > best) {
			best = sign * y[i];
			*t_s = t0_s + i * dt_s;
		}
	return best;
}

static double logistic(double a, double b, double x)
{
	return 1 / (1 + exp(a - b * x));
}

void ncap_frontal(const struct ncap_inputs *in, struct ncap *r)
{
	double nt = in->female ? 10.958 : 10.9745, nb = in->female ? 3.770 : 2.375;
	double cb = in->female ? 1.7212 : 1.568, rr;

	r->p_head = ais3_risk(in->hic15);  /* the project's one head curve (SPEC 4) */
	r->p_neck = fmax(logistic(3.2269, 1.9688, in->nij),
			 fmax(logistic(nt, nb, in->neck_tension_kn),
			      logistic(nt, nb, in->neck_compression_kn)));
	r->p_chest = logistic(10.5456, cb, pow(fmax(in->chest_deflection_mm, 0), 0.4612));
	r->p_femur = logistic(5.7949, 0.5196, in->femur_kn);
	r->p_joint = 1 - (1 - r->p_head) * (1 - r->p_neck) * (1 - r->p_chest) * (1 - r->p_femur);
	rr = r->relative_risk = r->p_joint / 0.15;
	r->stars = rr < 0.67 ? 5 : rr < 1.0 ? 4 : rr < 1.33 ? 3 : rr < 2.67 ? 2 : 1;
}
