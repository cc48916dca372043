/*
 * kamal_data.h - the JSON codec of the kamal vehicle file (models/data/
 * kamal.json): parse a user's vehicle into the values the kamal models
 * take as mi->data, write a vehicle file back from parameter values (for
 * the calibration), the embedded default file, the energy account as
 * JSON.  Reached through its hooks (model_data.h, format "kamal_vehicle").
 * The layout -- keys, members, the parameter row of each field, so its
 * unit and range -- is the table of models/kamal_vehicle.h; this file
 * only walks it:
 *   { "masses_kg": {"body": .., "engine": .., "cross_member": ..},
 *     "dynamic_load_factor_pct_per_kmh": 0.621,
 *     "members": { "F1": { "clearance_m": 0, "unloading_slope_n_per_m": ..,
 *                          "scale": 1 (optional),
 *                          "load_curve": {"deflection_m": [..],
 *                                         "force_n": [..]},
 *                          "rearward_curve": {..} (F7 and F8 only),
 *                          "lateral_share": 1 (optional, in [0, 1]: the
 *                                 share its offset engages, kamal_vehicle.h),
 *                          "name", "between" (optional, informative) },
 *                  ... F8 },
 *     "about", "calibration" (optional, free-form) }
 */
#ifndef CRASHPULSE_KAMAL_DATA_H
#define CRASHPULSE_KAMAL_DATA_H

#include <jansson.h>
#include "../common/err.h"
#include "../models/model.h"
#include "../models/kamal_vehicle.h"
#include "scenario.h"

/* Parse vehicle object v for kamal model m into vals[m->n_params]: the
 * vehicle rows from v, every other row the table default.  Errors name
 * the field ("vehicle.members.F2.load_curve.force_n[3]"), status 400.
 * 0 ok, -1 error. */
int kamal_vehicle_parse(json_t *v, const struct model *m, double *vals,
			struct err *e);

/* The scenario hook: a "vehicle" field on a kamal model.  Fills
 * sc->model_data (a malloc'd double[KAMAL_DATA_DOUBLES]: the values then
 * the lateral shares, m->data_size bytes, the
 * model's mi->data), sc->model_data_free and sc->model_data_json (the
 * canonical vehicle, without "about"/"calibration").  When
 * sc->vehicle_mass_kg is still the model's own mass (the default), it
 * becomes the vehicle's own total mass, so a user's vehicle runs
 * unscaled unless a mass is asked for.  Call after vehicle_mass_kg is
 * parsed.  0 ok, -1 with e set. */
int kamal_vehicle_from_json(json_t *v, struct scenario *sc, struct err *e);

/* A vehicle file from parameter values vals[m->n_params] (full-size
 * values of the vehicle rows), new reference; no lateral shares (the
 * values do not hold them). */
json_t *kamal_vehicle_json(const struct model *m, const double *vals);

/* The canonical vehicle file of a kamal model's data (KAMAL_DATA_DOUBLES
 * doubles: the values, then the lateral shares, each given only when not
 * 1), new reference. */
json_t *kamal_data_json(const struct model *m, const void *data);

/* The default vehicle file compiled into the library (models/data/
 * kamal.json at build time), parsed; new reference, NULL on a broken
 * build. */
json_t *kamal_vehicle_default(void);

#endif
