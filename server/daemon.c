/*
 * This file contains the daemon's handles for the JSON edge (daemon.h).
 */
#include "daemon.h"

struct api_daemon api_daemon;

const struct job_kind *daemon_kind_find(const char *kind)
{
	return api_daemon.kind_find ? api_daemon.kind_find(kind) : job_kind_find(kind);
}
