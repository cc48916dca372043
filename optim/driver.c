/*
 * This file contains what the optimisers' drivers share (algo.h): points
 * read from the evaluator's cache, checkpoint states (a phase name, the
 * counters, a population, the cache), and a result as checkpoint bytes.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../common/err.h"
#include "algo.h"

void algo_point_of(struct optim_eval *ev, const double *x, double cv,
		   struct algo_point *pt)
{
	const struct optim_problem *p = optim_eval_problem(ev);

	memset(pt, 0, sizeof(*pt));
	memcpy(pt->x, x, p->n_var * sizeof(double));
	if (!optim_eval_lookup(ev, x, pt->raw, &pt->ok) || !pt->ok) {
		pt->ok = 0;
		memset(pt->raw, 0, sizeof(pt->raw));
	}
	pt->feasible = cv <= 0;
}

void algo_state_begin(struct strbuf *sb, struct optim_eval *ev,
		      const char *phase)
{
	blob_put_str(sb, phase);
	blob_put_i64(sb, optim_eval_requested(ev));
	blob_put_i64(sb, optim_eval_computed(ev));
}

int algo_state_resume(const struct algo_host *h, const char *phase,
		      struct blob_reader *br, long *req, long *comp)
{
	char got[32];

	if (!h->resume)
		return 0;
	blob_reader_init(br, h->resume, h->resume_len);
	blob_get_str(br, got, sizeof(got));
	*req = (long)blob_get_i64(br);
	*comp = (long)blob_get_i64(br);
	return blob_ok(br) && strcmp(got, phase) == 0;
}

void algo_put_population(struct strbuf *sb, struct optim_eval *ev,
			 const double *x, int n)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	double raw[OPTIM_MAX_RAW];

	blob_put_i64(sb, n);
	for (int i = 0; i < n; i++) {
		const double *xi = x + (size_t)i * p->n_var;
		int ok = 0;
		if (!optim_eval_lookup(ev, xi, raw, &ok))
			ok = 0;
		if (!ok)
			memset(raw, 0, sizeof(raw));
		blob_put_f64s(sb, xi, p->n_var);
		blob_put_f64s(sb, raw, p->n_raw);
		blob_put_i64(sb, ok);
	}
}

double *algo_get_population(struct blob_reader *br, struct optim_eval *ev,
			    int n)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	double raw[OPTIM_MAX_RAW], *x;
	int *ok;

	if (blob_get_i64(br) != n || !blob_ok(br))
		return NULL;
	x = xmalloc((size_t)n * p->n_var * sizeof(double));
	ok = xmalloc((size_t)n * sizeof(int));
	/* read it all before seeding: a short state seeds nothing */
	double *rw = xmalloc((size_t)n * p->n_raw * sizeof(double));
	for (int i = 0; i < n; i++) {
		blob_get_f64s(br, x + (size_t)i * p->n_var, p->n_var);
		blob_get_f64s(br, rw + (size_t)i * p->n_raw, p->n_raw);
		ok[i] = blob_get_i64(br) != 0;
	}
	if (!blob_ok(br)) {
		free(x);
		x = NULL;
	}
	for (int i = 0; x && i < n; i++) {
		memcpy(raw, rw + (size_t)i * p->n_raw, p->n_raw * sizeof(double));
		optim_eval_seed(ev, x + (size_t)i * p->n_var, raw, ok[i]);
	}
	free(rw);
	free(ok);
	return x;
}

void algo_put_cache(struct strbuf *sb, struct optim_eval *ev)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	int n = optim_eval_n_cached(ev);

	blob_put_i64(sb, n);
	for (int k = 0; k < n; k++) {
		const double *x, *raw;
		int ok;
		optim_eval_cached(ev, k, &x, &raw, &ok);
		blob_put_f64s(sb, x, p->n_var);
		blob_put_f64s(sb, raw, p->n_raw);
		blob_put_i64(sb, ok);
	}
}

int algo_get_cache(struct blob_reader *br, struct optim_eval *ev)
{
	const struct optim_problem *p = optim_eval_problem(ev);
	size_t row = (size_t)(p->n_var + p->n_raw + 1) * 8;
	int64_t n = blob_get_i64(br);
	size_t start;

	if (!blob_ok(br) || n < 0 || (size_t)n > (br->len - br->off) / row)
		return -1;
	/* the rows are all there (checked above): read them straight in */
	start = br->off;
	for (int64_t k = 0; k < n; k++) {
		double x[OPTIM_MAX_VAR], raw[OPTIM_MAX_RAW];
		blob_get_f64s(br, x, p->n_var);
		blob_get_f64s(br, raw, p->n_raw);
		optim_eval_seed(ev, x, raw, blob_get_i64(br) != 0);
	}
	assert(blob_ok(br) && br->off == start + (size_t)n * row);
	return 0;
}

void algo_result_init(struct algo_result *r)
{
	memset(r, 0, sizeof(*r));
	r->generations = -1;
}

void algo_result_release(struct algo_result *r)
{
	free(r->front);
	free(r->starts);
	algo_result_init(r);
}

static void put_point(struct strbuf *sb, const struct algo_point *pt, int nv,
		      int nr)
{
	blob_put_f64s(sb, pt->x, nv);
	blob_put_f64s(sb, pt->raw, nr);
	blob_put_i64(sb, pt->ok);
	blob_put_i64(sb, pt->feasible);
}

static void get_point(struct blob_reader *br, struct algo_point *pt, int nv,
		      int nr)
{
	memset(pt, 0, sizeof(*pt));
	blob_get_f64s(br, pt->x, nv);
	blob_get_f64s(br, pt->raw, nr);
	pt->ok = blob_get_i64(br) != 0;
	pt->feasible = blob_get_i64(br) != 0;
}

static void put_start(struct strbuf *sb, const struct algo_start *s, int nv)
{
	blob_put_f64s(sb, s->x0, nv);
	blob_put_f64s(sb, s->x, nv);
	blob_put_f64(sb, s->objective);
	blob_put_i64(sb, s->feasible);
	blob_put_str(sb, s->status);
	blob_put_i64(sb, s->iterations);
}

static void get_start(struct blob_reader *br, struct algo_start *s, int nv)
{
	memset(s, 0, sizeof(*s));
	blob_get_f64s(br, s->x0, nv);
	blob_get_f64s(br, s->x, nv);
	s->objective = blob_get_f64(br);
	s->feasible = blob_get_i64(br) != 0;
	blob_get_str(br, s->status, sizeof(s->status));
	s->iterations = (int)blob_get_i64(br);
}

void algo_result_put(struct strbuf *sb, const struct algo_result *r, int nv,
		     int nr)
{
	blob_put_i64(sb, r->has_best);
	put_point(sb, &r->best, nv, nr);
	blob_put_i64(sb, r->has_front);
	blob_put_i64(sb, r->n_front);
	for (int i = 0; i < r->n_front; i++)
		put_point(sb, &r->front[i], nv, nr);
	blob_put_f64(sb, r->hypervolume);
	blob_put_f64s(sb, r->ref, OPTIM_MAX_OBJ);
	blob_put_i64(sb, r->n_starts);
	for (int i = 0; i < r->n_starts; i++)
		put_start(sb, &r->starts[i], nv);
	blob_put_i64(sb, r->generations);
	blob_put_str(sb, r->stop);
	blob_put_i64(sb, r->has_polish);
	put_point(sb, &r->ga_best, nv, nr);
	put_start(sb, &r->polish, nv);
	blob_put_i64(sb, r->n_scales);
	blob_put_f64s(sb, r->scales, OPTIM_MAX_OBJ);
	blob_put_i64(sb, r->hv_monte_carlo);
}

/* A count read from a state: -1 when it cannot be one (the state is then
 * bad), so a corrupt length never allocates. */
static int get_count(struct blob_reader *br, int max)
{
	int64_t n = blob_get_i64(br);
	if (!blob_ok(br) || n < 0 || n > max) {
		br->bad = 1;
		return -1;
	}
	return (int)n;
}

int algo_result_get(struct blob_reader *br, struct algo_result *r, int nv,
		    int nr)
{
	int n;

	algo_result_init(r);
	r->has_best = blob_get_i64(br) != 0;
	get_point(br, &r->best, nv, nr);
	r->has_front = blob_get_i64(br) != 0;
	if ((n = get_count(br, (int)(br->len / 8))) < 0)
		return -1;
	r->n_front = n;
	r->front = xcalloc(n ? n : 1, sizeof(*r->front));
	for (int i = 0; i < n; i++)
		get_point(br, &r->front[i], nv, nr);
	r->hypervolume = blob_get_f64(br);
	blob_get_f64s(br, r->ref, OPTIM_MAX_OBJ);
	if ((n = get_count(br, (int)(br->len / 8))) < 0) {
		algo_result_release(r);
		return -1;
	}
	r->n_starts = n;
	r->starts = xcalloc(n ? n : 1, sizeof(*r->starts));
	for (int i = 0; i < n; i++)
		get_start(br, &r->starts[i], nv);
	r->generations = (int)blob_get_i64(br);
	blob_get_str(br, r->stop, sizeof(r->stop));
	r->has_polish = blob_get_i64(br) != 0;
	get_point(br, &r->ga_best, nv, nr);
	get_start(br, &r->polish, nv);
	r->n_scales = (int)blob_get_i64(br);
	blob_get_f64s(br, r->scales, OPTIM_MAX_OBJ);
	r->hv_monte_carlo = blob_get_i64(br) != 0;
	if (!blob_ok(br) || r->n_scales < 0 || r->n_scales > OPTIM_MAX_OBJ) {
		algo_result_release(r);
		return -1;
	}
	return 0;
}

void algo_archive_init(struct algo_archive *a, int max, double d)
{
	memset(a, 0, sizeof(*a));
	a->max = max < 1 ? 1 : max > ALGO_ARCHIVE_MAX ? ALGO_ARCHIVE_MAX : max;
	a->d = d;
}

static double unit_dist(const struct optim_problem *p, const double *x,
			const double *y)
{
	double s = 0;
	for (int i = 0; i < p->n_var; i++) {
		double w = p->hi[i] - p->lo[i];
		double t = w > 0 ? (x[i] - y[i]) / w : 0;
		s += t * t;
	}
	return sqrt(s);
}

void algo_archive_offer(struct algo_archive *a, const struct optim_problem *p,
			const double *x, double f, double cv)
{
	int slot = -1, worst = 0;

	if (f >= OPTIM_FAILED)
		return;
	for (int i = 0; i < a->n; i++) {
		if (slot < 0 && unit_dist(p, x, a->x[i]) < a->d)
			slot = i;
		if (optim_better(a->f[i], a->cv[i], a->f[worst], a->cv[worst]) > 0)
			worst = i;
	}
	if (slot < 0 && a->n < a->max) {
		slot = a->n++;
	} else {
		if (slot < 0)
			slot = worst;
		if (optim_better(f, cv, a->f[slot], a->cv[slot]) >= 0)
			return;
	}
	memcpy(a->x[slot], x, p->n_var * sizeof(double));
	a->f[slot] = f;
	a->cv[slot] = cv;
}

void algo_archive_order(const struct algo_archive *a, int *order)
{
	for (int i = 0; i < a->n; i++)
		order[i] = i;
	/* insertion sort: at most ALGO_ARCHIVE_MAX members; ties by slot */
	for (int i = 1; i < a->n; i++)
		for (int j = i; j > 0 && optim_better(a->f[order[j]], a->cv[order[j]],
						      a->f[order[j - 1]],
						      a->cv[order[j - 1]]) < 0; j--) {
			int t = order[j];
			order[j] = order[j - 1];
			order[j - 1] = t;
		}
}

void algo_archive_put(struct strbuf *sb, const struct algo_archive *a, int nv)
{
	blob_put_i64(sb, a->n);
	for (int i = 0; i < a->n; i++) {
		blob_put_f64s(sb, a->x[i], nv);
		blob_put_f64(sb, a->f[i]);
		blob_put_f64(sb, a->cv[i]);
	}
}

int algo_archive_get(struct blob_reader *br, struct algo_archive *a, int nv)
{
	int64_t n = blob_get_i64(br);

	if (!blob_ok(br) || n < 0 || n > a->max)
		return -1;
	for (int i = 0; i < n; i++) {
		blob_get_f64s(br, a->x[i], nv);
		a->f[i] = blob_get_f64(br);
		a->cv[i] = blob_get_f64(br);
	}
	if (!blob_ok(br))
		return -1;
	a->n = (int)n;
	return 0;
}

int algo_improves(double f, double cv, double ref_f, double ref_cv, double tol)
{
	if (ref_cv > 0)
		return cv < ref_cv - tol * (ref_cv > 1 ? ref_cv : 1);
	return cv <= 0 && ref_f - f > tol * (fabs(ref_f) > 1 ? fabs(ref_f) : 1);
}

void algo_put_stall(struct strbuf *sb, int gen, int stall, double ref_f, double ref_cv)
{
	blob_put_i64(sb, gen);
	blob_put_i64(sb, stall);
	blob_put_f64(sb, ref_f);
	blob_put_f64(sb, ref_cv);
}

void algo_get_stall(struct blob_reader *br, int *gen, int *stall, double *ref_f,
		    double *ref_cv)
{
	*gen = (int)blob_get_i64(br);
	*stall = (int)blob_get_i64(br);
	*ref_f = blob_get_f64(br);
	*ref_cv = blob_get_f64(br);
}

int algo_best_index(const double *f, const double *cv, int n)
{
	int b = 0;
	for (int i = 1; i < n; i++)
		if (optim_better(f[i], cv[i], f[b], cv[b]) < 0)
			b = i;
	return b;
}
