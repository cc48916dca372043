/*
 * rng.h - a counter-based random number generator for the optimisers.
 *
 * A stream is named by (seed, a, b): e.g. (seed, generation, purpose).
 * Draw k of a stream is a pure function of (seed, a, b, k) -- SplitMix64's
 * finaliser over a Weyl sequence -- so a resumed run that re-creates the
 * stream of its generation draws the same numbers, and nothing depends on
 * which thread ran first: all draws happen on the driving thread.
 */
#ifndef CRASHPULSE_RNG_H
#define CRASHPULSE_RNG_H

#include <stdint.h>

struct rng {
	uint64_t key;
	uint64_t ctr;
};

void rng_init(struct rng *r, uint64_t seed, uint64_t a, uint64_t b);
uint64_t rng_u64(struct rng *r);
/* Uniform in [0, 1) with 53 random bits. */
double rng_uniform(struct rng *r);
/* Uniform integer in [0, n), n > 0. */
int rng_int(struct rng *r, int n);
/* perm[0..n-1] a uniform random permutation of 0..n-1 (Fisher-Yates,
 * drawing from the last place down). */
void rng_permutation(struct rng *r, int *perm, int n);
/* Standard normal (Box-Muller, two draws per call). */
double rng_normal(struct rng *r);

#endif
