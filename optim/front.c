/*
 * This file contains dominance, the fast non-dominated sort and crowding
 * distance of NSGA-II (Deb et al. 2002), and an exact hypervolume.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "front.h"

int front_dominates(const double *a, const double *b, int m)
{
	int better = 0;
	for (int k = 0; k < m; k++) {
		if (a[k] > b[k])
			return 0;
		if (a[k] < b[k])
			better = 1;
	}
	return better;
}

int front_cdominates(const double *a, double cva, const double *b,
		     double cvb, int m)
{
	if (cva <= 0 && cvb <= 0)
		return front_dominates(a, b, m);
	if (cva <= 0)
		return 1;
	if (cvb <= 0)
		return 0;
	return cva < cvb;
}

int front_sort(const double *f, const double *cv, int n, int m, int *rank)
{
	int *cnt = xcalloc(n ? n : 1, sizeof(int));
	int *dom = xmalloc((size_t)(n ? n : 1) * (n ? n : 1) * sizeof(int));
	int *nd = xcalloc(n ? n : 1, sizeof(int));
	int *cur = xmalloc((n ? n : 1) * sizeof(int));
	int *nxt = xmalloc((n ? n : 1) * sizeof(int));
	int nc = 0, r = 0;

	for (int i = 0; i < n; i++) {
		for (int j = i + 1; j < n; j++) {
			double ci = cv ? cv[i] : 0, cj = cv ? cv[j] : 0;
			if (front_cdominates(f + (size_t)i * m, ci,
					     f + (size_t)j * m, cj, m)) {
				dom[(size_t)i * n + nd[i]++] = j;
				cnt[j]++;
			} else if (front_cdominates(f + (size_t)j * m, cj,
						    f + (size_t)i * m, ci, m)) {
				dom[(size_t)j * n + nd[j]++] = i;
				cnt[i]++;
			}
		}
	}
	for (int i = 0; i < n; i++)
		if (cnt[i] == 0) {
			rank[i] = 0;
			cur[nc++] = i;
		}
	while (nc > 0) {
		int nn = 0;
		for (int a = 0; a < nc; a++) {
			int i = cur[a];
			for (int b = 0; b < nd[i]; b++) {
				int j = dom[(size_t)i * n + b];
				if (--cnt[j] == 0) {
					rank[j] = r + 1;
					nxt[nn++] = j;
				}
			}
		}
		r++;
		memcpy(cur, nxt, nn * sizeof(int));
		nc = nn;
	}
	free(cnt);
	free(dom);
	free(nd);
	free(cur);
	free(nxt);
	return r;
}

/* qsort has no context argument: sort (value, position) pairs instead,
 * ties broken by position so the order is total and portable. */
struct vp {
	double v;
	int j;
};

static int vp_cmp(const void *a, const void *b)
{
	const struct vp *x = a, *y = b;
	if (x->v < y->v)
		return -1;
	if (x->v > y->v)
		return 1;
	return x->j - y->j;
}

void front_crowding(const double *f, int m, const int *idx, int k, double *d)
{
	struct vp *s = xmalloc((k ? k : 1) * sizeof(*s));

	for (int j = 0; j < k; j++)
		d[j] = 0;
	for (int o = 0; o < m && k > 0; o++) {
		for (int j = 0; j < k; j++) {
			s[j].v = f[(size_t)idx[j] * m + o];
			s[j].j = j;
		}
		qsort(s, k, sizeof(*s), vp_cmp);
		double span = s[k - 1].v - s[0].v;
		d[s[0].j] = INFINITY;
		d[s[k - 1].j] = INFINITY;
		if (!(span > 0))
			continue;
		for (int j = 1; j < k - 1; j++)
			d[s[j].j] += (s[j + 1].v - s[j - 1].v) / span;
	}
	free(s);
}

int front_filter(const double *f, int n, int m, int *keep)
{
	int kept = 0;
	for (int i = 0; i < n; i++) {
		keep[i] = 1;
		for (int j = 0; j < n && keep[i]; j++) {
			if (j == i)
				continue;
			if (front_dominates(f + (size_t)j * m, f + (size_t)i * m, m))
				keep[i] = 0;
			else if (j < i && memcmp(f + (size_t)j * m,
						 f + (size_t)i * m,
						 m * sizeof(double)) == 0)
				keep[i] = 0;
		}
		kept += keep[i];
	}
	return kept;
}

/* 2-D: sort by f0 ascending, sweep keeping the best f1 so far. */
static double hv2(struct vp *s, const double *p, int n, int m,
		  const double *ref)
{
	double hv = 0, best = ref[1];
	for (int i = 0; i < n; i++) {
		s[i].v = p[(size_t)i * m];
		s[i].j = i;
	}
	qsort(s, n, sizeof(*s), vp_cmp);
	for (int a = 0; a < n; a++) {
		const double *q = p + (size_t)s[a].j * m;
		if (q[1] < best) {
			hv += (ref[0] - q[0]) * (best - q[1]);
			best = q[1];
		}
	}
	return hv;
}

/* Points p (rows of stride m, only the first d objectives used), all
 * strictly inside ref. */
static double hvd(const double *p, int n, int m, int d, const double *ref)
{
	if (n == 0)
		return 0;
	if (d == 1) {
		double lo = ref[0];
		for (int i = 0; i < n; i++)
			lo = p[(size_t)i * m] < lo ? p[(size_t)i * m] : lo;
		return ref[0] - lo;
	}
	struct vp *s = xmalloc(n * sizeof(*s));
	double hv = 0;
	if (d == 2) {
		hv = hv2(s, p, n, m, ref);
		free(s);
		return hv;
	}
	/* slice along objective d-1: between consecutive levels the
	 * cross-section is the (d-1)-volume of the points at or below */
	double *sub = xmalloc((size_t)n * m * sizeof(double));
	for (int i = 0; i < n; i++) {
		s[i].v = p[(size_t)i * m + d - 1];
		s[i].j = i;
	}
	qsort(s, n, sizeof(*s), vp_cmp);
	for (int a = 0; a < n; a++) {
		memcpy(sub + (size_t)a * m, p + (size_t)s[a].j * m,
		       m * sizeof(double));
		double top = a + 1 < n ? s[a + 1].v : ref[d - 1];
		double h = top - s[a].v;
		if (h > 0)
			hv += h * hvd(sub, a + 1, m, d - 1, ref);
	}
	free(sub);
	free(s);
	return hv;
}

double front_hypervolume(const double *f, int n, int m, const double *ref)
{
	double *p = xmalloc((size_t)(n ? n : 1) * m * sizeof(double));
	int k = 0;
	double hv;

	for (int i = 0; i < n; i++) {
		int in = 1;
		for (int o = 0; o < m; o++)
			if (!(f[(size_t)i * m + o] < ref[o]))
				in = 0;
		if (in)
			memcpy(p + (size_t)k++ * m, f + (size_t)i * m,
			       m * sizeof(double));
	}
	hv = hvd(p, k, m, m, ref);
	free(p);
	return hv;
}
