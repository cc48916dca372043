/*
 * surrogate_predict.h - a finished surrogate study's kriging or RBF
 * surface evaluated at given points (POST /api/v1/jobs/{id}/predict,
 * docs/surrogate.md "Predictions at other points").  Neither surface can
 * be evaluated from a few coefficients, so the surface is rebuilt from
 * what the study's result stores: the design and its responses, the
 * region the surface is coded over (fit.M.prediction.region), and the
 * fitted hyperparameters (kriging: theta, nugget, trend, correlation;
 * rbf: kernel).  With the hyperparameters held the rebuild is
 * deterministic (no likelihood search): the predictions are the study's.
 *
 * Request: {"metric": M, "points": [{VAR: value, ...}, ...],
 *           "iteration": K (sequential studies; default the answer's)}
 * every point naming each variable once, inside the fit's region.
 * Answer: {"metric", "surface", "iteration" (sequential), "points": n,
 *          "mean": [...], "sd": [...] (kriging)} at full precision.
 */
#ifndef CRASHPULSE_API_SURROGATE_PREDICT_H
#define CRASHPULSE_API_SURROGATE_PREDICT_H

#include <jansson.h>
#include "../common/err.h"

/* The answer to body for a finished job's result, or NULL with e: 400
 * for a body that is not the shape above (the field named), 413 for
 * more points than the budget (predict-points), 422 for a metric
 * without a kriging or RBF surface, an iteration out of range or a
 * point outside the region. */
json_t *surrogate_predict(json_t *result, json_t *body, struct err *e);

#endif
