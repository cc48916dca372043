/*
 * This file contains the counter-based generator of rng.h.
 */
#include <math.h>
#include "rng.h"

static uint64_t mix(uint64_t z)
{
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

void rng_init(struct rng *r, uint64_t seed, uint64_t a, uint64_t b)
{
	/* Chain the names through the finaliser so nearby (a, b) pairs give
	 * unrelated keys. */
	r->key = mix(mix(mix(seed + 0x9e3779b97f4a7c15ULL) ^ a) + b);
	r->ctr = 0;
}

uint64_t rng_u64(struct rng *r)
{
	return mix(r->key + 0x9e3779b97f4a7c15ULL * ++r->ctr);
}

double rng_uniform(struct rng *r)
{
	return (double)(rng_u64(r) >> 11) * 0x1.0p-53;
}

int rng_int(struct rng *r, int n)
{
	return (int)(rng_uniform(r) * n);
}

void rng_permutation(struct rng *r, int *perm, int n)
{
	for (int i = 0; i < n; i++)
		perm[i] = i;
	for (int i = n - 1; i > 0; i--) {
		int j = rng_int(r, i + 1), t = perm[i];
		perm[i] = perm[j];
		perm[j] = t;
	}
}

double rng_normal(struct rng *r)
{
	double u1 = 1.0 - rng_uniform(r); /* (0, 1]: log is finite */
	double u2 = rng_uniform(r);
	return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}
