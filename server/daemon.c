/*
 * This file contains the daemon's handles for the JSON edge (daemon.h).
 */
#include "daemon.h"

struct api_daemon api_daemon;
