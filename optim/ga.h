/*
 * ga.h - a real-coded genetic algorithm for one objective.
 *
 * Each generation keeps `elite` best individuals, makes a fraction
 * `crossover_fraction` of the rest by blend crossover (BLX-0.25) of two
 * tournament winners and the remainder by Gaussian mutation of one, with
 * a spread that shrinks linearly to zero over the run; children are kept
 * inside the bounds (reflected, then clipped).  Constraints are handled
 * feasibility-first (Deb 2000): feasible beats infeasible, the smaller
 * violation beats the larger, then the objective decides.  The run stops
 * after `generations`, or when the best has improved by less than
 * tolerance * max(1, |best|) for `stall_generations` generations.
 * Stepped a generation at a time, drawn from the stream (seed, stream, g).
 */
#ifndef CRASHPULSE_GA_H
#define CRASHPULSE_GA_H

#include <stdint.h>
#include "algo.h"
#include "problem.h"

struct ga_opts {
	int pop;                   /* >= 4 */
	int generations;
	int stall_generations;
	double tolerance;
	double crossover_fraction; /* 0.8 */
	int elite;                 /* < 0: 5 % of pop, at least 1 */
	int tournament;            /* tournament size (2) */
	double mutation_scale;     /* spread at generation 0, fraction of the range */
	uint64_t seed, stream;
	const double *x0;          /* NULL, or individual 0 of generation 0 */
};

void ga_opts_default(struct ga_opts *o);

enum { GA_RUNNING, GA_GENERATIONS, GA_STALL, GA_STOPPED };

struct ga {
	struct ga_opts o;
	struct optim_eval *ev;
	int n, nv;
	int gen;
	double *x, *f, *cv;
	int stall;
	double ref_f, ref_cv;      /* the best when stall was last reset */
	int state;                 /* GA_* */
	struct algo_archive *arch; /* NULL, or offered every evaluated child */
};

void ga_init(struct ga *s, struct optim_eval *ev, const struct ga_opts *o);
void ga_release(struct ga *s);
void ga_start(struct ga *s);
void ga_restore(struct ga *s, int gen, const double *x, int stall,
		double ref_f, double ref_cv);
void ga_step(struct ga *s);
int ga_done(const struct ga *s);
/* Index of the best individual (feasibility first). */
int ga_best(const struct ga *s);
const char *ga_state_name(int state);

/* Options from a run's sizes (population, generations, stall, tolerance,
 * crossover fraction, seed, stream). */
void ga_opts_from(const struct algo_opts *a, struct ga_opts *o);
/* The GA as a driver phase: checkpoints every generation (phase "ga"),
 * resumes from one, reports the best; the best point in x, f, cv and
 * out->generations / out->stop.  0, or -1 when the evaluator stopped. */
int ga_phase(const struct algo_host *h, double *x, double *f, double *cv,
	     struct algo_result *out);
/* The same keeping a niche archive (algo.h) of the run, checkpointed with
 * the population. */
int ga_phase_archive(const struct algo_host *h, double *x, double *f,
		     double *cv, struct algo_result *out,
		     struct algo_archive *arch);

#endif
