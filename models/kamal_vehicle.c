/*
 * This file contains the plain-C work on kamal vehicle values
 * (kamal_vehicle.h): which models carry one, folding scale factors into
 * the curves, checking a vehicle against the model, and the per-element
 * energy account of a run.  The table itself is models/kamal.c's.
 */
#include <stdlib.h>
#include <string.h>
#include "kamal_vehicle.h"
#include "metrics.h"
#include "../common/err.h"

int kamal_is_vehicle_model(const struct model *m)
{
	return m && m->data_format &&
	       strcmp(m->data_format, kamal_vehicle_format.name) == 0;
}

int kamal_vehicle_rows(const struct model *m)
{
	return kamal_is_vehicle_model(m) ? kamal_vehicle_format.n_rows : 0;
}

static void fold_curve(const struct kamal_curve *c, double s, double *vals)
{
	for (int k = 1; k <= KAMAL_NPT; k++)
		vals[c->row + KAMAL_NPT + k] *= s;
}

void kamal_fold_scales(const struct model *m, double *vals)
{
	const struct kamal_vehicle_format *f = &kamal_vehicle_format;

	(void)m;
	for (int j = 0; j < KAMAL_NMEM; j++) {
		const struct kamal_member *mb = &f->members[j];
		int is = mb->row + f->member_fields[f->scale_field].row;
		fold_curve(&mb->load, vals[is], vals);
		if (mb->rearward.key)
			fold_curve(&mb->rearward, vals[is], vals);
		vals[is] = 1;
	}
}

double kamal_vehicle_mass(const double *vals)
{
	double s = 0;

	for (int i = 0; i < KAMAL_NMASS; i++)
		s += vals[kamal_vehicle_format.masses[i].row];
	return s;
}

int kamal_vehicle_check(const struct model *m, const double *vals, char *why,
			size_t whylen)
{
	struct model_inst *mi = xmalloc(sizeof(*mi));
	double y[MODEL_MAX_STATE];
	struct model_mode md;
	int bad;

	model_inst_prepare(mi, m, 0, 0, NULL, NULL, NULL, vals);
	bad = m->init(mi, y, &md) != 0;
	if (bad && whylen) {
		strncpy(why, mi->why, whylen - 1);
		why[whylen - 1] = 0;
	}
	free(mi);
	return bad ? -1 : 0;
}

void kamal_energy_account(const struct trace *tr, int k, struct kamal_energy *out)
{
	int ne = tr->n_elems;
	double in = metrics_absorbed_j(tr, k);
	double end = tr->n ? tr->stored[(tr->n - 1) * ne + k] +
			     tr->diss[(tr->n - 1) * ne + k] : 0;
	double back = in - end;
	double pct = tr->ke0 > 0 ? 100 / tr->ke0 : 0;

	out->absorbed_j = in;
	out->recovered_j = back;
	out->absorbed_pct = in * pct;
	out->recovered_pct = back * pct;
}
