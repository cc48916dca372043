/*
 * This file contains the drivers of "hybrid" and "weighted" for the
 * optimiser table (algo.h): the GA (ga.h) keeping a niche archive of the
 * HYBRID_POLISH best distinct points of its whole run (algo.h), then one
 * local run (sqp.h: SLSQP, or COBYLA on a non-smooth problem) from each,
 * best first, keeping the best point of all.  "starts" lists the polishes,
 * "sqp" is the one that won (the first when none beat the GA).  "weighted" is the same
 * run on the weighted sum of the objectives, each divided by its absolute
 * value at the centre of the box (the scales, reported).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "algo.h"
#include "ga.h"
#include "sqp.h"

void hybrid_weighted_scales(struct optim_problem *p, struct algo_result *out)
{
	double x[OPTIM_MAX_VAR], raw[OPTIM_MAX_RAW];
	void *t = p->tctx_new ? p->tctx_new(p->ud) : NULL;
	int ok;

	/* evaluated directly, not through the evaluator: the scales shape
	 * the problem the evaluator is made for, and the point is not
	 * counted */
	for (int i = 0; i < p->n_var; i++)
		x[i] = 0.5 * (p->lo[i] + p->hi[i]);
	ok = p->eval(p->ud, t, x, raw) == 0;
	for (int i = 0; i < p->n_obj; i++) {
		double v = ok ? fabs(raw[p->obj_raw[i]]) : 0;
		p->obj_scale[i] = v > 1e-12 ? v : 1;
		out->scales[i] = p->obj_scale[i];
	}
	out->n_scales = p->n_obj;
	if (p->tctx_free)
		p->tctx_free(p->ud, t);
}

/* The best point so far and which local run (index into out->starts)
 * found it, -1 the GA. */
struct hybrid_best {
	double x[OPTIM_MAX_VAR], f, cv;
	int won;
};

/* Take (x, f, cv) as the best when it is better, found by run k. */
static int hybrid_take(struct hybrid_best *b, int nv, const double *x, double f,
		       double cv, int k)
{
	if (optim_better(f, cv, b->f, b->cv) >= 0)
		return 0;
	memcpy(b->x, x, nv * sizeof(double));
	b->f = f;
	b->cv = cv;
	b->won = k;
	return 1;
}

/* One local run from each of the archive's points, best first (the
 * GA's best x when every point failed), into out->starts.  0, or -1
 * when stopped. */
static int hybrid_polish_archive(const struct algo_host *h, const struct sqp_opts *o,
				 struct algo_archive *arch, const double *x,
				 struct algo_result *out, struct hybrid_best *b)
{
	const struct optim_problem *p = optim_eval_problem(h->ev);
	int order[ALGO_ARCHIVE_MAX], n;
	struct sqp_point pt;

	algo_archive_order(arch, order);
	n = arch->n;
	if (n == 0) {
		/* every point failed: polish the GA's best as before */
		memcpy(arch->x[0], x, p->n_var * sizeof(double));
		order[0] = 0;
		n = 1;
	}
	out->n_starts = n;
	out->starts = xcalloc(n, sizeof(*out->starts));
	for (int k = 0; k < n; k++) {
		sqp_local(h->ev, o, arch->x[order[k]], &pt);
		if (optim_eval_stopped(h->ev))
			return -1;
		sqp_start_record(p, &pt, &out->starts[k]);
		/* each run keeps the best point it saw */
		hybrid_take(b, p->n_var, pt.x, pt.f, pt.cv, k);
	}
	return 0;
}

/* The scan's candidates, best first, into cand (at most
 * HYBRID_SCAN_POLISH): the scan points that beat the best, or are a
 * peak of their line (better than both neighbours: a ramp up to a spike
 * between two scan points) away from the best's own place b0 on that
 * line.  Returns how many. */
static int hybrid_scan_candidates(const struct optim_problem *p, const double *X,
				  const double *F, const double *CV, const double *b0,
				  const struct hybrid_best *b, int *cand)
{
	int nv = p->n_var, S = HYBRID_SCAN, ns = nv * S, nc = 0;

	for (int k = 0; k < ns; k++) {
		int i = k / S, j = k % S, peak = 1;
		double step = (p->hi[i] - p->lo[i]) / (S - 1);
		if (j > 0 && optim_better(F[k], CV[k], F[k - 1], CV[k - 1]) >= 0)
			peak = 0;
		if (j < S - 1 && optim_better(F[k], CV[k], F[k + 1], CV[k + 1]) >= 0)
			peak = 0;
		if (fabs(X[(size_t)k * nv + i] - b0[i]) < 1.5 * step)
			peak = 0;
		if (!peak && optim_better(F[k], CV[k], b->f, b->cv) >= 0)
			continue;
		if (F[k] >= OPTIM_FAILED)
			continue;
		/* insert by quality into the short list */
		int at = nc < HYBRID_SCAN_POLISH ? nc++ : HYBRID_SCAN_POLISH;
		if (at == HYBRID_SCAN_POLISH) {
			int w = cand[HYBRID_SCAN_POLISH - 1];
			if (optim_better(F[k], CV[k], F[w], CV[w]) >= 0)
				continue;
			at = HYBRID_SCAN_POLISH - 1;
		}
		while (at > 0 && optim_better(F[k], CV[k], F[cand[at - 1]],
					      CV[cand[at - 1]]) < 0) {
			cand[at] = cand[at - 1];
			at--;
		}
		cand[at] = k;
	}
	return nc;
}

/* One round of the coordinate scan: each factor over HYBRID_SCAN points
 * (its bounds included: many optima sit on one) with the others at the
 * best, then a local run from each candidate, appended to out->starts.
 * 1 when the round improved the best, 0 when not, -1 when stopped. */
static int hybrid_scan_round(const struct algo_host *h, const struct sqp_opts *o,
			     struct algo_result *out, struct hybrid_best *b)
{
	const struct optim_problem *p = optim_eval_problem(h->ev);
	int nv = p->n_var, S = HYBRID_SCAN, ns = nv * S, improved = 0;
	double *X = xmalloc((size_t)ns * nv * sizeof(double));
	double *F = xmalloc((size_t)ns * sizeof(double));
	double *CV = xmalloc((size_t)ns * sizeof(double));
	int cand[HYBRID_SCAN_POLISH];
	double b0[OPTIM_MAX_VAR];
	struct sqp_point pt;

	memcpy(b0, b->x, nv * sizeof(double));
	for (int i = 0; i < nv; i++)
		for (int j = 0; j < S; j++) {
			double *xi = X + ((size_t)i * S + j) * nv;
			memcpy(xi, b0, nv * sizeof(double));
			xi[i] = p->lo[i] + (double)j / (S - 1) * (p->hi[i] - p->lo[i]);
		}
	optim_eval_points(h->ev, ns, X, NULL, F, NULL, CV);
	int nc = hybrid_scan_candidates(p, X, F, CV, b0, b, cand);
	for (int c = 0; c < nc && !optim_eval_stopped(h->ev); c++) {
		const double *xc = X + (size_t)cand[c] * nv;
		int n = out->n_starts;
		out->starts = xrealloc(out->starts, (n + 1) * sizeof(*out->starts));
		sqp_local(h->ev, o, xc, &pt);
		if (optim_eval_stopped(h->ev))
			break;
		sqp_start_record(p, &pt, &out->starts[n]);
		out->n_starts = ++n;
		improved |= hybrid_take(b, nv, xc, F[cand[c]], CV[cand[c]], n - 1);
		improved |= hybrid_take(b, nv, pt.x, pt.f, pt.cv, n - 1);
	}
	free(X);
	free(F);
	free(CV);
	return optim_eval_stopped(h->ev) ? -1 : improved;
}

int hybrid_drive(const struct algo_host *h, struct algo_result *out)
{
	const struct optim_problem *p = optim_eval_problem(h->ev);
	double x[OPTIM_MAX_VAR], f, cv;
	struct algo_archive arch;
	struct sqp_opts o;
	struct hybrid_best b = {.won = -1};

	algo_archive_init(&arch, HYBRID_POLISH, HYBRID_NICHE);
	if (ga_phase_archive(h, x, &f, &cv, out, &arch))
		return -1;
	out->has_polish = 1;
	algo_point_of(h->ev, x, cv, &out->ga_best);
	memcpy(b.x, x, p->n_var * sizeof(double));
	b.f = f;
	b.cv = cv;
	sqp_opts_from(h->o, &o);
	/* the small first step of a polish: the candidate is good already */
	o.init_step = 0.05;
	if (hybrid_polish_archive(h, &o, &arch, x, out, &b))
		return -1;
	/* the coordinate scan: a ridge or spike the GA stepped over along one
	 * factor, with the others where the polishes left them; again from
	 * its result while a round improves the best */
	for (int round = 0; round < HYBRID_SCAN_ROUNDS; round++) {
		int r = hybrid_scan_round(h, &o, out, &b);
		if (r < 0)
			return -1;
		if (!r)
			break;
	}
	out->polish = out->starts[b.won >= 0 ? b.won : 0];
	out->has_best = 1;
	algo_point_of(h->ev, b.x, b.cv, &out->best);
	return 0;
}
