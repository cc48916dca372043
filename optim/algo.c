/*
 * This file contains the optimiser table (algo.h), its look-ups and the
 * cost models.  What the drivers share (points, checkpoint states, a
 * result as checkpoint bytes) is in driver.c, so the table depends on the
 * drivers and the drivers on driver.c, never back.
 */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "algo.h"

/* The drivers, one per algorithm file. */
int sqp_drive(const struct algo_host *h, struct algo_result *out);
int ga_drive(const struct algo_host *h, struct algo_result *out);
int hybrid_drive(const struct algo_host *h, struct algo_result *out);
void hybrid_weighted_scales(struct optim_problem *p, struct algo_result *out);
int nsga2_drive(const struct algo_host *h, struct algo_result *out);
int de_drive(const struct algo_host *h, struct algo_result *out);

static long cost_hybrid(const struct algo_opts *o, int n_var)
{
	/* the GA, its polishes, the coordinate scan and its polish, and the
	 * centre point of a weighted scale */
	return algo_cost_population(o, n_var) +
	       (HYBRID_POLISH + HYBRID_SCAN_ROUNDS * HYBRID_SCAN_POLISH) *
	       (long)o->max_iter * (2 * n_var + 1) +
	       (long)HYBRID_SCAN_ROUNDS * HYBRID_SCAN * n_var + 1;
}

static long cost_sqp(const struct algo_opts *o, int n_var)
{
	return (long)o->starts * algo_cost_local(o, n_var);
}

/* The order is the order of the names in messages. */
const struct algo algo_table[] = {
	{"sqp", 1, 1, ALGO_STARTS | ALGO_LOCAL, 50, 100, cost_sqp, NULL,
	 sqp_drive},
	{"ga", 1, 1, ALGO_POPULATION | ALGO_STALL, 50, 100,
	 algo_cost_population, NULL, ga_drive},
	{"hybrid", 1, 1, ALGO_POPULATION | ALGO_STALL | ALGO_LOCAL | ALGO_DEFAULT,
	 50, 100, cost_hybrid, NULL, hybrid_drive},
	{"weighted", 1, OPTIM_MAX_OBJ,
	 ALGO_POPULATION | ALGO_STALL | ALGO_LOCAL | ALGO_WEIGHTS, 50, 100,
	 cost_hybrid, hybrid_weighted_scales, hybrid_drive},
	{"de", 1, 1, ALGO_POPULATION | ALGO_STALL, 50, 100,
	 algo_cost_population, NULL, de_drive},
	{"nsga2", 2, OPTIM_MAX_OBJ, ALGO_POPULATION | ALGO_FRONT | ALGO_DEFAULT,
	 100, 100, algo_cost_population, NULL, nsga2_drive},
};
const int algo_count = sizeof(algo_table) / sizeof(algo_table[0]);

const struct algo *algo_find(const char *name)
{
	for (int i = 0; i < algo_count; i++)
		if (strcmp(algo_table[i].name, name) == 0)
			return &algo_table[i];
	return NULL;
}

static int takes(const struct algo *a, int n_obj)
{
	return n_obj < 0 || (n_obj >= a->min_obj && n_obj <= a->max_obj);
}

const struct algo *algo_default(int n_obj)
{
	for (int i = 0; i < algo_count; i++)
		if ((algo_table[i].flags & ALGO_DEFAULT) && takes(&algo_table[i], n_obj))
			return &algo_table[i];
	return NULL;
}

void algo_names(char *out, size_t n, const char *sep, unsigned flags, int n_obj)
{
	size_t len = 0;

	out[0] = 0;
	for (int i = 0; i < algo_count && len < n; i++) {
		const struct algo *a = &algo_table[i];
		if ((a->flags & flags) != flags || !takes(a, n_obj))
			continue;
		len += snprintf(out + len, n - len, "%s%s", len ? sep : "", a->name);
	}
}

long algo_cost_population(const struct algo_opts *o, int n_var)
{
	(void)n_var;
	return (long)o->pop * (o->gens + 1);
}

long algo_cost_local(const struct algo_opts *o, int n_var)
{
	return (long)o->max_iter * (2 * n_var + 1);
}
