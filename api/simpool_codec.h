/*
 * simpool_codec.h - the JSON half of the simulation pool
 * (study/simpool.h): the codec that encodes a run's result for the store
 * and its pulse as CSV (the pool the routes run on is api_daemon.pool,
 * api/daemon.h).
 */
#ifndef CRASHPULSE_API_SIMPOOL_CODEC_H
#define CRASHPULSE_API_SIMPOOL_CODEC_H

#include "../study/simpool.h"

/* The result JSON (result_encode) with the scenario and metrics members
 * the store keeps beside it, the pulse CSV (pulse_csv), scenario_copy
 * and scenario_release. */
extern const struct simpool_codec api_simpool_codec;

#endif
