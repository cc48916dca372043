/*
 * This file contains the helpers shared by every model and its callers
 * (model.h): parameter and design look-ups by name, the reason a model
 * rejects its parameters, the model's own mass, and the preparation of a
 * model instance: defaults, mass scaling (SPEC 7), user overrides and
 * design factors.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include "model.h"

int model_param_index(const struct model *m, const char *name)
{
	for (int i = 0; i < m->n_params; i++)
		if (strcmp(m->params[i].name, name) == 0)
			return i;
	return -1;
}

int model_design_index(const struct model *m, const char *name)
{
	for (int i = 0; i < m->n_design; i++)
		if (strcmp(m->design[i].name, name) == 0)
			return i;
	return -1;
}

int model_why(struct model_inst *mi, const char *msg)
{
	snprintf(mi->why, sizeof(mi->why), "%s", msg);
	return -1;
}

double model_own_mass(const struct model *m)
{
	double M = 0;
	for (const int *i = m->vehicle_mass_params; *i >= 0; i++)
		M += m->params[*i].def;
	return M;
}

void model_inst_prepare(struct model_inst *mi, const struct model *m,
			double speed_kmh, double vehicle_mass_kg,
			const double *params, const unsigned char *params_set,
			const double *design, const void *data)
{
	double M = model_own_mass(m);
	double B = vehicle_mass_kg > 0 ? cbrt(vehicle_mass_kg / M) : 1;

	memset(mi, 0, offsetof(struct model_inst, priv));
	mi->m = m;
	mi->v0 = speed_kmh / 3.6;
	mi->scale_b = B;
	mi->data = data;
	for (int i = 0; i < m->n_params; i++) {
		if (params_set && params_set[i])
			mi->p[i] = params[i];
		else
			mi->p[i] = m->params[i].def * pow(B, m->params[i].bexp);
	}
	for (int i = 0; i < m->n_design; i++)
		mi->d[i] = design ? design[i] : m->design[i].def;
	model_inst_set_structure(mi, 0, 0);
}

void model_inst_set_structure(struct model_inst *mi, int plastic, double k_u)
{
	mi->structure_plastic = plastic != 0;
	mi->structure_unload_k = k_u > 0 ? k_u
				: STRUCTURE_UNLOAD_K_DEFAULT * mi->scale_b;
}
