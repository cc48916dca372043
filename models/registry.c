/*
 * This file contains the model table (one line per model) and the
 * preparation of a model instance: defaults, mass scaling (SPEC 7),
 * user overrides and design factors.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "model.h"

extern const struct model model_bl, model_id, model_iv, model_ed,
	model_eidv, model_evis;
extern const struct model model_kamal, model_kamal_iv, model_kamal_eidv;

const struct model *const model_table[] = {
	&model_bl,
	&model_id,
	&model_iv,
	&model_ed,
	&model_eidv,
	&model_evis,
	&model_kamal,
	&model_kamal_iv,
	&model_kamal_eidv,
	NULL,
};

int model_count(void)
{
	int n = 0;
	while (model_table[n])
		n++;
	return n;
}

const struct model *model_find(const char *id)
{
	for (int i = 0; model_table[i]; i++)
		if (strcmp(model_table[i]->id, id) == 0)
			return model_table[i];
	return NULL;
}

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
}
