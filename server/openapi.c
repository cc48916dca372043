/*
 * This file contains the OpenAPI 3.1 document of the daemon (GET
 * /openapi.json).  The document is written below as JSON with single
 * quotes so that it reads as JSON rather than as a wall of escapes; it
 * is turned into real JSON once, at first request, and the model ids and
 * the metrics are filled in from the registry and the metric table.  tests/api checks it with an OpenAPI
 * validator and checks that every route of routes.c is in it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "api.h"
#include "../api/scenario.h"
#include "../common/strbuf.h"

/* In pieces: ISO C only promises string literals of 4095 bytes. */
static const char *const doc[] = {
"{'openapi': '3.1.0',"
" 'info': {'title': 'crashpulse', 'version': '" CRASHPULSE_VERSION "',"
"  'description': 'Crash pulse simulation of vehicles with add-on energy absorbers: run scenarios (cached by content), list stored results, run optimisations and sweeps as jobs.',"
"  'license': {'name': 'proprietary', 'identifier': 'LicenseRef-proprietary'}},"
" 'servers': [{'url': 'http://127.0.0.1:8080'}],"
" 'tags': [{'name': 'simulations'}, {'name': 'jobs'}, {'name': 'tests'}, {'name': 'models'}, {'name': 'operations'}],"
" 'paths': {"
"  '/api/v1/models': {'get': {'tags': ['models'], 'operationId': 'listModels',"
"    'summary': 'Models with their parameters, design factors, defaults, units and ranges',"
"    'responses': {'200': {'description': 'The model registry', 'headers': {'ETag': {'$ref': '#/components/headers/ETag'}},"
"      'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Models'}}}},"
"     '304': {'description': 'Not modified'}}}},"
"  '/api/v1/simulations': {"
"   'post': {'tags': ['simulations'], 'operationId': 'runSimulation',"
"    'summary': 'Run a scenario, or return the stored result of the same canonical scenario',"
"    'parameters': [{'name': 'source', 'in': 'query', 'description': 'Who asks, stored with a new result (default api; a stored result keeps the source of its first request)', 'schema': {'enum': ['api', 'web', 'cli', 'optimizer']}}],"
"    'requestBody': {'required': true, 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Scenario'}}}},"
"    'responses': {'200': {'description': 'The result (cached true when it was stored before)',"
"      'headers': {'Location': {'$ref': '#/components/headers/Location'}, 'ETag': {'$ref': '#/components/headers/ETag'}},"
"      'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Result'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}, '413': {'$ref': '#/components/responses/Problem'},"
"     '415': {'$ref': '#/components/responses/Problem'}, '429': {'$ref': '#/components/responses/Busy'}}},"
"   'get': {'tags': ['simulations'], 'operationId': 'listSimulations', 'summary': 'Stored results, newest first',"
"    'parameters': [{'name': 'model', 'in': 'query', 'schema': {'$ref': '#/components/schemas/ModelId'}},"
"     {'name': 'speed_kmh', 'in': 'query', 'schema': {'type': 'number', 'minimum': 0, 'maximum': 120}},"
"     {'$ref': '#/components/parameters/limit'}, {'$ref': '#/components/parameters/offset'}],"
"    'responses': {'200': {'description': 'One page and the filtered total',"
"      'content': {'application/json': {'schema': {'$ref': '#/components/schemas/SimulationList'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/simulations/{id}': {'get': {'tags': ['simulations'], 'operationId': 'getSimulation',"
"    'summary': 'One stored result', 'parameters': [{'$ref': '#/components/parameters/id'}, {'$ref': '#/components/parameters/ifNoneMatch'}],"
"    'responses': {'200': {'description': 'The result', 'headers': {'ETag': {'$ref': '#/components/headers/ETag'}},"
"      'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Result'}}}},",
"     '304': {'description': 'Not modified'}, '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/simulations/{id}/pulse.csv': {'get': {'tags': ['simulations'], 'operationId': 'getPulseCsv',"
"    'summary': 'The sampled time histories as CSV; the header names each column with its unit',"
"    'parameters': [{'$ref': '#/components/parameters/id'}, {'$ref': '#/components/parameters/ifNoneMatch'}],"
"    'responses': {'200': {'description': 'CSV', 'content': {'text/csv': {'schema': {'type': 'string'}}}},"
"     '304': {'description': 'Not modified'}, '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/simulations/{id}/report.html': {'get': {'tags': ['simulations'], 'operationId': 'getReportHtml',"
"    'summary': 'The result as one self-contained, printable HTML page: inputs, id and versions, metrics with units, warnings, energy account, pulses as inline SVG; with test, the run rated against that stored test by ISO/TS 18571',"
"    'parameters': [{'$ref': '#/components/parameters/id'}, {'$ref': '#/components/parameters/ifNoneMatch'},"
"     {'name': 'test', 'in': 'query', 'description': 'a stored test id to rate the run against', 'schema': {'type': 'string', 'pattern': '^[0-9a-f]{64}$'}},"
"     {'name': 'channel', 'in': 'query', 'description': 'the test channel (16 characters, ? any one); default its vehicle channel', 'schema': {'type': 'string', 'minLength': 16, 'maxLength': 16}},"
"     {'name': 'cfc', 'in': 'query', 'description': 'SAE J211 class filtering both signals; 0 none', 'schema': {'type': 'integer', 'enum': [0, 60, 180, 600, 1000]}}],"
"    'responses': {'200': {'description': 'HTML', 'content': {'text/html': {'schema': {'type': 'string'}}}},"
"     '304': {'description': 'Not modified'}, '400': {'$ref': '#/components/responses/Problem'},"
"     '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/optimizations': {'post': {'tags': ['jobs'], 'operationId': 'submitOptimization',"
"    'summary': 'Start an optimisation (SPEC 6) as a job', 'requestBody': {'$ref': '#/components/requestBodies/JobProblem'},"
"    'responses': {'$ref': '#/components/x-job-responses'}}},"
"  '/api/v1/sweeps': {'post': {'tags': ['jobs'], 'operationId': 'submitSweep',"
"    'summary': 'Start a sweep: a scenario with a grid of swept fields', 'requestBody': {'$ref': '#/components/requestBodies/JobProblem'},"
"    'responses': {'$ref': '#/components/x-job-responses'}}},"
"  '/api/v1/calibrations': {'post': {'tags': ['jobs'], 'operationId': 'submitCalibration',"
"    'summary': 'Start a calibration against published responses', 'requestBody': {'$ref': '#/components/requestBodies/JobProblem'},"
"    'responses': {'$ref': '#/components/x-job-responses'}}},"
"  '/api/v1/sensitivities': {'post': {'tags': ['jobs'], 'operationId': 'submitSensitivity',"
"    'summary': 'Start a sensitivity study of the design factors', 'requestBody': {'$ref': '#/components/requestBodies/JobProblem'},"
"    'responses': {'$ref': '#/components/x-job-responses'}}},"
"  '/api/v1/robustness': {'post': {'tags': ['jobs'], 'operationId': 'submitRobustness',"
"    'summary': 'Start a robustness study (SPEC 14): scattered inputs sampled; statistics, exceedance probabilities, Sobol indices', 'requestBody': {'$ref': '#/components/requestBodies/JobProblem'},"
"    'responses': {'$ref': '#/components/x-job-responses'}}},",
"  '/api/v1/tests': {"
"   'post': {'tags': ['tests'], 'operationId': 'uploadTest',"
"    'summary': 'Upload a measured crash test (a CSV body, or a tar or zip of an ISO-MME folder); it is analysed (SAE J211 filters, vehicle and head figures) and stored under the SHA-256 of the upload',"
"    'parameters': [{'name': 'name', 'in': 'query', 'schema': {'type': 'string'}},"
"     {'name': 'speed_kmh', 'in': 'query', 'description': 'impact speed when the test does not give it', 'schema': {'type': 'number', 'minimum': 0, 'maximum': 300}},"
"     {'name': 'vehicle', 'in': 'query', 'description': 'vehicle channel selector (? any character)', 'schema': {'type': 'string'}},"
"     {'name': 'head', 'in': 'query', 'description': 'head triaxial set selector', 'schema': {'type': 'string'}}],"
"    'requestBody': {'required': true, 'content': {'text/csv': {'schema': {'type': 'string'}},"
"      'application/x-tar': {'schema': {'type': 'string', 'format': 'binary'}}, 'application/zip': {'schema': {'type': 'string', 'format': 'binary'}}}},"
"    'responses': {'201': {'description': 'Stored', 'headers': {'Location': {'$ref': '#/components/headers/Location'}},"
"      'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Test'}}}},"
"     '200': {'description': 'The same upload was stored before', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Test'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}, '413': {'$ref': '#/components/responses/Problem'}, '415': {'$ref': '#/components/responses/Problem'}}},"
"   'get': {'tags': ['tests'], 'operationId': 'listTests', 'summary': 'Stored tests, newest first',"
"    'parameters': [{'$ref': '#/components/parameters/limit'}, {'$ref': '#/components/parameters/offset'}],"
"    'responses': {'200': {'description': 'One page and the total', 'content': {'application/json': {'schema': {'type': 'object'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}}}},",
"  '/api/v1/tests/{id}': {'get': {'tags': ['tests'], 'operationId': 'getTest',"
"    'summary': 'A stored test: its header, channels and figures', 'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'responses': {'200': {'description': 'The test', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Test'}}}},"
"     '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/tests/{id}/channels/{code}': {'get': {'tags': ['tests'], 'operationId': 'getTestChannelCsv',"
"    'summary': 'One channel as CSV (time_s, value in the channel unit), raw or filtered by a CFC class',"
"    'parameters': [{'$ref': '#/components/parameters/id'},"
"     {'name': 'code', 'in': 'path', 'required': true, 'description': 'the 16-character ISO-MME code and .csv', 'schema': {'type': 'string', 'pattern': '^[0-9A-Z?]{16}[.]csv$'}},"
"     {'name': 'cfc', 'in': 'query', 'schema': {'type': 'integer', 'enum': [0, 60, 180, 600, 1000]}}],"
"    'responses': {'200': {'description': 'CSV', 'content': {'text/csv': {'schema': {'type': 'string'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}, '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/jobs': {'get': {'tags': ['jobs'], 'operationId': 'listJobs', 'summary': 'Jobs, newest first',"
"    'parameters': [{'name': 'status', 'in': 'query', 'schema': {'$ref': '#/components/schemas/JobStatus'}},"
"     {'$ref': '#/components/parameters/limit'}, {'$ref': '#/components/parameters/offset'}],"
"    'responses': {'200': {'description': 'One page', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/JobList'}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/jobs/{id}': {"
"   'get': {'tags': ['jobs'], 'operationId': 'getJob', 'summary': 'Status, progress and result of a job',"
"    'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'responses': {'200': {'description': 'The job', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Job'}}}},"
"     '404': {'$ref': '#/components/responses/Problem'}}},"
"   'delete': {'tags': ['jobs'], 'operationId': 'cancelJob', 'summary': 'Cancel a job',"
"    'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'responses': {'200': {'description': 'Cancelled or already finished', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Job'}}}},",
"     '202': {'description': 'Running: it stops at its next check', 'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Job'}}}},"
"     '404': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/jobs/{id}/result.csv': {'get': {'tags': ['jobs'], 'operationId': 'getJobResultCsv',"
"    'summary': 'The rows of a finished job (a sweep) as CSV, nested fields as dotted columns',"
"    'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'responses': {'200': {'description': 'CSV', 'content': {'text/csv': {'schema': {'type': 'string'}}}},"
"     '404': {'$ref': '#/components/responses/Problem'}, '409': {'$ref': '#/components/responses/Problem'}}}},"
"  '/api/v1/jobs/{id}/result.jsonl': {'get': {'tags': ['jobs'], 'operationId': 'getJobResultJsonl',"
"    'summary': 'The rows of a finished job as JSON Lines', 'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'responses': {'200': {'description': 'One JSON object a line', 'content': {'application/jsonl': {'schema': {'type': 'string'}}}},"
"     '404': {'$ref': '#/components/responses/Problem'}, '409': {'$ref': '#/components/responses/Problem'}}}},",
"  '/api/v1/jobs/{id}/points/{k}': {'get': {'tags': ['jobs'], 'operationId': 'getJobPoint',"
"    'summary': 'Re-simulate point k of a finished job and go to its stored simulation (with the pulse)',"
"    'description': 'The points of a result that carry a scenario (the best and the front points of an optimisation) are numbered in result order: per speed in the order of speeds (or the one result), its best, then its front in order; the points of a calibration are its cases (the fitted runs), k the case index. Each such point names its route in href. The point runs through the simulation pool like POST /api/v1/simulations (identical requests in flight simulate once), is stored with source optimizer and pulse true, and the answer is 303 See Other to it; with test (and channel, cfc, as report.html takes them) 303 to its report.html rated against that stored test. A calibration target read off a stored test names that route in its href.',"
"    'parameters': [{'$ref': '#/components/parameters/id'}, {'name': 'k', 'in': 'path', 'required': true, 'schema': {'type': 'integer', 'minimum': 0}},"
"     {'name': 'test', 'in': 'query', 'description': 'a stored test id: go to the point rated against it', 'schema': {'type': 'string', 'pattern': '^[0-9a-f]{64}$'}},"
"     {'name': 'channel', 'in': 'query', 'description': 'the test channel (16 characters, ? any one); default its vehicle channel', 'schema': {'type': 'string', 'minLength': 16, 'maxLength': 16}},"
"     {'name': 'cfc', 'in': 'query', 'description': 'SAE J211 class filtering both signals; 0 none', 'schema': {'type': 'integer', 'enum': [0, 60, 180, 600, 1000]}}],"
"    'responses': {'303': {'description': 'See the stored simulation', 'headers': {'Location': {'$ref': '#/components/headers/Location'}},"
"      'content': {'application/json': {'schema': {'type': 'object', 'properties': {'id': {'type': 'string'}, 'href': {'type': 'string'}}}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}, '404': {'$ref': '#/components/responses/Problem'}, '409': {'$ref': '#/components/responses/Problem'},"
"     '429': {'$ref': '#/components/responses/Busy'}}}},"
"  '/api/v1/jobs/{id}/predict': {'post': {'tags': ['jobs'], 'operationId': 'predictJobSurface',"
"    'summary': 'A finished surrogate study: its kriging or RBF surface of one metric at given points',"
"    'description': 'The surface is rebuilt from the result (design, responses, region, hyperparameters held), so the answer is the study surface. Every point names each variable once, inside the fit region (fit.M.prediction.region); at most the predict-points budget (20000) a request.',"
"    'parameters': [{'$ref': '#/components/parameters/id'}],"
"    'requestBody': {'required': true, 'content': {'application/json': {'schema': {'type': 'object', 'required': ['metric', 'points'], 'additionalProperties': false,"
"      'properties': {'metric': {'type': 'string'}, 'iteration': {'type': 'integer', 'minimum': 1, 'description': 'sequential studies: the iteration (default the answer)'},"
"       'points': {'type': 'array', 'minItems': 1, 'items': {'type': 'object', 'additionalProperties': {'type': 'number'}}}}}}}},"
"    'responses': {'200': {'description': 'The predictions, in the order of the points', 'content': {'application/json': {'schema': {'type': 'object',"
"      'properties': {'metric': {'type': 'string'}, 'surface': {'enum': ['kriging', 'rbf']}, 'iteration': {'type': 'integer'}, 'points': {'type': 'integer'},"
"       'mean': {'type': 'array', 'items': {'type': ['number', 'null']}}, 'sd': {'type': 'array', 'items': {'type': ['number', 'null']}, 'description': 'kriging only'}}}}}},"
"     '400': {'$ref': '#/components/responses/Problem'}, '404': {'$ref': '#/components/responses/Problem'}, '409': {'$ref': '#/components/responses/Problem'},"
"     '413': {'$ref': '#/components/responses/Problem'}, '415': {'$ref': '#/components/responses/Problem'}, '422': {'$ref': '#/components/responses/Problem'}}}},",
"  '/healthz': {'get': {'tags': ['operations'], 'operationId': 'health', 'summary': 'The daemon and its database answer',"
"    'responses': {'200': {'description': 'Healthy', 'content': {'application/json': {'schema': {'type': 'object',"
"      'properties': {'status': {'const': 'ok'}, 'database': {'type': 'string'}, 'version': {'type': 'string'}}}}}},"
"     '503': {'$ref': '#/components/responses/Problem'}}}},"
"  '/metrics': {'get': {'tags': ['operations'], 'operationId': 'metrics',"
"    'summary': 'Prometheus text: requests by route and status, latency histogram, simulations computed, cache hits, queue depth, jobs by status',"
"    'responses': {'200': {'description': 'Prometheus text format 0.0.4', 'content': {'text/plain': {'schema': {'type': 'string'}}}}}}},"
"  '/openapi.json': {'get': {'tags': ['operations'], 'operationId': 'openapi', 'summary': 'This document',"
"    'responses': {'200': {'description': 'OpenAPI 3.1', 'content': {'application/json': {'schema': {'type': 'object'}}}}}}},"
"  '/': {'get': {'tags': ['operations'], 'operationId': 'webApp', 'summary': 'The web front end (static files of web/)',"
"    'responses': {'200': {'description': 'index.html', 'content': {'text/html': {'schema': {'type': 'string'}}}}}}}"
" },"
" 'components': {"
"  'headers': {"
"   'ETag': {'description': 'Entity tag; send it back in If-None-Match for a 304', 'schema': {'type': 'string'}},"
"   'Location': {'description': 'Where the resource lives', 'schema': {'type': 'string'}},"
"   'RetryAfter': {'description': 'Seconds to wait before retrying', 'schema': {'type': 'integer'}}},"
"  'parameters': {"
"   'id': {'name': 'id', 'in': 'path', 'required': true, 'description': 'Hex SHA-256 content id',"
"    'schema': {'type': 'string', 'pattern': '^[0-9a-f]{64}$'}},",
"   'limit': {'name': 'limit', 'in': 'query', 'schema': {'type': 'integer', 'minimum': 1, 'maximum': 1000, 'default': 50}},"
"   'offset': {'name': 'offset', 'in': 'query', 'schema': {'type': 'integer', 'minimum': 0, 'default': 0}},"
"   'ifNoneMatch': {'name': 'If-None-Match', 'in': 'header', 'schema': {'type': 'string'}}},"
"  'requestBodies': {'JobProblem': {'required': true, 'description': 'The problem of the job kind; its canonical form names the job',"
"   'content': {'application/json': {'schema': {'$ref': '#/components/schemas/JobProblem'}}}}},"
"  'responses': {"
"   'Problem': {'description': 'RFC 9457 problem details', 'content': {'application/problem+json': {'schema': {'$ref': '#/components/schemas/Problem'}}}},"
"   'Busy': {'description': 'The simulation queue is full', 'headers': {'Retry-After': {'$ref': '#/components/headers/RetryAfter'}},"
"    'content': {'application/problem+json': {'schema': {'$ref': '#/components/schemas/Problem'}}}},"
"   'JobAccepted': {'description': 'Queued or running', 'headers': {'Location': {'$ref': '#/components/headers/Location'}},"
"    'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Job'}}}},"
"   'JobDone': {'description': 'The same problem was solved before: the stored job with its result',"
"    'headers': {'Location': {'$ref': '#/components/headers/Location'}},"
"    'content': {'application/json': {'schema': {'$ref': '#/components/schemas/Job'}}}}},"
"  'schemas': {"
"   'Test': {'type': 'object', 'description': 'A stored measured test and its figures (SPEC 9)',"
"    'required': ['id', 'name', 'format', 'href', 'channels'],"
"    'properties': {'id': {'type': 'string'}, 'name': {'type': 'string'}, 'format': {'enum': ['csv', 'isomme']},"
"     'href': {'type': 'string'}, 'channel_csv': {'type': 'string'}, 'created_at': {'type': 'string'}, 'stored': {'type': 'boolean'},"
"     'test': {'type': 'object'}, 'channels': {'type': 'array', 'items': {'type': 'object'}},"
"     'vehicle': {'type': ['object', 'null']}, 'head': {'type': ['object', 'null']}}},"
"   'ModelId': {'type': 'string', 'enum': []},"
"   'Scenario': {'type': 'object', 'required': ['model', 'speed_kmh'], 'additionalProperties': false,"
"    'properties': {'model': {'$ref': '#/components/schemas/ModelId'},"
"     'speed_kmh': {'type': 'number', 'minimum': 0, 'maximum': 120},"
"     'vehicle_mass_kg': {'type': 'number', 'exclusiveMinimum': 0},"
"     'scale_with_mass': {'type': 'boolean'},"
"     'design': {'type': 'object', 'additionalProperties': {'type': 'number'}, 'description': 'Design factors of the model (lambda1, mu1, ...)'},"
"     'params': {'type': 'object', 'additionalProperties': {'type': 'number'}, 'description': 'Parameter overrides, range-checked'},"
"     'end_time_s': {'type': 'number', 'exclusiveMinimum': 0, 'maximum': 2},"
"     'solver': {'type': 'object', 'additionalProperties': false, 'properties': {'integrator': {'enum': ['dopri5', 'cvode'], 'description': 'dopri5 (default, Dormand-Prince 5(4)) or cvode (the CVODE reference)'}}},"
"     'sample_rate_hz': {'type': 'number', 'minimum': 100, 'maximum': 100000},"
"     'pulse': {'type': 'boolean', 'description': 'Include the sampled pulse arrays in the result'},"
"     'target': {'type': 'object', 'description': 'A target pulse for delta_err_g',"
"      'properties': {'name': {'type': 'string'}, 'points': {'type': 'array', 'items': {'type': 'array', 'items': {'type': 'number'}, 'minItems': 2, 'maxItems': 2}},"
"       'phases_s': {'type': 'array', 'items': {'type': 'number'}}}},"
"     'vehicle': {'type': 'object', 'description': 'A user vehicle for the kamal models'},"
"     'structure': {'type': 'object', 'additionalProperties': false, 'properties': {'unloading': {'enum': ['elastic', 'plastic']},"
"      'unloading_slope_n_per_m': {'type': 'number', 'minimum': 1000, 'maximum': 1e11}}},"
"     'load_case': {'$ref': '#/components/schemas/LoadCase'}}},",
"   'Face': {'oneOf': [{'enum': ['odb', 'mpdb']}, {'type': 'object', 'additionalProperties': false,"
"     'required': ['force_deflection_n', 'unloading_slope_n_per_m', 'mass_kg'], 'properties': {"
"     'force_deflection_n': {'type': 'array', 'minItems': 1, 'maxItems': 32, 'items': {'type': 'array', 'items': {'type': 'number'}, 'minItems': 2, 'maxItems': 2}},"
"     'unloading_slope_n_per_m': {'type': 'number'}, 'mass_kg': {'type': 'number', 'minimum': 0.1, 'maximum': 10000}}}]},"
"   'LoadCase': {'type': 'object', 'required': ['type'], 'additionalProperties': false, 'description': 'The collision partner (SPEC 12; a 1-D reading, no yaw)',"
"    'properties': {'type': {'enum': ['rigid_barrier', 'moving_barrier', 'deformable_barrier', 'vehicle']},"
"     'mass_kg': {'type': 'number', 'exclusiveMinimum': 0, 'maximum': 1e8}, 'speed_kmh': {'type': 'number', 'minimum': 0, 'maximum': 120},"
"     'face': {'$ref': '#/components/schemas/Face'}, 'overlap': {'type': 'number', 'exclusiveMinimum': 0, 'maximum': 1},"
"     'partner': {'type': 'object', 'required': ['model'], 'additionalProperties': false, 'properties': {'model': {'$ref': '#/components/schemas/ModelId'},"
"      'vehicle_mass_kg': {'type': 'number'}, 'design': {'type': 'object'}, 'params': {'type': 'object'}, 'structure': {'type': 'object'},"
"      'vehicle': {'type': 'object', 'description': 'The own vehicle file of a kamal partner (docs/kamal.md; members may declare lateral_share in [0, 1])'}}}}},"
"   'Metrics': {'type': 'object', 'description': 'SPEC 4 metrics', 'properties': {}, 'additionalProperties': true},",
"   'Result': {'type': 'object', 'required': ['id', 'scenario', 'metrics', 'version'], 'properties': {"
"     'cached': {'type': 'boolean', 'description': 'Present on POST: true when served from the store'},"
"     'id': {'type': 'string', 'pattern': '^[0-9a-f]{64}$'}, 'scenario': {'type': 'object', 'description': 'The canonical scenario'},"
"     'metrics': {'$ref': '#/components/schemas/Metrics'},"
"     'pulse': {'type': 'object', 'additionalProperties': {'type': 'array', 'items': {'type': 'number'}}},"
"     'solver': {'type': 'object'}, 'version': {'type': 'string'},"
"     'partner': {'type': 'object', 'description': 'SPEC 12: the partner type, and for a vehicle its model and metrics'},"
"     'collision': {'type': 'object', 'description': 'SPEC 12: closing_speed_kmh, delta_v_kmh, final_velocity_kmh, energy_absorbed_j, ees_kmh (each {vehicle, partner}), restitution, overlap'}}},"
"   'SimulationSummary': {'type': 'object', 'properties': {'id': {'type': 'string'}, 'model': {'type': 'string'},"
"     'speed_kmh': {'type': 'number'}, 'created_at': {'type': 'string', 'format': 'date-time'},"
"     'model_version': {'type': 'string'}, 'href': {'type': 'string'}, 'metrics': {'$ref': '#/components/schemas/Metrics'},"
"     'source': {'type': ['string', 'null'], 'description': 'Who stored it first: api, web, cli, optimizer (a result point re-simulated through its job); null when stored before sources were recorded'},"
"     'vehicle_mass_kg': {'type': 'number'}, 'scale_with_mass': {'type': 'boolean'},"
"     'overrides': {'type': 'object', 'additionalProperties': {'type': 'number'}, 'description': 'params.NAME and design.NAME values that differ from the model defaults at this mass'}}},"
"   'SimulationList': {'type': 'object', 'required': ['items', 'total', 'limit', 'offset'], 'properties': {"
"     'items': {'type': 'array', 'items': {'$ref': '#/components/schemas/SimulationSummary'}},"
"     'total': {'type': 'integer'}, 'limit': {'type': 'integer'}, 'offset': {'type': 'integer'}}},"
"   'Models': {'type': 'object', 'properties': {'models': {'type': 'array', 'items': {'type': 'object',"
"     'properties': {'id': {'$ref': '#/components/schemas/ModelId'}}}},"
"     'metrics': {'type': 'array', 'items': {'$ref': '#/components/schemas/MetricInfo'}}}},"
"   'MetricInfo': {'type': 'object', 'description': 'A scalar metric of a result (the table of models/metrics.c)',"
"     'required': ['name', 'unit', 'label', 'doc', 'objective'], 'properties': {"
"     'name': {'type': 'string'}, 'unit': {'type': 'string', 'description': '1 for a plain number or ratio'},"
"     'label': {'type': 'string'}, 'doc': {'type': 'string'},"
"     'objective': {'type': 'boolean', 'description': 'An optimisation may minimise, maximise or constrain it'}}},",
"   'JobProblem': {'type': 'object', 'description': 'A scenario plus the fields of the job kind (SPEC 6). Optimisations, surrogate studies and calibrations take require_valid (boolean, default true): a run that is not valid is then an infeasible design or a rejected calibration point', 'additionalProperties': true,"
"    'properties': {'require_valid': {'type': 'boolean', 'default': true},"
"     'metrics': {'type': 'array', 'items': {'type': 'string'}, 'minItems': 1, 'description': 'Sweeps and optimisations: the metrics each row or point reports (names of the metric table, each once; an optimisation adds its objectives and constraints); the runs compute only what these need. Default: every metric'}}},"
"   'JobStatus': {'type': 'string', 'enum': ['queued', 'running', 'done', 'failed', 'cancelled']},"
"   'JobProgress': {'type': ['object', 'null'], 'properties': {'done': {'type': 'integer'}, 'planned': {'type': 'integer'},"
"     'generation': {'type': 'integer'}, 'elapsed_s': {'type': 'number'}, 'eta_s': {'type': ['number', 'null']}, 'snapshot': {}}},"
"   'Job': {'type': 'object', 'required': ['id', 'kind', 'status', 'href'], 'properties': {"
"     'id': {'type': 'string', 'pattern': '^[0-9a-f]{64}$'}, 'kind': {'type': 'string'},"
"     'status': {'$ref': '#/components/schemas/JobStatus'}, 'href': {'type': 'string'},"
"     'cancel_requested': {'type': 'boolean'}, 'progress': {'$ref': '#/components/schemas/JobProgress'},"
"     'created_at': {'type': ['string', 'null'], 'format': 'date-time'}, 'started_at': {'type': ['string', 'null'], 'format': 'date-time'},"
"     'finished_at': {'type': ['string', 'null'], 'format': 'date-time'}, 'updated_at': {'type': ['string', 'null'], 'format': 'date-time'},"
"     'problem': {'type': 'object'}, 'result': {}, 'error': {'$ref': '#/components/schemas/Problem'}}},",
"   'JobList': {'type': 'object', 'required': ['items', 'total', 'limit', 'offset'], 'properties': {"
"     'items': {'type': 'array', 'items': {'$ref': '#/components/schemas/Job'}},"
"     'total': {'type': 'integer'}, 'limit': {'type': 'integer'}, 'offset': {'type': 'integer'}}},"
"   'Problem': {'type': 'object', 'required': ['title', 'status'], 'properties': {"
"     'type': {'type': 'string'}, 'title': {'type': 'string'}, 'status': {'type': 'integer'},"
"     'detail': {'type': 'string'}, 'field': {'type': 'string', 'description': 'The offending field, e.g. design.mu1'}}}}}}",
NULL,
};

/* The job POST routes share one set of responses. */
static json_t *job_responses(void)
{
	return json_pack("{s:{s:s}, s:{s:s}, s:{s:s}, s:{s:s}, s:{s:s}, s:{s:s}}",
			 "200", "$ref", "#/components/responses/JobDone",
			 "202", "$ref", "#/components/responses/JobAccepted",
			 "400", "$ref", "#/components/responses/Problem",
			 "413", "$ref", "#/components/responses/Problem",
			 "415", "$ref", "#/components/responses/Problem",
			 "501", "$ref", "#/components/responses/Problem");
}

/* What a metric's one-line doc cannot say, added to its description. */
static const struct {
	const char *name, *more;
} metric_more[] = {
	{"max_deformation_m", "; models with a bumper (ed, eidv, evis, kamal_eidv): "
	 "x_vehicle - x_bumper, the extended element stroke excluded; the others: "
	 "x_vehicle (GET /api/v1/models, metric_notes)"},
	{"addon_energy_ratio_total", "; addon_energy_ratio stops at the time of peak "
	 "deformation (SPEC 4), this one at end_time_s"},
};

/* The scalar metrics of a result, from the one metric table. */
static void metric_properties(json_t *props)
{
	for (const struct metric_def *d = metric_table; d->name; d++) {
		char desc[600];
		const char *more = "";
		for (size_t i = 0; i < sizeof metric_more / sizeof metric_more[0]; i++)
			if (!strcmp(metric_more[i].name, d->name))
				more = metric_more[i].more;
		snprintf(desc, sizeof desc, "%s%s (%s)", d->doc, more, d->unit);
		json_object_set_new(props, d->name, json_pack("{s:s, s:s}", "type",
							      "number", "description", desc));
	}
}

/* The Scenario schema's fields say what `crashpulse models` says. */
static void scenario_descriptions(json_t *props)
{
	for (const struct scenario_field_doc *d = scenario_field_docs; d->name; d++) {
		json_t *p = json_object_get(props, d->name);
		char desc[600];
		snprintf(desc, sizeof desc, "%s%s%s%s", d->doc, d->unit[0] ? " (" : "",
			 d->unit, d->unit[0] ? ")" : "");
		if (p)
			json_object_set_new(p, "description", json_string(desc));
	}
}

json_t *openapi_doc(void)
{
	struct strbuf sb = STRBUF_INIT;
	json_error_t je;
	const char *path;
	json_t *item, *op;

	for (int i = 0; doc[i]; i++)
		strbuf_addstr(&sb, doc[i]);
	for (char *p = sb.buf; *p; p++)
		if (*p == '\'')
			*p = '"';
	json_t *j = json_loads(sb.buf, 0, &je);
	strbuf_release(&sb);
	if (!j)
		return json_pack("{s:s, s:s}", "error", "openapi document", "detail", je.text);
	json_t *ids = json_object_get(json_object_get(json_object_get(json_object_get(
		j, "components"), "schemas"), "ModelId"), "enum");
	for (int i = 0; model_table[i]; i++)
		json_array_append_new(ids, json_string(model_table[i]->id));
	metric_properties(json_object_get(json_object_get(json_object_get(
		json_object_get(j, "components"), "schemas"), "Metrics"), "properties"));
	scenario_descriptions(json_object_get(json_object_get(json_object_get(
		json_object_get(j, "components"), "schemas"), "Scenario"), "properties"));
	json_object_foreach(json_object_get(j, "paths"), path, item) {
		op = json_object_get(item, "post");
		json_t *r = op ? json_object_get(op, "responses") : NULL;
		if (r && json_object_get(r, "$ref"))
			json_object_set_new(op, "responses", job_responses());
	}
	json_object_del(json_object_get(j, "components"), "x-job-responses");
	return j;
}
