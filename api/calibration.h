/*
 * calibration.h - fit model parameters to published responses by weighted
 * least squares (`crashpulse calibrate`, job kind "calibration"): the
 * JSON side; the fit is study/calibrate.h's, the quantities
 * study/quantity.h's.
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
 * every residual of every case, each case's fitted run ("metrics",
 * "valid", and "scenario": the canonical scenario `crashpulse run` takes
 * to run it again, a kamal vehicle with the fitted rows), evaluations,
 * wall time, and for the kamal models the fitted vehicle file
 * ("vehicle", member scale factors folded into the curves).
 */
#ifndef CRASHPULSE_CALIBRATION_H
#define CRASHPULSE_CALIBRATION_H

#include <jansson.h>
#include "../common/err.h"
#include "scenario.h"
#include "job.h"
#include "../study/quantity.h"

/* The response quantities live in study/quantity.h; calib_quantity is
 * their old name, kept for tests/test_kamal_calibration.c. */
static inline int calib_quantity(const struct sim *r, const char *name,
				 double *out)
{
	return quantity_get(r, name, out);
}

/* The codec's parts (api/job.h): the problem validated into its
 * canonical form (NULL with e set: 400 a field wrong on its own, 422
 * bounds that do not work together) and its planned evaluations; the
 * kind decodes it into a struct cal_problem that study/calibrate.h's
 * cal_study_run fits (NULL with e set: ERR_CANCELLED, 422 the model
 * rejects the start or the fit). */
json_t *calibration_validate(json_t *body, struct err *e);
long calibration_cost(json_t *canonical);

extern const struct job_kind job_kind_calibration;

#endif
