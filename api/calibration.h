/*
 * calibration.h - fit model parameters to published responses by weighted
 * least squares (`crashpulse calibrate`, job kind "calibration"), and the
 * response quantities a calibration or a sensitivity study can read off a
 * run.
 *
 * Problem: a scenario (the base: model, params, vehicle, ...) plus
 *   "variables": {"F2_f2": [lo, hi] | {"min": lo, "max": hi, "start": x}, ...}
 *       any field scenario_set takes (a parameter such as a curve ordinate
 *       or breakpoint, a member's scale factor, a design factor);
 *   "cases": [{"speed_kmh": 56, "set": {"NAME": value, ...},
 *              "targets": [{"quantity": "peak_vehicle_decel_g",
 *                           "value": 29.39, "weight": 1, "scale": 29.39,
 *                           "tolerance": 0.05}, ...]}, ...]
 *       residual = weight (model - value) / scale (scale defaults to |value|,
 *       or 1 for a zero value); "tolerance" (relative to scale) only marks
 *       the reported residual as within or not;
 *       a target pulse: {"quantity": "pulse", "csv": "t_s,decel_g\n...",
 *       "weight", "scale" (g, default 1)}: one residual, weight x the RMS
 *       difference of the body deceleration at the CSV times / scale;
 *   "algorithm": "bobyqa" (default) | "neldermead" | "sbplx" (local) |
 *       "crs2" (NLopt's CRS2-LM, global, seeded: reproducible),
 *   "max_evaluations" (default 2000) for the main run, "xtol_rel"
 *       (default 1e-6), "restarts" (default 0): a local method runs that
 *       many more times from the best point with a fresh trust region;
 *       after crs2, 1 + restarts BOBYQA runs of "polish_evaluations" each
 *       (default 0; after a local method one last BOBYQA run).
 * Result: the fitted variables, the objective (sum of squared residuals),
 * every residual of every case, evaluations, wall time, and for the kamal
 * models the fitted vehicle file ("vehicle", member scale factors folded
 * into the curves).
 */
#ifndef CRASHPULSE_CALIBRATION_H
#define CRASHPULSE_CALIBRATION_H

#include <jansson.h>
#include "../common/err.h"
#include "scenario.h"
#include "job.h"

/* Response quantities of one run, by name:
 *   every metric_get name, and peak_vehicle_decel_t_s,
 *   peak_occupant_decel_t_s, max_deformation_t_s,
 *   max_occupant_excursion_t_s;
 *   peak_decel_g.MASS, peak_decel_t_s.MASS (MASS a mass name of the
 *   model, e.g. engine, cross_member);
 *   peak_force_N.ELEM, peak_force_t_s.ELEM, energy_absorbed_pct.ELEM,
 *   energy_recovered_pct.ELEM, energy_end_pct.ELEM (ELEM an element name,
 *   e.g. F2, restraint; % of the initial kinetic energy);
 *   slack_t_s, slack_relv_kmh (restraint slack taken up: time and
 *   occupant-to-body speed then; 0 if never).
 * 0 ok, -1 unknown name (or unknown mass/element). */
int calib_quantity(const struct sim *r, const char *name, double *out);
/* 1 if calib_quantity knows the name for model m. */
int calib_quantity_known(const struct model *m, const char *name);

json_t *calibration_validate(json_t *body, struct err *e);
long calibration_cost(json_t *canonical);
json_t *calibration_run(json_t *canonical, struct job_ctx *c, struct err *e);

extern const struct job_kind job_kind_calibration;

#endif
