/*
 * This file contains the dense factorisations of dense.h.  They are the
 * textbook loops (Golub and Van Loan, algorithms 4.2.1 and 3.4.1): the
 * matrices here are at most a few hundred rows, where a blocked library
 * would gain little over the cost of fitting the hyperparameters.
 */
#include <math.h>
#include <stddef.h>
#include "dense.h"

int dense_chol(double *a, int n, double min_pivot)
{
	for (int j = 0; j < n; j++) {
		double *rj = a + (size_t)j * n, d = rj[j];
		for (int k = 0; k < j; k++)
			d -= rj[k] * rj[k];
		if (!(d > min_pivot))
			return -1;
		d = sqrt(d);
		rj[j] = d;
		for (int i = j + 1; i < n; i++) {
			double *ri = a + (size_t)i * n, s = ri[j];
			for (int k = 0; k < j; k++)
				s -= ri[k] * rj[k];
			ri[j] = s / d;
		}
	}
	return 0;
}

void dense_lower_solve(const double *l, int n, double *b)
{
	for (int i = 0; i < n; i++) {
		const double *ri = l + (size_t)i * n;
		double s = b[i];
		for (int k = 0; k < i; k++)
			s -= ri[k] * b[k];
		b[i] = s / ri[i];
	}
}

void dense_upper_solve(const double *l, int n, double *b)
{
	for (int i = n - 1; i >= 0; i--) {
		double s = b[i];
		for (int k = i + 1; k < n; k++)
			s -= l[(size_t)k * n + i] * b[k];
		b[i] = s / l[(size_t)i * n + i];
	}
}

void dense_chol_solve(const double *l, int n, double *b)
{
	dense_lower_solve(l, n, b);
	dense_upper_solve(l, n, b);
}

int dense_lu(double *a, int n, int *piv, double tol)
{
	double amax = 0;

	for (size_t i = 0; i < (size_t)n * n; i++)
		amax = fmax(amax, fabs(a[i]));
	for (int c = 0; c < n; c++) {
		int p = c;
		for (int r = c + 1; r < n; r++)
			if (fabs(a[(size_t)r * n + c]) > fabs(a[(size_t)p * n + c]))
				p = r;
		piv[c] = p;
		if (!(fabs(a[(size_t)p * n + c]) > tol * amax))
			return -1;
		if (p != c)
			for (int j = 0; j < n; j++) {
				double t = a[(size_t)c * n + j];
				a[(size_t)c * n + j] = a[(size_t)p * n + j];
				a[(size_t)p * n + j] = t;
			}
		double d = a[(size_t)c * n + c];
		for (int r = c + 1; r < n; r++) {
			double *rr = a + (size_t)r * n, f = rr[c] / d;
			const double *rc = a + (size_t)c * n;
			rr[c] = f;
			if (f != 0)
				for (int j = c + 1; j < n; j++)
					rr[j] -= f * rc[j];
		}
	}
	return 0;
}

void dense_lu_solve(const double *lu, int n, const int *piv, double *b)
{
	for (int c = 0; c < n; c++) {
		double t = b[c];
		b[c] = b[piv[c]];
		b[piv[c]] = t;
	}
	for (int i = 0; i < n; i++) {
		const double *ri = lu + (size_t)i * n;
		for (int k = 0; k < i; k++)
			b[i] -= ri[k] * b[k];
	}
	for (int i = n - 1; i >= 0; i--) {
		const double *ri = lu + (size_t)i * n;
		for (int k = i + 1; k < n; k++)
			b[i] -= ri[k] * b[k];
		b[i] /= ri[i];
	}
}
