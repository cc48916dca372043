/*
 * simpool_codec.h - the JSON half of the simulation pool
 * (study/simpool.h): the codec that encodes a run's result for the store
 * and its pulse as CSV, and the daemon's pool that the simulation
 * handlers run on (set by crashpulsed before it serves; the handlers'
 * signature, api_handler, carries no context).
 */
#ifndef CRASHPULSE_API_SIMPOOL_CODEC_H
#define CRASHPULSE_API_SIMPOOL_CODEC_H

#include "../study/simpool.h"

/* The result JSON (result_encode) with the scenario and metrics members
 * the store keeps beside it, the pulse CSV (pulse_csv), scenario_copy
 * and scenario_release. */
extern const struct simpool_codec api_simpool_codec;

/* The pool the simulation routes (api/simulations.c, ops.c, the result
 * points of jobs_api.c) run on; NULL (none): they answer 503. */
void sims_set_pool(struct simpool *p);
struct simpool *sims_pool(void);

#endif
