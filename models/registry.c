/*
 * This file contains the model table (one line per model) and its
 * look-ups.  The helpers every model file calls (model_why,
 * model_own_mass, the instance preparation) are in model.c, so the
 * table depends on the models and the models on model.c, never back.
 */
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
