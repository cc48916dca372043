/*
 * This file contains the pulse's column table and its rounding
 * (pulse.h).
 */
#include <math.h>
#include <stdio.h>
#include "pulse.h"

int pulse_columns(const struct sim *r, struct pulse_column *c, int max)
{
	const struct model *m = r->mi.m;
	const struct trace *tr = &r->tr;
	int n = 0, nm = tr->n_masses, ne = tr->n_elems;

#define COL(nm_, v_, s_, o_, k_)                                            \
	do {                                                                \
		if (n < max) {                                              \
			snprintf(c[n].name, sizeof(c[n].name), "%s", nm_);  \
			c[n].v = (v_);                                      \
			c[n].stride = (s_);                                 \
			c[n].off = (o_);                                    \
			c[n].scale = (k_);                                  \
			n++;                                                \
		}                                                           \
	} while (0)
	COL("t_s", tr->t, 1, 0, 1);
	COL("vehicle_decel_g", tr->a, nm, 0, -1 / G_ACCEL);
	COL("occupant_decel_g", tr->a, nm, 1, -1 / G_ACCEL);
	COL("deformation_m", tr->deformation, 1, 0, 1);
	COL("occupant_excursion_m", tr->excursion, 1, 0, 1);
	for (int k = 0; k < m->n_masses; k++) {
		char b[80];
		snprintf(b, sizeof(b), "%s_x_m", m->mass_names[k]);
		COL(b, tr->x, nm, k, 1);
		snprintf(b, sizeof(b), "%s_v_ms", m->mass_names[k]);
		COL(b, tr->v, nm, k, 1);
		snprintf(b, sizeof(b), "%s_decel_g", m->mass_names[k]);
		if (k >= 2)
			COL(b, tr->a, nm, k, -1 / G_ACCEL);
	}
	for (int k = 0; k < m->n_elems; k++) {
		char b[80];
		const char *en = m->elems[k].name;
		snprintf(b, sizeof(b), "%s_force_n", en);
		COL(b, tr->force, ne, k, 1);
		snprintf(b, sizeof(b), "%s_stroke_m", en);
		COL(b, tr->stroke, ne, k, 1);
		snprintf(b, sizeof(b), "%s_stored_j", en);
		COL(b, tr->stored, ne, k, 1);
		snprintf(b, sizeof(b), "%s_dissipated_j", en);
		COL(b, tr->diss, ne, k, 1);
	}
#undef COL
	return n;
}

const char *const pulse_collision_names[PULSE_COLLISION_COLS] = {
	"vehicle_velocity_kmh", "occupant_velocity_kmh", "partner_decel_g",
	"partner_velocity_kmh"};

double pulse_collision_value(const struct sim *r, int k, int i)
{
	const struct collision *c = &r->coll->c;
	const struct trace *ct = &r->coll->ctr;
	int nm = ct->n_masses;
	int pm = c->n_sides > 1 ? c->mass0[1]
		 : c->m_body >= 0 ? c->m_body
		 : c->spec.type == COLLISION_MOVING_BARRIER ? c->m_iface : -1;

	switch (k) {
	case 0: return 3.6 * ct->v[i * nm + c->mass0[0]];
	case 1: return 3.6 * ct->v[i * nm + c->mass0[0] + 1];
	/* deceleration along the partner's own direction of travel */
	case 2: return pm < 0 ? 0 : ct->a[i * nm + pm] / G_ACCEL;
	default: return pm < 0 ? 0 : 3.6 * ct->v[i * nm + pm];
	}
}

/* round(x * 10^k) / 10^k with an exact power of ten is the double
 * nearest the decimal, so it prints short. */
double pulse_round7(double x)
{
	if (x == 0 || !isfinite(x))
		return x;
	int k = 6 - (int)floor(log10(fabs(x)));
	if (k >= 0 && k <= 22) {
		double s = pow(10, k);
		return round(x * s) / s;
	}
	if (k < 0 && k >= -22) {
		double s = pow(10, -k);
		return round(x / s) * s;
	}
	return x;
}

double pulse_value(const struct pulse_column *c, int i)
{
	return pulse_round7(c->v[i * c->stride + c->off] * c->scale);
}
