/*
 * This file contains the head injury criterion of SPEC 4 (hic_compute,
 * metrics.h): the exact maximum over sample windows [t_i, t_j] with
 * 0 < t_j - t_i <= W of
 *
 *   HIC = T mean^2.5 = A^2.5 / T^1.5,   A = c_j - c_i, T = t_j - t_i,
 *
 * c the cumulative trapezoid integral of the deceleration (g s).
 *
 * Branch and bound on blocks of HIC_BLOCK samples.  For the starts i of
 * a block S every end lies in the blocks S..E (E the last one a window
 * from S can reach), so with cmax the largest c over those blocks and
 * amax their largest sample (a trapezoid never exceeds its largest
 * ordinate: A <= T amax), no window from S beats the best b unless
 *
 *   (cmax - min_S c) amax^1.5 > b.
 *
 * The start block with the largest such bound goes first, which sets a
 * high bar; then every block whose bound still beats it.  Inside a block
 * each start gets the same bound from its own window (the largest c and
 * sample within W after it, from range maxima: running maxima within
 * blocks and a sparse table over blocks), and only a length in
 * (b / amax^2.5, (A^2.5 / b)^(2/3)) can win; there the ends are walked
 * block by block, a block skipped when (its largest c - c_i)^2.5 / (its
 * first length)^1.5 cannot beat b.  Bounds and windows are compared
 * squared (A^5 / T^3: no roots), and only a window within rounding of the
 * best is valued, with the one formula T mean^2 sqrt(mean).  Equal
 * values keep the earliest window (smallest t1, then t2), so the answer
 * does not depend on the order of the search.
 *
 * Cost, counted with callgrind on bl's 2,001-sample occupant pulse:
 * HIC15 and HIC36 together 541 k instructions, against 972 k for the
 * per-start search this replaced (which computed every start's window
 * maxima and valued windows with roots).  About 380 starts and 4,000
 * windows are looked at: the pruning is limited by the bounds, since on a
 * broad pulse many windows lie within a few per cent of the best (a
 * block-pair search and seed windows were tried and cost more).
 * tests/test_hic.c checks closed forms and brute force on 32 pulses.
 */
#include <math.h>
#include <stdlib.h>
#include "metrics.h"

enum { HIC_BLOCK = 16 };
/* Relative slack of the squared comparisons against the rounding of the
 * value's own formula: a window within it of the best is valued exactly;
 * a bound within it of the best is still searched. */
#define HIC_SLACK 1e-9

struct hic_block {
	double cmin, cmax, amax;        /* over the block's samples */
};

/* Range maxima of one series v: within each block the running maximum
 * from the block's start (pre) and to its end (suf), and over runs of 2^l
 * whole blocks (tab[l][b], l < levels): an upper bound of the maximum
 * over any index range in a few lookups. */
struct hic_rmq {
	double *pre, *suf;
	double *tab;            /* levels x nb */
	int levels;
};

/* What hic_prepare computes once for HIC15 and HIC36 (one allocation). */
struct hic_data {
	double *c;              /* the integral, n */
	double dt;              /* the spacing when uniform, else 0 */
	struct hic_block *bk;   /* nb */
	struct hic_rmq ra, rc;  /* of the samples and of c */
	void *mem;
};

/* The search's data: samples, integral, blocks, and the best so far. */
struct hic_ctx {
	const double *t, *c;
	int n, nb;
	const struct hic_block *bk;
	const struct hic_data *d;
	double wmax;
	int k;                  /* uniform: a window's ends at most k + 1 apart */
	struct hic *r;
};

static double sq5(double x)
{
	double x2 = x * x;
	return x2 * x2 * x;
}

/* Window (i, j) against the best: valued exactly when within rounding. */
static void hic_window(struct hic_ctx *x, int i, int j, double T, double A)
{
	struct hic *r = x->r;
	double b = r->value;

	if (sq5(A) < b * b * T * T * T * (1 - HIC_SLACK))
		return;
	double mean = A / T, v = T * mean * mean * sqrt(mean);
	const double *t = x->t;
	if (v > b || (v == b && (t[i] < r->t1_s ||
				 (t[i] == r->t1_s && t[j] < r->t2_s)))) {
		r->value = v;
		r->t1_s = t[i];
		r->t2_s = t[j];
	}
}

/* Windows from start i with lengths in [tlo, thi], ends in blocks up to
 * eb, a block skipped when its bound cannot beat the best. */
static void hic_scan_start(struct hic_ctx *x, int i, int eb, double tlo,
			   double thi)
{
	const double *t = x->t, *c = x->c;
	int j = i + 1;

	/* uniform samples: start near the shortest length worth trying */
	if (x->k > 0 && tlo > 0) {
		int skip = (int)(tlo / x->d->dt) - 1;
		if (skip > 1)
			j = i + skip;
	}

	while (j < x->n && j / HIC_BLOCK <= eb) {
		int blk = j / HIC_BLOCK, jend = (blk + 1) * HIC_BLOCK;
		double T0 = t[j] - t[i], b = x->r->value;
		if (T0 > thi)
			return;
		if (jend > x->n)
			jend = x->n;
		double A = x->bk[blk].cmax - c[i];
		if (A <= 0 || sq5(A) < b * b * T0 * T0 * T0 * (1 - HIC_SLACK) ||
		    t[jend - 1] - t[i] < tlo) {
			j = jend;
			continue;
		}
		for (; j < jend; j++) {
			double T = t[j] - t[i], area = c[j] - c[i];
			if (T > thi)
				return;
			if (T >= tlo && T > 0 && area > 0)
				hic_window(x, i, j, T, area);
		}
	}
}

/* An upper bound of max v[lo..hi] (lo <= hi): exact over whole blocks
 * and the partial ones at both ends, the block's suffix when both ends
 * share a block. */
/* The exact max of v over whole blocks a..b (a <= b): two lookups. */
static double hic_tab_max(const struct hic_rmq *q, int nb, int a, int b)
{
	int l = 31 - __builtin_clz((unsigned)(b - a + 1));  /* floor(log2 len) */
	const double *row = q->tab + (size_t)l * (size_t)nb;
	double u = row[a], w = row[b + 1 - (1 << l)];

	return u > w ? u : w;
}

static double hic_rmq_max(const struct hic_rmq *q, int nb, int lo, int hi)
{
	int bl = lo / HIC_BLOCK, bh = hi / HIC_BLOCK;

	if (bl == bh)
		return q->suf[lo];
	double m = q->suf[lo] > q->pre[hi] ? q->suf[lo] : q->pre[hi];
	if (bh - bl >= 2) {
		double u = hic_tab_max(q, nb, bl + 1, bh - 1);
		m = u > m ? u : m;
	}
	return m;
}

/* The last end a window from start i can reach (j: a lower bound, e.g.
 * an earlier start's). */
static int hic_reach(const struct hic_ctx *x, int i, int j)
{
	if (x->k > 0)
		return i + x->k + 1 < x->n - 1 ? i + x->k + 1 : x->n - 1;
	if (j < i + 1)
		j = i + 1 < x->n - 1 ? i + 1 : x->n - 1;
	while (j + 1 < x->n && x->t[j + 1] - x->t[i] <= x->wmax)
		j++;
	return j;
}

/* The starts of block s: each start's own bound (its window's largest
 * integral and sample), then its windows when the bound beats the best. */
static void hic_scan_block(struct hic_ctx *x, int s, int eb)
{
	int lo = s * HIC_BLOCK, hi = lo + HIC_BLOCK < x->n ? lo + HIC_BLOCK : x->n;
	int j = lo;

	for (int i = lo; i < hi && i < x->n - 1; i++) {
		j = hic_reach(x, i, j);
		double amax = hic_rmq_max(&x->d->ra, x->nb, i, j);
		double A = hic_rmq_max(&x->d->rc, x->nb, i + 1, j) - x->c[i];
		double b = x->r->value;
		if (!(A > 0) || !(amax > 0) ||
		    A * A * amax * amax * amax < b * b * (1 - HIC_SLACK))
			continue;
		double m25 = amax * amax * sqrt(amax), tlo = 0, thi = x->wmax;
		if (b > 0) {
			tlo = b / m25 * (1 - 1e-12);
			/* the cube root only when shorter than the window */
			double q = sq5(A) / (b * b);
			if (q < thi * thi * thi)
				thi = cbrt(q) * (1 + 1e-12);
		}
		hic_scan_start(x, i, eb, tlo, thi);
	}
}

/* Per start block: the last end block and the squared bound. */
struct hic_sblock {
	int eb;
	double bound2;
};

static void hic_start_bounds(const struct hic_ctx *x, struct hic_sblock *sb)
{
	int j = 0;

	for (int s = 0; s < x->nb; s++) {
		int last = (s + 1) * HIC_BLOCK < x->n ? (s + 1) * HIC_BLOCK - 1 : x->n - 1;
		/* the last end any start of the block reaches */
		j = hic_reach(x, last, j);
		int eb = j / HIC_BLOCK;
		double cm = hic_tab_max(&x->d->rc, x->nb, s, eb);
		double am = hic_tab_max(&x->d->ra, x->nb, s, eb);
		double A = cm - x->bk[s].cmin;
		sb[s] = (struct hic_sblock){eb,
					    A > 0 && am > 0 ? A * A * am * am * am : 0};
	}
}

/* As hic_compute, starting from a window *r already known (its value a
 * lower bound: HIC15's window for HIC36).  The start block with the
 * largest bound goes first, which sets a high bar; then every block whose
 * bound can still beat it. */
static void hic_search(const double *t, const struct hic_data *d, int n,
		       double max_window_s, struct hic *r)
{
	int nb = (n + HIC_BLOCK - 1) / HIC_BLOCK, top = -1;
	struct hic_ctx x = {t, d->c, n, nb, d->bk, d, max_window_s * (1 + 1e-9),
			    0, r};
	if (d->dt > 0)
		x.k = (int)(x.wmax / d->dt);
	struct hic_sblock *sb = xmalloc(sizeof(*sb) * (size_t)nb);

	hic_start_bounds(&x, sb);
	for (int s = 0; s < nb; s++)
		if (sb[s].bound2 > 0 && (top < 0 || sb[s].bound2 > sb[top].bound2))
			top = s;
	if (top >= 0)
		hic_scan_block(&x, top, sb[top].eb);
	for (int s = 0; s < nb; s++)
		if (s != top && sb[s].bound2 > 0 &&
		    sb[s].bound2 >= r->value * r->value * (1 - HIC_SLACK))
			hic_scan_block(&x, s, sb[s].eb);
	free(sb);
}

/* Lay out d in one allocation for n samples. */
static void hic_alloc(struct hic_data *d, int n, int nb)
{
	int levels = 1;
	while ((2 << (levels - 1)) <= nb)
		levels++;
	size_t N = (size_t)n, B = (size_t)nb, L = (size_t)levels;
	double *p = xmalloc(sizeof(double) * (5 * N + 2 * L * B) +
			    sizeof(struct hic_block) * B);
	d->mem = p;
	d->c = p;
	d->ra.pre = p + N;
	d->ra.suf = p + 2 * N;
	d->rc.pre = p + 3 * N;
	d->rc.suf = p + 4 * N;
	d->ra.tab = p + 5 * N;
	d->rc.tab = d->ra.tab + L * B;
	d->ra.levels = d->rc.levels = levels;
	d->bk = (struct hic_block *)(void *)(d->rc.tab + L * B);
}

/* The running maxima and the block table of v, block maxima bmax. */
static void hic_rmq_fill(struct hic_rmq *q, const double *v, int n, int nb,
			 const double *bmax, size_t stride)
{
	for (int b = 0; b < nb; b++) {
		int lo = b * HIC_BLOCK, hi = lo + HIC_BLOCK < n ? lo + HIC_BLOCK : n;
		q->pre[lo] = v[lo];
		for (int i = lo + 1; i < hi; i++)
			q->pre[i] = v[i] > q->pre[i - 1] ? v[i] : q->pre[i - 1];
		q->suf[hi - 1] = v[hi - 1];
		for (int i = hi - 2; i >= lo; i--)
			q->suf[i] = v[i] > q->suf[i + 1] ? v[i] : q->suf[i + 1];
		q->tab[b] = bmax[(size_t)b * stride];
	}
	for (int l = 1; l < q->levels; l++) {
		const double *prev = q->tab + (size_t)(l - 1) * (size_t)nb;
		double *row = q->tab + (size_t)l * (size_t)nb;
		for (int b = 0; b + (1 << l) <= nb; b++) {
			double u = prev[b], w = prev[b + (1 << (l - 1))];
			row[b] = u > w ? u : w;
		}
	}
}

/* The integral, the blocks' statistics and the range maxima. */
static void hic_prepare(const double *t, const double *a, int n,
			struct hic_data *d)
{
	int nb = (n + HIC_BLOCK - 1) / HIC_BLOCK;
	double *cc;

	hic_alloc(d, n, nb);
	cc = d->c;
	cc[0] = 0;
	for (int i = 1; i < n; i++)
		cc[i] = cc[i - 1] + 0.5 * (a[i] + a[i - 1]) * (t[i] - t[i - 1]);
	for (int b = 0; b < nb; b++) {
		int lo = b * HIC_BLOCK, hi = lo + HIC_BLOCK < n ? lo + HIC_BLOCK : n;
		struct hic_block k = {cc[lo], cc[lo], a[lo]};
		for (int i = lo + 1; i < hi; i++) {
			k.cmin = cc[i] < k.cmin ? cc[i] : k.cmin;
			k.cmax = cc[i] > k.cmax ? cc[i] : k.cmax;
			k.amax = a[i] > k.amax ? a[i] : k.amax;
		}
		d->bk[b] = k;
	}
	d->dt = t[1] - t[0];
	for (int i = 2; i < n && d->dt > 0; i++)
		if (fabs(t[i] - t[i - 1] - d->dt) > 1e-9 * d->dt)
			d->dt = 0;
	if (!(d->dt > 0))
		d->dt = 0;
	size_t stride = sizeof(struct hic_block) / sizeof(double);
	hic_rmq_fill(&d->ra, a, n, nb, &d->bk[0].amax, stride);
	hic_rmq_fill(&d->rc, cc, n, nb, &d->bk[0].cmax, stride);
}

void hic_compute(const double *t, const double *a_g, int n,
		 double max_window_s, struct hic *r)
{
	struct hic_data d;

	r->value = r->t1_s = r->t2_s = 0;
	if (n < 2)
		return;
	hic_prepare(t, a_g, n, &d);
	hic_search(t, &d, n, max_window_s, r);
	free(d.mem);
}

void hic_compute_pair(const double *t, const double *a_g, int n,
		      struct hic *hic15, struct hic *hic36)
{
	struct hic_data d;

	hic15->value = hic15->t1_s = hic15->t2_s = 0;
	*hic36 = *hic15;
	if (n < 2)
		return;
	hic_prepare(t, a_g, n, &d);
	hic_search(t, &d, n, 0.015, hic15);
	/* every 15 ms window is a 36 ms window: start HIC36 from HIC15's */
	*hic36 = *hic15;
	hic_search(t, &d, n, 0.036, hic36);
	free(d.mem);
}
