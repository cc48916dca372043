/*
 * front.h - Pareto dominance, non-dominated sorting, crowding distance and
 * hypervolume, for objective vectors to be minimised.
 *
 * Points are rows of f[i * m].  Hypervolume is exact: a closed sweep in
 * 2-D, and for m >= 3 the dimension-sweep recursion (slice along the last
 * objective, 2-D sweep at the bottom), O(n^(m-1) log n) -- plenty for
 * fronts of a few hundred points in 3 or 4 objectives.
 */
#ifndef CRASHPULSE_FRONT_H
#define CRASHPULSE_FRONT_H

/* 1 when a dominates b: no worse in every objective, better in one. */
int front_dominates(const double *a, const double *b, int m);

/* Constraint-domination (Deb): a feasible point beats an infeasible one,
 * of two infeasible points the smaller violation wins, of two feasible
 * points plain dominance decides. */
int front_cdominates(const double *a, double cva, const double *b,
		     double cvb, int m);

/* Fast non-dominated sort under constraint-domination (cv may be NULL:
 * all feasible): rank[i] = 0 for the first front.  Returns the number of
 * fronts. */
int front_sort(const double *f, const double *cv, int n, int m, int *rank);

/* Crowding distance of the points idx[0..k) (one front); d[j] belongs to
 * idx[j]; boundary points get INFINITY. */
void front_crowding(const double *f, int m, const int *idx, int k, double *d);

/* Mark keep[i] = 1 for the non-dominated points among n (duplicates:
 * the first is kept).  Returns how many are kept. */
int front_filter(const double *f, int n, int m, int *keep);

/* Hypervolume dominated by the points and bounded by ref (points not
 * strictly better than ref in every objective add nothing). */
double front_hypervolume(const double *f, int n, int m, const double *ref);

#endif
