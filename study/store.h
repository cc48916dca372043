/*
 * store.h - what a study may ask of the store it runs over, as plain
 * callbacks: the daemon implements them over db/ (server/store.c), the
 * CLI hands none (NULL: the study keeps nothing and looks nothing up).
 * This is how study/ stores rows and finds stored tests while knowing no
 * SQL (docs/architecture.md).
 *
 * Every call returns 0 (1 for a lookup that found its row), or -1 with e
 * set; the text it is handed is borrowed for the call.
 */
#ifndef CRASHPULSE_STUDY_STORE_H
#define CRASHPULSE_STUDY_STORE_H

#include <stddef.h>
#include "../common/err.h"

/* One simulation result as the store keeps it (db_sim's columns). */
struct store_sim {
	const char *id;        /* 64 hex digits */
	const char *model;
	double speed_kmh;
	const char *scenario;  /* canonical scenario JSON */
	const char *metrics;   /* metrics JSON */
	const char *result;    /* the whole result JSON */
	size_t result_len;
	const char *source;    /* "api", "optimizer", ...; NULL: none */
	const char *version;   /* the model's version; NULL: "" */
};

/* A stored measured test: the upload as received and its format. */
struct store_test {
	char *name;            /* malloc'd, owned by the struct */
	char *format;          /* "csv" | "isomme", malloc'd */
	char *data;            /* malloc'd */
	size_t data_len;
};
void store_test_release(struct store_test *t);

struct study_store {
	/* --- simulations (the simulation pool) --- */
	/* Store s unless its id is there; *inserted 1 if this call did. */
	int (*sim_put)(void *ud, const struct store_sim *s, int *inserted,
		       struct err *e);
	/* The result text of a stored simulation (malloc'd into *text,
	 * *len), 1 found, 0 not, -1. */
	int (*sim_result)(void *ud, const char *id, char **text, size_t *len,
			  struct err *e);

	/* --- a sweep job's rows (sweep_rows) --- */
	int (*rows_put)(void *ud, const char *job, long first, int n,
			char *const *lines, struct err *e);
	int (*rows_next)(void *ud, const char *job, long *next, struct err *e);
	int (*rows_cut)(void *ud, const char *job, long from, struct err *e);

	/* --- measured tests --- */
	/* The stored test id (64 hex digits) into t, 1 found, 0 not, -1. */
	int (*test_get)(void *ud, const char *id, struct store_test *t,
			struct err *e);

	/* --- jobs --- */
	/* 1 once a cancel of job id was asked for, 0 not, -1. */
	int (*cancel_requested)(void *ud, const char *job, struct err *e);

	void *ud;
};

#endif
