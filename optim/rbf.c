/*
 * This file contains the radial-basis-function surface of surface.h:
 * coinciding points merged, the bordered system [Phi P; P' 0] solved by
 * LU with partial pivoting (Phi is only conditionally positive definite,
 * so Cholesky does not apply), and the cross-validation residuals from
 * the leading block of its inverse (surf_cv_bordered).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "dense.h"
#include "surface.h"

static double phi(enum surf_kernel k, double r2)
{
	if (k == SURF_THIN_PLATE)
		return r2 > 0 ? 0.5 * r2 * log(r2) : 0;
	return r2 * sqrt(r2);
}

static double dist2(int n, const double *a, const double *b)
{
	double s = 0;
	for (int q = 0; q < n; q++)
		s += (a[q] - b[q]) * (a[q] - b[q]);
	return s;
}

/* Coinciding points merged: the distinct points into f->u, their mean
 * responses into ym, their folds into mfold, each point's group into
 * map; the merge said in note.  The number of distinct points. */
static int rbf_merge(struct rbf_fit *f, int N, const double *u,
		     const double *y, const int *fold, int *map, int *mfold,
		     double *ym, char *note, int note_size)
{
	int n = f->n, M = 0, merged = 0, *cnt = xcalloc(N, sizeof(int));

	for (int i = 0; i < N; i++) {
		int m = 0;
		while (m < M && dist2(n, u + (size_t)i * n, f->u + (size_t)m * n) >= 1e-24)
			m++;
		if (m == M) {
			memcpy(f->u + (size_t)M * n, u + (size_t)i * n,
			       sizeof(double) * n);
			mfold[M] = fold[i];
			M++;
		} else {
			merged++;
		}
		map[i] = m;
		cnt[m]++;
		ym[m] += y[i];
	}
	for (int m = 0; m < M; m++)
		ym[m] /= cnt[m];
	free(cnt);
	if (merged)
		snprintf(note, note_size, "%d coinciding design point%s merged "
			 "(responses averaged) for the rbf surface", merged,
			 merged == 1 ? "" : "s");
	return M;
}

/* The bordered matrix [Phi P; P' 0] of the M = f->N points (S = M + p). */
static double *rbf_system(const struct rbf_fit *f, int S)
{
	int M = f->N, n = f->n, p = f->p;
	double *a = xcalloc((size_t)S * S, sizeof(double));

	for (int i = 0; i < M; i++) {
		const double *ui = f->u + (size_t)i * n;
		for (int j = 0; j < M; j++)
			a[(size_t)i * S + j] = phi(f->kernel, dist2(n, ui, f->u + (size_t)j * n));
		for (int t = 0; t < p; t++) {
			double v = t == 0 ? 1 : ui[t - 1];
			a[(size_t)i * S + M + t] = v;
			a[(size_t)(M + t) * S + i] = v;
		}
	}
	return a;
}

/* The cross-validation residuals of the N original points from the LU
 * factor of the bordered system: the distinct points' by the leading
 * block of its inverse, a merged point's its own offset from the mean
 * of its group plus the group's. */
static void rbf_cv(const struct rbf_fit *f, int N, const double *y,
		   const double *a, const int *piv, const double *ys,
		   const double *ym, const int *map, const int *mfold, int k,
		   double *loo, double *kf)
{
	int M = f->N, S = M + f->p;
	double *x = xmalloc(sizeof(double) * S), *q = xmalloc(sizeof(double) * M * M);
	double *el = xmalloc(sizeof(double) * M), *ek = xmalloc(sizeof(double) * M);

	for (int j = 0; j < M; j++) {
		memset(x, 0, sizeof(double) * S);
		x[j] = 1;
		dense_lu_solve(a, S, piv, x);
		for (int i = 0; i < M; i++)
			q[(size_t)i * M + j] = x[i];
	}
	if (surf_cv_bordered(M, q, ys, f->ysd, mfold, k, el, ek))
		for (int m = 0; m < M; m++)
			ek[m] = NAN;
	for (int i = 0; i < N; i++) {
		loo[i] = y[i] - ym[map[i]] + el[map[i]];
		kf[i] = y[i] - ym[map[i]] + ek[map[i]];
	}
	free(x);
	free(q);
	free(el);
	free(ek);
}

int rbf_fit(int n, int N, const double *u, const double *y,
	    const struct surf_opts *o, const int *fold, int k,
	    struct rbf_fit *f, double *loo, double *kf, char *note,
	    int note_size, struct err *e)
{
	int *map = xmalloc(sizeof(int) * N), *mfold = xmalloc(sizeof(int) * N);
	int *piv = NULL, M, p = 1 + n, rc = -1, S;
	double *ym = xcalloc(N, sizeof(double)), *ys = NULL, *a = NULL, *x = NULL;

	memset(f, 0, sizeof(*f));
	note[0] = 0;
	f->n = n;
	f->p = p;
	f->kernel = o->kernel;
	f->u = xmalloc(sizeof(double) * N * n);
	M = rbf_merge(f, N, u, y, fold, map, mfold, ym, note, note_size);
	f->N = M;
	if (M < p + 1) {
		err_set(e, ERR_UNUSABLE, "%d distinct points cannot fit an rbf "
			"surface with its %d-term linear tail", M, p);
		goto out;
	}
	for (int m = 0; m < M; m++)
		f->ymean += ym[m] / M;
	for (int m = 0; m < M; m++)
		f->ysd += (ym[m] - f->ymean) * (ym[m] - f->ymean) / M;
	f->ysd = f->ysd > 0 ? sqrt(f->ysd) : 1;
	ys = xmalloc(sizeof(double) * M);
	for (int m = 0; m < M; m++)
		ys[m] = (ym[m] - f->ymean) / f->ysd;
	S = M + p;
	a = rbf_system(f, S);
	piv = xmalloc(sizeof(int) * S);
	if (dense_lu(a, S, piv, 1e-13)) {
		err_set(e, ERR_UNUSABLE, "the rbf system is singular: the design "
			"points lie on one hyperplane, so its linear tail cannot "
			"be fitted");
		goto out;
	}
	x = xcalloc(S, sizeof(double));
	memcpy(x, ys, sizeof(double) * M);
	dense_lu_solve(a, S, piv, x);
	f->lambda = xmalloc(sizeof(double) * M);
	memcpy(f->lambda, x, sizeof(double) * M);
	memcpy(f->c, x + M, sizeof(double) * p);
	rbf_cv(f, N, y, a, piv, ys, ym, map, mfold, k, loo, kf);
	rc = 0;
out:
	free(map);
	free(mfold);
	free(piv);
	free(ym);
	free(ys);
	free(a);
	free(x);
	if (rc)
		rbf_release(f);
	return rc;
}

double rbf_predict(const struct rbf_fit *f, const double *u)
{
	double s = f->c[0];

	for (int q = 0; q < f->n; q++)
		s += f->c[1 + q] * u[q];
	for (int i = 0; i < f->N; i++)
		s += f->lambda[i] * phi(f->kernel, dist2(f->n, u, f->u + (size_t)i * f->n));
	return f->ymean + f->ysd * s;
}

void rbf_release(struct rbf_fit *f)
{
	free(f->u);
	free(f->lambda);
	f->u = f->lambda = NULL;
}
