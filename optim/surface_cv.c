/*
 * This file contains the cross-validation of surface.h that kriging.c
 * and rbf.c call: the seeded folds, and the leave-one-out and k-fold
 * residuals of a bordered system from the leading block of its inverse
 * (Dubrule 1983; Rippa 1999).  Apart from surface.c so that no link cycle
 * runs through the surfaces.
 */
#include <math.h>
#include <stdlib.h>
#include "dense.h"
#include "rng.h"
#include "surface.h"

void surf_folds(int N, int k, uint64_t seed, int *fold)
{
	int *perm = xmalloc(sizeof(int) * (N > 0 ? N : 1));
	struct rng r;

	rng_init(&r, seed, 0x666f6c64, (uint64_t)N);
	rng_permutation(&r, perm, N);
	for (int j = 0; j < N; j++)
		fold[perm[j]] = j % k;
	free(perm);
}

int surf_cv_bordered(int N, const double *q, const double *ys, double scale,
		     const int *fold, int k, double *loo, double *kf)
{
	double *w = xmalloc(sizeof(double) * N), *blk = NULL, *rhs = NULL;
	int *idx = xmalloc(sizeof(int) * N), *piv = xmalloc(sizeof(int) * N);
	int rc = 0;

	for (int i = 0; i < N; i++) {
		double s = 0;
		for (int j = 0; j < N; j++)
			s += q[(size_t)i * N + j] * ys[j];
		w[i] = s;
		double qii = q[(size_t)i * N + i];
		loo[i] = qii > 1e-300 ? scale * s / qii : NAN;
	}
	blk = xmalloc(sizeof(double) * N * N);
	rhs = xmalloc(sizeof(double) * N);
	for (int f = 0; f < k; f++) {
		int m = 0;
		for (int i = 0; i < N; i++)
			if (fold[i] == f)
				idx[m++] = i;
		if (m == 0)
			continue;
		for (int a = 0; a < m; a++) {
			for (int b = 0; b < m; b++)
				blk[a * m + b] = q[(size_t)idx[a] * N + idx[b]];
			rhs[a] = w[idx[a]];
		}
		if (dense_lu(blk, m, piv, 1e-14)) {
			rc = -1;
			break;
		}
		dense_lu_solve(blk, m, piv, rhs);
		for (int a = 0; a < m; a++)
			kf[idx[a]] = scale * rhs[a];
	}
	free(w);
	free(idx);
	free(piv);
	free(blk);
	free(rhs);
	return rc;
}
