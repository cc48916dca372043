/*
 * daemon.h - the handles crashpulsed's main hands its routes and job
 * workers before it serves, for the code whose signature carries no
 * context (a route's api_handler): the simulation pool and how to find a
 * job kind.  (A job's study gets the store in its study_ctx.)  Like
 * api_access, written once before any thread that reads it starts,
 * cleared after the last has stopped.
 */
#ifndef CRASHPULSE_SERVER_DAEMON_H
#define CRASHPULSE_SERVER_DAEMON_H

#include "../study/simpool.h"
#include "../api/job.h"

struct api_daemon {
	/* The pool the simulation routes (api/simulations.c, ops.c's
	 * /metrics, the result points of jobs_api.c) run on; NULL: 503. */
	struct simpool *pool;
	/* The job kinds the routes and workers know: job_kind_find when
	 * NULL; --test-jobs adds its own (server/testkind.c). */
	const struct job_kind *(*kind_find)(const char *kind);
};
extern struct api_daemon api_daemon;

/* A job kind by name through api_daemon.kind_find; NULL: none. */
const struct job_kind *daemon_kind_find(const char *kind);

#endif
