/*
 * store.h - the daemon's implementation of study/store.h over db/
 * (server/store.c): handed to the simulation pool and to every job's
 * study_ctx, so study/ stores and looks up through it without SQL.
 */
#ifndef CRASHPULSE_SERVER_STORE_H
#define CRASHPULSE_SERVER_STORE_H

#include "../study/store.h"

extern const struct study_store server_store;

#endif
