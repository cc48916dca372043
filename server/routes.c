/*
 * This file contains the route table of the daemon (SPEC 6): one line
 * per method and path; api_dispatch() walks it.  Nothing else lives here.
 */
#include <stddef.h>
#include "api.h"

const struct api_route api_routes[] = {
	{"GET",    "/api/v1/models",                       models_list},
	{"POST",   "/api/v1/simulations",                  sims_post},
	{"GET",    "/api/v1/simulations",                  sims_list},
	{"GET",    "/api/v1/simulations/{id}",             sims_get},
	{"GET",    "/api/v1/simulations/{id}/pulse.csv",   sims_pulse},
	{"GET",    "/api/v1/simulations/{id}/report.html", sims_report},
	{"POST",   "/api/v1/optimizations",                jobs_post_optimization},
	{"POST",   "/api/v1/sweeps",                       jobs_post_sweep},
	{"POST",   "/api/v1/calibrations",                 jobs_post_calibration},
	{"POST",   "/api/v1/sensitivities",                jobs_post_sensitivity},
	{"POST",   "/api/v1/robustness",                   jobs_post_robustness},
	{"POST",   "/api/v1/tests",                        tests_post},
	{"GET",    "/api/v1/tests",                        tests_list},
	{"GET",    "/api/v1/tests/{id}",                   tests_get},
	{"GET",    "/api/v1/tests/{id}/channels/{code}",   tests_channel_csv},
	{"GET",    "/api/v1/jobs",                         jobs_list},
	{"GET",    "/api/v1/jobs/{id}",                    jobs_get},
	{"DELETE", "/api/v1/jobs/{id}",                    jobs_delete},
	{"GET",    "/api/v1/jobs/{id}/result.csv",         jobs_result_csv},
	{"GET",    "/api/v1/jobs/{id}/result.jsonl",       jobs_result_jsonl},
	{"GET",    "/api/v1/jobs/{id}/points/{k}",         jobs_point},
	{"POST",   "/api/v1/jobs/{id}/predict",            jobs_predict},
	{"GET",    "/healthz",                             ops_healthz},
	{"GET",    "/metrics",                             ops_metrics},
	{"GET",    "/openapi.json",                        ops_openapi},
	{NULL, NULL, NULL},
};
