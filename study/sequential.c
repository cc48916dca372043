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
#include "../optim/srsm.h"

#define SEQ_CHECKPOINT_VERSION 1

struct seq {
	const struct surr_problem *p;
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

static void copy_warnings(struct surr_result *res, const struct surr_result *it, int k)
{
	for (int i = 0; i < it->n_warn; i++) {
		char buf[600];
		snprintf(buf, sizeof(buf), "iteration %d: %s", k + 1, it->warn[i]);
		res->warn = realloc(res->warn, sizeof(char *) * (res->n_warn + 1));
		if (!res->warn)
			abort();
		res->warn[res->n_warn++] = xstrdup(buf);
	}
}

int surr_seq_run(const struct surr_problem *p, const struct study_ctx *c,
		 struct surr_result *res, struct err *e)
{
	const struct opt_problem *o = p->opt;
	int n = o->n_var, rc = 0;
	double width[OPTIM_MAX_VAR], d[OPTIM_MAX_VAR] = {0}, x_prev[OPTIM_MAX_VAR];
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];
	struct srsm_opts so;
	struct seq s;

	memset(res, 0, sizeof(*res));
	algo_result_init(&res->r);
	res->n = n;
	res->nr = surr_n_raw();
	res->best_doe = -1;
	res->resumed_at = -1;
	res->best_iter = -1;
	res->hv_verified = NAN;
	res->iter = xcalloc(p->iterations, sizeof(*res->iter));
	memset(&s, 0, sizeof(s));
	s.p = p;
	s.c = c;
	s.res = res;
	s.t0 = clock_mono_s();
	s.held = xcalloc(p->iterations, sizeof(*s.held));
	for (int i = 0; i < p->iterations; i++)
		strbuf_init(&s.held[i], 0);
	seq_load(&s);
	srsm_opts_init(&so);
	for (int i = 0; i < n; i++) {
		width[i] = p->initial_range * (o->hi[i] - o->lo[i]);
		x_prev[i] = (o->lo[i] + o->hi[i]) / 2;
	}
	srsm_place(n, x_prev, width, o->lo, o->hi, lo, hi);
	snprintf(res->stop, sizeof(res->stop), "%d iterations", p->iterations);
	for (s.k = 0; s.k < p->iterations; s.k++) {
		struct surr_iter *it = &res->iter[s.k];
		struct opt_problem ok = *o;
		struct surr_problem pk = *p;
		struct study_ctx ic = *c;
		const double *x;
		memcpy(ok.lo, lo, sizeof(lo));
		memcpy(ok.hi, hi, sizeof(hi));
		memcpy(it->lo, lo, sizeof(lo));
		memcpy(it->hi, hi, sizeof(hi));
		pk.opt = &ok;
		pk.sequential = 0;
		pk.remote = NULL;
		pk.sp.verify = 1;
		ic.progress = it_progress;
		ic.cancelled = it_cancelled;
		ic.checkpoint = it_checkpoint;
		ic.ud = &s;
		ic.resume = s.k < s.n_held ? s.held[s.k].buf : NULL;
		ic.resume_len = s.k < s.n_held ? s.held[s.k].len : 0;
		if ((rc = surr_run(&pk, &ic, &it->res, e)) != 0)
			break;
		res->n_iter = s.k + 1;
		s.runs_before += it->res.evaluations;
		verified_value(o, it);
		reliability_value(p, it);
		copy_warnings(res, &it->res, s.k);
		x = it->res.r.best.x;
		it->design_change = it->objective_change = NAN;
		if (s.k > 0) {
			const struct surr_iter *pv = &res->iter[s.k - 1];
			it->design_change = srsm_design_change(n, x_prev, x, o->lo, o->hi);
			it->objective_change = fabs(it->objective - pv->objective) /
					       fmax(fabs(pv->objective), 1e-300);
		}
		if (res->best_iter < 0 || better(it, &res->iter[res->best_iter]))
			res->best_iter = s.k;
		if (s.k > 0 && it->design_change < 0.01 && it->objective_change < 0.01) {
			snprintf(res->stop, sizeof(res->stop), "converged: the design moved "
				 "%.3g %% of the box and the objective changed %.3g %%",
				 100 * it->design_change, 100 * it->objective_change);
			break;
		}
		srsm_next(n, x_prev, x, width, d, o->lo, o->hi, &so, lo, hi, d, width);
		memcpy(x_prev, x, sizeof(x_prev));
	}
	for (int i = 0; i < p->iterations; i++)
		strbuf_release(&s.held[i]);
	free(s.held);
	if (rc) {
		surr_result_release(res);
		return -1;
	}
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
		if (b->violation != 0) {
			res->warn = realloc(res->warn, sizeof(char *) * (res->n_warn + 1));
			if (!res->warn)
				abort();
			res->warn[res->n_warn++] = xstrdup("no verified run of any iteration "
							   "is feasible: 'best' is the least "
							   "infeasible");
		}
	}
	res->evaluations = s.runs_before;
	/* each iteration's own, which counts its earlier sessions too */
	for (int k = 0; k < res->n_iter; k++)
		res->wall_s += res->iter[k].res.wall_s;
	return 0;
}
