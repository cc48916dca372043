/*
 * model_data.h - the JSON side of data a model carries beyond its
 * parameter table.  A model declares the format of its data in its table
 * entry (`struct model.data_format`, e.g. "kamal_vehicle"); this table maps
 * the format to its JSON hooks, so no code outside the format's own file
 * tests a model's name.  The format itself (its fields, the parameter rows
 * they fill, the work on its values) is the model's: models/kamal_vehicle.h
 * for "kamal_vehicle"; its bytes (struct model.data_size) are what a
 * scenario copies.
 */
#ifndef CRASHPULSE_MODEL_DATA_H
#define CRASHPULSE_MODEL_DATA_H

#include <jansson.h>
#include "scenario.h"

struct model_data_hooks {
	const char *format;   /* as in struct model.data_format */
	const char *field;    /* the scenario key that carries it: "vehicle" */
	/* Parse the field's value into sc (model_data, its canonical JSON);
	 * errors name the field, status 400.  0 / -1. */
	int (*from_json)(json_t *v, struct scenario *sc, struct err *e);
	/* Rows at the start of the parameter table that the data holds (a
	 * calibration writes them back as a data document). */
	int (*rows)(const struct model *m);
	/* A data document from full-size values of those rows (new
	 * reference); fold first folds helper rows (scale factors) in. */
	void (*fold)(const struct model *m, double *vals);
	json_t *(*to_json)(const struct model *m, const double *vals);
	/* The canonical JSON of parsed data (m->data_size bytes, as
	 * from_json leaves it in sc->model_data), new reference. */
	json_t *(*data_json)(const struct model *m, const void *data);
	/* Extra metrics of a run, added to its metrics object; may be NULL. */
	void (*metrics)(const struct sim *r, json_t *mx);
};

/* The hooks of m's data format, NULL if m carries no data. */
const struct model_data_hooks *model_data_hooks(const struct model *m);

#endif
