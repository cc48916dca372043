/*
 * daemon.h - the handles crashpulsed hands the JSON edge before it
 * serves, for the code whose signature carries no context (a route's
 * api_handler): the simulation pool.  (A job's study gets the store in
 * its study_ctx.)  The CLI sets none.  Like api_access, written once before any thread that
 * reads it starts, cleared after the last has stopped.
 */
#ifndef CRASHPULSE_API_DAEMON_H
#define CRASHPULSE_API_DAEMON_H

#include "../study/simpool.h"

struct api_daemon {
	/* The pool the simulation routes (api/simulations.c, ops.c's
	 * /metrics, the result points of jobs_api.c) run on; NULL: 503. */
	struct simpool *pool;
};
extern struct api_daemon api_daemon;

#endif
