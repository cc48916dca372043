/*
 * This file contains the sequential strategy of surrogate.h (SRSM): the
 * single-stage study (surr_run) run again and again in a subregion of
 * the box that optim/srsm.h pans and zooms, each iteration verified, the
 * best verified design kept.
 *
 * Each iteration's study keeps its own checkpoint (its design's
 * responses) through a context of this file; the study's checkpoint is
 * the list of them: version, n, the iterations held, then for each its
 * bytes (length, then 8-byte words).  The regions follow from the
 * verified optima, which follow from the responses, so a resumed study
 * replays the iterations held (their design from the checkpoint, only
 * the verification run again) and goes on.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "surrogate.h"
#include "../common/blob.h"
#include "../common/clock.h"
#include "../optim/front.h"
#include "../optim/srsm.h"

#define SEQ_CHECKPOINT_VERSION 1

struct seq {
	const struct surr_problem *p;
	int front;                     /* several objectives: a verified front */
	double ref[OPTIM_MAX_OBJ];     /* its hypervolume's reference (minimised
					* units), fixed at the first iteration */
	const struct study_ctx *c;
	struct surr_result *res;
	int k;                         /* the iteration running */
	int n_held;                    /* iterations a resumed checkpoint holds */
	struct strbuf *held;           /* [iterations]: each iteration's bytes */
	long runs_before;              /* real runs of the iterations done */
	double t0;
};

static void put_bytes(struct strbuf *sb, const struct strbuf *b)
{
	blob_put_i64(sb, (int64_t)b->len);
	for (size_t i = 0; i < b->len; i += 8) {
		uint64_t w = 0;
		for (size_t j = 0; j < 8 && i + j < b->len; j++)
			w |= (uint64_t)(unsigned char)b->buf[i + j] << (8 * j);
		blob_put_i64(sb, (int64_t)w);
	}
}

static void get_bytes(struct blob_reader *br, struct strbuf *b)
{
	int64_t len = blob_get_i64(br);

	strbuf_reset(b);
	if (len < 0 || (size_t)len > br->len) {
		br->bad = 1;
		return;
	}
	for (int64_t i = 0; i < len && blob_ok(br); i += 8) {
		uint64_t w = (uint64_t)blob_get_i64(br);
		char c[8];
		int m = len - i < 8 ? (int)(len - i) : 8;
		for (int j = 0; j < m; j++)
			c[j] = (char)(w >> (8 * j));
		strbuf_add(b, c, (size_t)m);
	}
}

static void seq_save(struct seq *s)
{
	struct strbuf sb = STRBUF_INIT;

	if (!s->c->checkpoint)
		return;
	blob_put_i64(&sb, SEQ_CHECKPOINT_VERSION);
	blob_put_i64(&sb, s->p->opt->n_var);
	blob_put_i64(&sb, s->k + 1);
	for (int i = 0; i <= s->k; i++)
		put_bytes(&sb, &s->held[i]);
	s->c->checkpoint(s->c->ud, sb.buf, sb.len);
	strbuf_release(&sb);
}

static void seq_load(struct seq *s)
{
	struct blob_reader br;
	int n;

	if (!s->c->resume)
		return;
	blob_reader_init(&br, s->c->resume, s->c->resume_len);
	if (blob_get_i64(&br) != SEQ_CHECKPOINT_VERSION ||
	    blob_get_i64(&br) != s->p->opt->n_var)
		return;
	n = (int)blob_get_i64(&br);
	if (!blob_ok(&br) || n < 0 || n > s->p->iterations)
		return;
	for (int i = 0; i < n; i++)
		get_bytes(&br, &s->held[i]);
	if (!blob_ok(&br)) {
		for (int i = 0; i < n; i++)
			strbuf_reset(&s->held[i]);
		return;
	}
	s->n_held = n;
}

/* The iteration's context: its progress as the study's (generation: the
 * iteration), its checkpoints kept as the study's. */
static void it_progress(void *ud, const struct study_progress *pr)
{
	struct seq *s = ud;
	struct study_progress q = *pr;

	q.done = s->runs_before + pr->done;
	q.planned = surr_cost(s->p);
	if (q.planned < q.done)
		q.planned = q.done;
	q.generation = s->k + 1;
	q.stage = s->k;
	q.n_stages = s->p->iterations;
	q.elapsed_s = clock_mono_s() - s->t0;
	q.snapshot = NULL;
	study_report(s->c, &q);
}

static int it_cancelled(void *ud)
{
	struct seq *s = ud;
	return study_cancelled(s->c);
}

static void it_checkpoint(void *ud, const void *state, size_t len)
{
	struct seq *s = ud;

	strbuf_reset(&s->held[s->k]);
	strbuf_add(&s->held[s->k], state, len);
	seq_save(s);
}

/* The verified objective and constraint violation of iteration it. */
static void verified_value(const struct opt_problem *o, struct surr_iter *it)
{
	const struct algo_point *v = it->res.n_ver ? &it->res.ver[0] : NULL;

	it->objective = NAN;
	it->violation = INFINITY;
	if (!v || !v->ok)
		return;
	it->objective = opt_sign(o, 0) * v->raw[o->obj_metric[0]];
	it->violation = 0;
	for (int j = 0; j < o->n_con; j++) {
		double y = v->raw[o->con_metric[j]];
		if (!isnan(o->con_max[j]) && y > o->con_max[j])
			it->violation += (y - o->con_max[j]) / fmax(fabs(o->con_max[j]), 1e-300);
		if (!isnan(o->con_min[j]) && y < o->con_min[j])
			it->violation += (o->con_min[j] - y) / fmax(fabs(o->con_min[j]), 1e-300);
	}
	/* feasible as the optimiser says (violations within OPTIM_CV_TOL);
	 * an invalid run under require_valid is infeasible */
	if (v->feasible)
		it->violation = 0;
	else if (it->violation == 0)
		it->violation = INFINITY;
}

/* A reliability constraint its verification misses makes the iteration
 * infeasible by the probability it lacks. */
static void reliability_value(const struct surr_problem *p, struct surr_iter *it)
{
	for (int k = 0; k < p->n_rel && !isnan(it->objective); k++)
		if (!(it->res.rel_p[k] >= p->rel_prob[k]))
			it->violation += p->rel_prob[k] - (isnan(it->res.rel_p[k]) ? 0 :
							   it->res.rel_p[k]);
}

/* 1 when iteration a's verified run beats b's: feasible first, then the
 * smaller violation, then the smaller objective. */
static int better(const struct surr_iter *a, const struct surr_iter *b)
{
	if (isnan(a->objective))
		return 0;
	if (isnan(b->objective))
		return 1;
	if ((a->violation == 0) != (b->violation == 0))
		return a->violation == 0;
	if (a->violation != b->violation)
		return a->violation < b->violation;
	return a->objective < b->objective;
}

static void add_warning(struct surr_result *res, const char *w);

static void copy_warnings(struct surr_result *res, const struct surr_result *it, int k)
{
	for (int i = 0; i < it->n_warn; i++) {
		char buf[600];
		snprintf(buf, sizeof(buf), "iteration %d: %s", k + 1, it->warn[i]);
		add_warning(res, buf);
	}
}

static void add_warning(struct surr_result *res, const char *w)
{
	res->warn = realloc(res->warn, sizeof(char *) * (res->n_warn + 1));
	if (!res->warn)
		abort();
	res->warn[res->n_warn++] = xstrdup(w);
}

/* Iteration s->k's single-stage study over the region [lo, hi]: its own
 * checkpoint and progress through this file's context; its design
 * points where the study's go (p->remote), marked with the iteration. */
static int run_iteration(struct seq *s, const double *lo, const double *hi,
			 struct err *e)
{
	const struct surr_problem *p = s->p;
	struct surr_iter *it = &s->res->iter[s->k];
	struct opt_problem ok = *p->opt;
	struct surr_problem pk = *p;
	struct study_ctx ic = *s->c;
	size_t len = sizeof(double) * OPTIM_MAX_VAR;

	memcpy(ok.lo, lo, len);
	memcpy(ok.hi, hi, len);
	memcpy(it->lo, lo, len);
	memcpy(it->hi, hi, len);
	pk.opt = &ok;
	pk.sequential = 0;
	pk.iteration = s->k + 1;
	pk.sp.verify = 1;
	ic.progress = it_progress;
	ic.cancelled = it_cancelled;
	ic.checkpoint = it_checkpoint;
	ic.ud = s;
	ic.resume = s->k < s->n_held ? s->held[s->k].buf : NULL;
	ic.resume_len = s->k < s->n_held ? s->held[s->k].len : 0;
	return surr_run(&pk, &ic, &it->res, e);
}

/* The verified points of iterations 0..s->k that are ok, feasible and
 * not dominated by another of them: their minimised objectives into F
 * (malloc'd, m rows of n_obj) and (iteration, point) into it_idx / pt_idx
 * (malloc'd).  How many. */
static int verified_front(const struct seq *s, double **F, int **it_idx,
			  int **pt_idx)
{
	const struct opt_problem *o = s->p->opt;
	int nf = o->n_obj, tot = 0, m = 0, *keep;

	for (int k = 0; k <= s->k; k++)
		tot += s->res->iter[k].res.n_ver;
	*F = xmalloc(sizeof(double) * (tot + 1) * nf);
	*it_idx = xmalloc(sizeof(int) * (tot + 1));
	*pt_idx = xmalloc(sizeof(int) * (tot + 1));
	keep = xmalloc(sizeof(int) * (tot + 1));
	for (int k = 0; k <= s->k; k++) {
		const struct surr_result *r = &s->res->iter[k].res;
		for (int i = 0; i < r->n_ver; i++) {
			if (!r->ver[i].ok || !r->ver[i].feasible)
				continue;
			for (int q = 0; q < nf; q++)
				(*F)[(size_t)m * nf + q] = opt_sign(o, q) *
							   r->ver[i].raw[o->obj_metric[q]];
			(*it_idx)[m] = k;
			(*pt_idx)[m++] = i;
		}
	}
	front_filter(*F, m, nf, keep);
	tot = m;
	m = 0;
	for (int i = 0; i < tot; i++)
		if (keep[i]) {
			/* in order of the first objective, as a front is */
			int at = m;
			double f0 = (*F)[(size_t)i * nf], row[OPTIM_MAX_OBJ];
			int a = (*it_idx)[i], b = (*pt_idx)[i];
			memcpy(row, *F + (size_t)i * nf, sizeof(double) * nf);
			while (at > 0 && (*F)[(size_t)(at - 1) * nf] > f0) {
				memcpy(*F + (size_t)at * nf, *F + (size_t)(at - 1) * nf,
				       sizeof(double) * nf);
				(*it_idx)[at] = (*it_idx)[at - 1];
				(*pt_idx)[at] = (*pt_idx)[at - 1];
				at--;
			}
			memcpy(*F + (size_t)at * nf, row, sizeof(double) * nf);
			(*it_idx)[at] = a;
			(*pt_idx)[at] = b;
			m++;
		}
	free(keep);
	return m;
}

/* The hypervolume's reference, once: the problem's reference point, else
 * the nadir of the first iteration's verified front plus 10 % of its
 * span (per objective; 1 for a front of one value). */
static void front_reference(struct seq *s, const double *F, int m)
{
	const struct opt_problem *o = s->p->opt;

	for (int q = 0; q < o->n_obj; q++) {
		double lo = INFINITY, hi = -INFINITY, span;
		if (o->has_ref) {
			s->ref[q] = opt_sign(o, q) * o->ref[q];
			continue;
		}
		for (int i = 0; i < m; i++) {
			lo = fmin(lo, F[(size_t)i * o->n_obj + q]);
			hi = fmax(hi, F[(size_t)i * o->n_obj + q]);
		}
		span = m && hi > lo ? hi - lo : 1;
		s->ref[q] = m ? hi + 0.1 * span : 0;
	}
}

/* Several objectives: the iteration's "optimum" is the middle of the
 * box spanned by its verified front (its points that are kept) into x,
 * that span into span; the objective is the hypervolume of the front
 * verified so far (larger is better, so its negative is minimised).
 * Without a kept point, x stays the region's centre, span 0. */
static void front_value(struct seq *s, struct surr_iter *it, double *x,
			double *span)
{
	const struct surr_result *r = &it->res;
	int n = s->p->opt->n_var, m, *ii, *pi, have = 0;
	double *F, lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];

	for (int q = 0; q < n; q++) {
		lo[q] = INFINITY;
		hi[q] = -INFINITY;
	}
	for (int i = 0; i < r->n_ver; i++) {
		if (!r->ver_keep || !r->ver_keep[i])
			continue;
		have = 1;
		for (int q = 0; q < n; q++) {
			lo[q] = fmin(lo[q], r->ver[i].x[q]);
			hi[q] = fmax(hi[q], r->ver[i].x[q]);
		}
	}
	for (int q = 0; q < n; q++) {
		x[q] = have ? (lo[q] + hi[q]) / 2 : (it->lo[q] + it->hi[q]) / 2;
		span[q] = have ? hi[q] - lo[q] : 0;
	}
	m = verified_front(s, &F, &ii, &pi);
	if (s->k == 0)
		front_reference(s, F, m);
	it->violation = m ? 0 : INFINITY;
	it->objective = m ? -front_hypervolume(F, m, s->p->opt->n_obj, s->ref) : NAN;
	free(F);
	free(ii);
	free(pi);
}

/* The changes since the previous iteration; 1 when both are below 1 %
 * (the stop, said in res->stop). */
static int converged(struct seq *s, struct surr_iter *it, const double *x_prev,
		     const double *x)
{
	const struct opt_problem *o = s->p->opt;
	const struct surr_iter *pv;

	it->design_change = it->objective_change = NAN;
	if (s->k == 0)
		return 0;
	pv = &s->res->iter[s->k - 1];
	it->design_change = srsm_design_change(s->p->n_design ? s->p->n_design : o->n_var,
					       x_prev, x, o->lo, o->hi);
	it->objective_change = fabs(it->objective - pv->objective) /
			       fmax(fabs(pv->objective), 1e-300);
	if (!(it->design_change < 0.01 && it->objective_change < 0.01))
		return 0;
	snprintf(s->res->stop, sizeof(s->res->stop), "converged: the %s moved "
		 "%.3g %% of the box and the %s changed %.3g %%", s->front ?
		 "front's centre" : "design", 100 * it->design_change,
		 s->front ? "verified hypervolume" : "objective",
		 100 * it->objective_change);
	return 1;
}

/* One objective: the answer is the best iteration's verified optimum. */
static void finish_best(struct surr_result *res)
{
	const struct surr_iter *b = &res->iter[res->best_iter];

	res->has_opt = 1;
	res->r.has_best = 1;
	res->r.best = b->res.r.best;
	res->n_ver = 1;
	res->ver = xcalloc(1, sizeof(*res->ver));
	res->ver[0] = b->res.ver[0];
	memcpy(res->rel_pred_p, b->res.rel_pred_p, sizeof(res->rel_pred_p));
	memcpy(res->rel_p, b->res.rel_p, sizeof(res->rel_p));
	memcpy(res->rel_ci, b->res.rel_ci, sizeof(res->rel_ci));
	memcpy(res->rel_runs, b->res.rel_runs, sizeof(res->rel_runs));
	res->n_fit = b->res.n_fit;
	memcpy(res->fit_metric, b->res.fit_metric, sizeof(res->fit_metric));
	memcpy(res->fit_col, b->res.fit_col, sizeof(res->fit_col));
	memcpy(res->fit_over, b->res.fit_over, sizeof(res->fit_over));
	if (b->violation != 0)
		add_warning(res, "no verified run of any iteration is feasible: "
			    "'best' is the least infeasible");
}

/* Several objectives: the answer is the verified front of every
 * iteration filtered for dominance (r.front the points' predictions,
 * ver their runs, front_iter the iteration of each), its hypervolume. */
static void finish_front(struct seq *s)
{
	struct surr_result *res = s->res;
	int m, *ii, *pi, nf = s->p->opt->n_obj;
	double *F;

	s->k = res->n_iter - 1;
	m = verified_front(s, &F, &ii, &pi);
	res->has_opt = 1;
	res->r.has_front = 1;
	res->r.n_front = m;
	res->r.front = xcalloc(m ? m : 1, sizeof(*res->r.front));
	res->ver = xcalloc(m ? m : 1, sizeof(*res->ver));
	res->ver_keep = xcalloc(m ? m : 1, sizeof(int));
	res->front_iter = xcalloc(m ? m : 1, sizeof(int));
	for (int i = 0; i < m; i++) {
		const struct surr_result *r = &res->iter[ii[i]].res;
		res->r.front[i] = r->r.front[pi[i]];
		res->ver[i] = r->ver[pi[i]];
		res->ver_keep[i] = 1;
		res->front_iter[i] = ii[i];
	}
	res->n_ver = res->n_kept = m;
	memcpy(res->r.ref, s->ref, sizeof(s->ref));
	for (int q = 0; q < nf; q++)
		res->r.ref[q] *= opt_sign(s->p->opt, q);
	res->hv_verified = m ? front_hypervolume(F, m, nf, s->ref) : NAN;
	res->r.hypervolume = NAN;
	res->n_fit = res->iter[0].res.n_fit;
	memcpy(res->fit_metric, res->iter[0].res.fit_metric, sizeof(res->fit_metric));
	memcpy(res->fit_col, res->iter[0].res.fit_col, sizeof(res->fit_col));
	memcpy(res->fit_over, res->iter[0].res.fit_over, sizeof(res->fit_over));
	if (!m)
		add_warning(res, "no verified run of any iteration is feasible: "
			    "'front' is empty");
	free(F);
	free(ii);
	free(pi);
}

static void seq_init(struct seq *s, const struct surr_problem *p,
		     const struct study_ctx *c, struct surr_result *res)
{
	memset(res, 0, sizeof(*res));
	algo_result_init(&res->r);
	res->n = p->opt->n_var;
	res->nr = surr_raw_count(p->opt);
	res->best_doe = -1;
	res->resumed_at = -1;
	res->best_iter = -1;
	res->hv_verified = NAN;
	res->iter = xcalloc(p->iterations, sizeof(*res->iter));
	memset(s, 0, sizeof(*s));
	s->p = p;
	s->c = c;
	s->res = res;
	s->front = (p->opt->algo->flags & ALGO_FRONT) != 0;
	s->t0 = clock_mono_s();
	s->held = xcalloc(p->iterations, sizeof(*s->held));
	for (int i = 0; i < p->iterations; i++)
		strbuf_init(&s->held[i], 0);
	seq_load(s);
	snprintf(res->stop, sizeof(res->stop), "%d iterations", p->iterations);
}

/* The iterations: run, value, stop or move the region.  0 or -1. */
static int iterate(struct seq *s, struct err *e)
{
	const struct opt_problem *o = s->p->opt;
	/* the region moves over the design variables; scattered fields past
	 * them keep their whole range */
	int n = s->p->n_design ? s->p->n_design : o->n_var;
	double width[OPTIM_MAX_VAR], d[OPTIM_MAX_VAR] = {0}, x_prev[OPTIM_MAX_VAR];
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR], x[OPTIM_MAX_VAR];
	double span[OPTIM_MAX_VAR];
	struct srsm_opts so;

	srsm_opts_init(&so);
	memcpy(lo, o->lo, sizeof(lo));
	memcpy(hi, o->hi, sizeof(hi));
	for (int i = 0; i < n; i++) {
		width[i] = s->p->initial_range * (o->hi[i] - o->lo[i]);
		x_prev[i] = (o->lo[i] + o->hi[i]) / 2;
	}
	srsm_place(n, x_prev, width, o->lo, o->hi, lo, hi);
	for (s->k = 0; s->k < s->p->iterations; s->k++) {
		struct surr_iter *it = &s->res->iter[s->k];
		if (run_iteration(s, lo, hi, e))
			return -1;
		s->res->n_iter = s->k + 1;
		s->runs_before += it->res.evaluations;
		copy_warnings(s->res, &it->res, s->k);
		if (s->front) {
			front_value(s, it, x, span);
		} else {
			verified_value(o, it);
			reliability_value(s->p, it);
			memcpy(x, it->res.r.best.x, sizeof(x));
		}
		if (!s->front && (s->res->best_iter < 0 ||
				  better(it, &s->res->iter[s->res->best_iter])))
			s->res->best_iter = s->k;
		if (converged(s, it, x_prev, x))
			break;
		srsm_next(n, x_prev, x, width, d, o->lo, o->hi, &so, lo, hi, d, width);
		if (s->front) {
			/* the next region holds this iteration's front */
			for (int i = 0; i < n; i++)
				width[i] = fmin(fmax(width[i], span[i]), o->hi[i] - o->lo[i]);
			srsm_place(n, x, width, o->lo, o->hi, lo, hi);
		}
		memcpy(x_prev, x, sizeof(x_prev));
	}
	return 0;
}

int surr_seq_run(const struct surr_problem *p, const struct study_ctx *c,
		 struct surr_result *res, struct err *e)
{
	struct seq s;
	int rc;

	seq_init(&s, p, c, res);
	rc = iterate(&s, e);
	for (int i = 0; i < p->iterations; i++)
		strbuf_release(&s.held[i]);
	free(s.held);
	if (rc) {
		surr_result_release(res);
		return -1;
	}
	if (s.front)
		finish_front(&s);
	else
		finish_best(res);
	res->evaluations = s.runs_before;
	/* each iteration's own, which counts its earlier sessions too */
	for (int k = 0; k < res->n_iter; k++)
		res->wall_s += res->iter[k].res.wall_s;
	return 0;
}
