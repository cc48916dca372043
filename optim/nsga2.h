/*
 * nsga2.h - NSGA-II (Deb, Pratap, Agarwal, Meyarivan 2002): fast
 * non-dominated sorting, crowding distance, binary tournament on the
 * crowded comparison, SBX crossover, polynomial mutation and Deb's
 * constraint-domination, on the objectives of an optim_eval.
 *
 * A run is stepped one generation at a time so the caller can report
 * progress and checkpoint the population between generations.  The
 * offspring of generation g are drawn from the stream (seed, stream, g):
 * a run restored at generation g from its population continues exactly
 * as the uninterrupted run would.
 */
#ifndef CRASHPULSE_NSGA2_H
#define CRASHPULSE_NSGA2_H

#include <stdint.h>
#include "problem.h"

struct nsga2_opts {
	int pop;             /* >= 4 */
	int generations;     /* offspring generations after the initial one */
	uint64_t seed, stream;
	double pc;           /* crossover probability per pair (0.9) */
	double eta_c;        /* SBX distribution index (15) */
	double pm;           /* mutation probability per variable (<= 0: 1/n) */
	double eta_m;        /* polynomial mutation index (20) */
};

void nsga2_opts_default(struct nsga2_opts *o);

struct nsga2 {
	struct nsga2_opts o;
	struct optim_eval *ev;
	int n, nv, nf;
	int gen;             /* generations done; 0: initial population */
	double *x, *f, *cv;  /* population rows */
	int *rank;
	double *crowd;
};

void nsga2_init(struct nsga2 *s, struct optim_eval *ev,
		const struct nsga2_opts *o);
void nsga2_release(struct nsga2 *s);
/* Draw and evaluate the initial population (gen 0). */
void nsga2_start(struct nsga2 *s);
/* Resume at generation gen from a population x (n rows; evaluated, so
 * seed the evaluator's cache first to avoid recomputing). */
void nsga2_restore(struct nsga2 *s, int gen, const double *x);
/* One generation: offspring, evaluation, environmental selection. */
void nsga2_step(struct nsga2 *s);
int nsga2_done(const struct nsga2 *s);

#endif
