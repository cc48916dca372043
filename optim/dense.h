/*
 * dense.h - the small dense linear algebra the learning surfaces need
 * (surface.h): Cholesky of a symmetric positive definite matrix, LU with
 * partial pivoting of a general one, and their solves.  Matrices are
 * row-major n x n arrays; everything is in place, nothing allocates.
 */
#ifndef CRASHPULSE_DENSE_H
#define CRASHPULSE_DENSE_H

/* The lower Cholesky factor L (A = L L') of the symmetric a, in place
 * (the strict upper triangle is left as it was and never read).  0, or -1
 * when a pivot is not above min_pivot (a not positive definite, or too
 * nearly singular to trust). */
int dense_chol(double *a, int n, double min_pivot);
/* Solve L z = b in place (forward substitution). */
void dense_lower_solve(const double *l, int n, double *b);
/* Solve L' z = b in place (back substitution). */
void dense_upper_solve(const double *l, int n, double *b);
/* Solve (L L') x = b in place. */
void dense_chol_solve(const double *l, int n, double *b);

/* LU with partial pivoting of a in place, row permutation into piv[n].
 * 0, or -1 when a pivot is below tol times the largest entry of a (a
 * singular to working precision). */
int dense_lu(double *a, int n, int *piv, double tol);
/* Solve A x = b in place from dense_lu's factors. */
void dense_lu_solve(const double *lu, int n, const int *piv, double *b);

#endif
