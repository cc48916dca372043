/*
 * This file contains the robustness study of robustness.h: the unit
 * sample (optim/uq.c) turned into scenarios, run in blocks over worker
 * threads with a checkpoint after each block, then the statistics, the
 * exceedance probabilities and the Sobol' indices.
 *
 * A checkpoint is: version, rows, metrics, inputs, method, seed, the
 * rows done, then each row's ok flag and metrics, the invalid count, the
 * first failure's row and reason, the runs and wall time so far.  The
 * sample is deterministic in the problem, so only the responses need
 * keeping.
 */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "robustness.h"
#include "../common/blob.h"
#include "../common/clock.h"

#define ROB_CHECKPOINT_VERSION 1

static long n_samples(const struct rob_problem *p)
{
	return p->method == UQ_SOBOL ? (long)p->samples * (p->n_in + 2)
				     : p->samples;
}

long rob_planned(const struct rob_problem *p)
{
	return p->on_surface ? p->surface_points : n_samples(p);
}

static int n_named(void)
{
	int n = 0;
	while (metric_names[n])
		n++;
	return n;
}

struct rob_run {
	const struct rob_problem *p;
	struct rob_result *res;
	const struct study_ctx *c;
	double *x;                       /* n_rows * d, the inputs' values */
	unsigned char *ok;               /* n_rows */
	int done;                        /* rows finished (a prefix) */
	int first_fail;                  /* row of first_failure, -1 */
	long runs_before;
	double t0, wall_before;
	atomic_int next;
	int end;
	pthread_mutex_t lock;
	/* an external solver: its binding and problem */
	struct opt_problem xs;
	struct optim_problem xp;
	struct ext_binding *xb;
};

struct rob_worker {
	struct rob_run *r;
	struct solver *sv;
	struct sim s;
	int invalid;
};

/* One row run by the external solver: its metrics (NAN where it gave
 * none); a failed run's reason is the solver's (rob_study_run). */
static void external_row(struct rob_worker *w, int k)
{
	struct rob_run *r = w->r;
	struct rob_result *res = r->res;
	double out[OPTIM_MAX_RAW], *raw = res->raw + (size_t)k * res->n_metrics;
	int ok = r->xp.eval(r->xp.ud, NULL, r->x + (size_t)k * r->p->n_in, out) == 0;

	for (int m = 0; m < res->n_metrics; m++)
		raw[m] = ok && out[m] != EXT_MISSING && isfinite(out[m]) ? out[m] : NAN;
	r->ok[k] = (unsigned char)ok;
}

/* The inputs as the solver's variables (bounds unlimited), the limits'
 * metrics as what it must give; the rows as its design ({index}). */
static int bind_external(struct rob_run *r, struct err *e)
{
	const struct rob_problem *p = r->p;
	struct opt_problem *s = &r->xs;

	memset(s, 0, sizeof(*s));
	s->base = p->base;
	s->algo = &algo_table[0];
	s->n_var = p->n_in;
	for (int i = 0; i < p->n_in; i++) {
		snprintf(s->var[i], sizeof(s->var[i]), "%s", p->in[i].field);
		s->lo[i] = -DBL_MAX;
		s->hi[i] = DBL_MAX;
	}
	s->n_con = p->n_lim;
	for (int j = 0; j < p->n_lim; j++) {
		s->con_metric[j] = p->lim[j].metric;
		s->con_min[j] = s->con_max[j] = NAN;
	}
	r->xb = ext_bind(&p->ext, s, &r->xp, e);
	if (!r->xb)
		return -1;
	ext_set_design(r->xb, r->x, r->res->n_rows);
	return 0;
}

/* The first failed row's reason, from the solver's record. */
static void external_failure(struct rob_run *r)
{
	int best = -1;
	const char *why = NULL;

	for (int k = 0; r->xb && k < ext_n_failed(r->xb); k++) {
		int i;
		const char *w;
		ext_failed(r->xb, k, &i, &w);
		if (i >= 0 && (best < 0 || i < best)) {
			best = i;
			why = w;
		}
	}
	if (best >= 0 && (r->first_fail < 0 || best < r->first_fail)) {
		char msg[600];
		snprintf(msg, sizeof(msg), "sample %d: %s", best, why);
		r->first_fail = best;
		free(r->res->first_failure);
		r->res->first_failure = xstrdup(msg);
	}
}

/* One row: the inputs set on a copy of the base scenario, the run, its
 * metrics. */
static void run_row(struct rob_worker *w, int k)
{
	struct rob_run *r = w->r;
	const struct rob_problem *p = r->p;
	struct rob_result *res = r->res;
	struct scenario sc = p->base;
	double *raw = res->raw + (size_t)k * res->n_metrics;
	struct err e;
	int rc = 0;

	if (r->xb) {
		external_row(w, k);
		return;
	}
	for (int i = 0; i < p->n_in && rc == 0; i++)
		rc = scenario_set(&sc, p->in[i].field, r->x[(size_t)k * p->n_in + i], &e);
	if (rc == 0)
		rc = sim_run(&sc, w->sv, &w->s, &e);
	if (rc) {
		for (int m = 0; m < res->n_metrics; m++)
			raw[m] = NAN;
		r->ok[k] = 0;
		pthread_mutex_lock(&r->lock);
		if (r->first_fail < 0 || k < r->first_fail) {
			r->first_fail = k;
			free(res->first_failure);
			res->first_failure = xstrdup(e.msg);
		}
		pthread_mutex_unlock(&r->lock);
		return;
	}
	for (int m = 0; m < res->n_metrics; m++)
		if (metric_get(&w->s.mx, metric_names[m], &raw[m]))
			raw[m] = NAN;
	r->ok[k] = 1;
	w->invalid += !w->s.val.valid;
}

static void *worker_main(void *ud)
{
	struct rob_worker *w = ud;
	int k;

	while ((k = atomic_fetch_add(&w->r->next, 1)) < w->r->end)
		run_row(w, k);
	return NULL;
}

static void save(struct rob_run *r)
{
	const struct rob_result *res = r->res;
	struct strbuf sb = STRBUF_INIT;

	if (!r->c->checkpoint)
		return;
	blob_put_i64(&sb, ROB_CHECKPOINT_VERSION);
	blob_put_i64(&sb, res->n_rows);
	blob_put_i64(&sb, res->n_metrics);
	blob_put_i64(&sb, r->p->n_in);
	blob_put_i64(&sb, r->p->method);
	blob_put_i64(&sb, (int64_t)r->p->seed);
	blob_put_i64(&sb, r->done);
	for (int k = 0; k < r->done; k++) {
		blob_put_i64(&sb, r->ok[k]);
		blob_put_f64s(&sb, res->raw + (size_t)k * res->n_metrics, res->n_metrics);
	}
	blob_put_i64(&sb, res->n_invalid);
	blob_put_i64(&sb, r->first_fail);
	blob_put_str(&sb, res->first_failure ? res->first_failure : "");
	blob_put_i64(&sb, r->runs_before + r->done - (res->resumed_at > 0 ? res->resumed_at : 0));
	blob_put_f64(&sb, r->wall_before + clock_mono_s() - r->t0);
	r->c->checkpoint(r->c->ud, sb.buf, sb.len);
	strbuf_release(&sb);
}

/* The rows a checkpoint of this study holds; one that does not fit is
 * ignored. */
static void load_resume(struct rob_run *r)
{
	struct rob_result *res = r->res;
	struct blob_reader br;
	char why[256];
	int k, ff;

	if (!r->c->resume)
		return;
	blob_reader_init(&br, r->c->resume, r->c->resume_len);
	if (blob_get_i64(&br) != ROB_CHECKPOINT_VERSION ||
	    blob_get_i64(&br) != res->n_rows || blob_get_i64(&br) != res->n_metrics ||
	    blob_get_i64(&br) != r->p->n_in || blob_get_i64(&br) != r->p->method ||
	    blob_get_i64(&br) != (int64_t)r->p->seed)
		return;
	k = (int)blob_get_i64(&br);
	if (!blob_ok(&br) || k < 0 || k > res->n_rows)
		return;
	for (int i = 0; i < k; i++) {
		r->ok[i] = (unsigned char)blob_get_i64(&br);
		blob_get_f64s(&br, res->raw + (size_t)i * res->n_metrics, res->n_metrics);
	}
	res->n_invalid = (int)blob_get_i64(&br);
	ff = (int)blob_get_i64(&br);
	blob_get_str(&br, why, sizeof(why));
	r->runs_before = (long)blob_get_i64(&br);
	r->wall_before = blob_get_f64(&br);
	if (!blob_ok(&br)) {
		res->n_invalid = 0;
		r->runs_before = 0;
		r->wall_before = 0;
		return;
	}
	if (ff >= 0) {
		r->first_fail = ff;
		res->first_failure = xstrdup(why);
	}
	r->done = k;
	res->resumed_at = k;
}

static void report(const struct rob_run *r)
{
	struct study_progress pr = {.done = r->runs_before + r->done -
				    (r->res->resumed_at > 0 ? r->res->resumed_at : 0),
				    .planned = rob_planned(r->p), .n_stages = 1,
				    .eta_s = -1};

	pr.elapsed_s = r->wall_before + clock_mono_s() - r->t0;
	if (pr.done < r->done)
		pr.done = r->done;
	study_report(r->c, &pr);
}

/* Rows [done, end) over the workers. */
static void run_block(struct rob_run *r, int end, int workers)
{
	pthread_t th[64];
	struct rob_worker w[64];

	atomic_store(&r->next, r->done);
	r->end = end;
	for (int t = 0; t < workers; t++) {
		w[t].r = r;
		w[t].sv = solver_new();
		w[t].invalid = 0;
		sim_init(&w[t].s);
	}
	for (int t = 1; t < workers; t++)
		if (pthread_create(&th[t], NULL, worker_main, &w[t]))
			abort();
	worker_main(&w[0]);
	for (int t = 1; t < workers; t++)
		pthread_join(th[t], NULL);
	for (int t = 0; t < workers; t++) {
		r->res->n_invalid += w[t].invalid;
		sim_release(&w[t].s);
		solver_free(w[t].sv);
	}
	r->done = end;
}

/* The sample in unit coordinates: N rows, or the Saltelli design. */
static void make_sample(const struct rob_problem *p, double *x)
{
	int d = p->n_in, N = p->samples;

	if (p->method != UQ_SOBOL) {
		uq_sample(p->method, d, N, p->seed, x);
		return;
	}
	double *p2 = xmalloc(sizeof(double) * (size_t)N * 2 * d);
	uq_sample(UQ_SOBOL, 2 * d, N, p->seed, p2);
	uq_saltelli_design(d, N, p2, x);
	free(p2);
}

/* Unit coordinates into the inputs' values, in place. */
static void to_values(const struct rob_problem *p, long rows, double *x)
{
	for (long k = 0; k < rows; k++)
		for (int i = 0; i < p->n_in; i++)
			x[k * p->n_in + i] = uq_dist_quantile(&p->in[i].d, x[k * p->n_in + i]);
}

/* The box a surface is fitted over: each input's 0.1 % and 99.9 %
 * quantiles (a uniform's bounds). */
static void surface_box(const struct rob_problem *p, double *lo, double *hi)
{
	for (int i = 0; i < p->n_in; i++) {
		const struct uq_dist *d = &p->in[i].d;
		lo[i] = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 0 : 0.001);
		hi[i] = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 1 : 0.999);
	}
}

static void add_warn(struct rob_result *res, const char *msg)
{
	res->warn = realloc(res->warn, sizeof(char *) * (res->n_warn + 1));
	if (!res->warn)
		abort();
	res->warn[res->n_warn++] = xstrdup(msg);
}

/* The statistics of raw (rows * n_metrics, NAN failed). */
static void summarise(const struct rob_problem *p, struct rob_result *res,
		      const double *raw, int rows)
{
	int nm = res->n_metrics, d = p->n_in;
	int ns = p->method == UQ_SOBOL ? 2 * p->samples : rows;
	double *y = xmalloc(sizeof(double) * rows);

	res->stats = xcalloc(nm, sizeof(*res->stats));
	for (int m = 0; m < nm; m++) {
		for (int k = 0; k < rows; k++)
			y[k] = raw[(size_t)k * nm + m];
		uq_stats(y, ns, &res->stats[m]);
	}
	for (int l = 0; l < p->n_lim; l++) {
		for (int k = 0; k < ns; k++)
			y[k] = raw[(size_t)k * nm + p->lim[l].metric];
		res->prob[l].n = uq_exceedance(y, ns, p->lim[l].max, &res->prob[l].p,
					       res->prob[l].ci);
	}
	if (p->method == UQ_SOBOL) {
		res->has_sobol = 1;
		res->sobol = xcalloc((size_t)nm * d, sizeof(*res->sobol));
		for (int m = 0; m < nm; m++) {
			for (int k = 0; k < rows; k++)
				y[k] = raw[(size_t)k * nm + m];
			res->sobol_rows = uq_sobol_indices(d, p->samples, y, ROB_BOOTSTRAP,
							   p->seed, res->sobol + (size_t)m * d);
		}
	}
	free(y);
}

/* On a surface: one per metric over the design rows that ran, asked at
 * the samples; the statistics are theirs. */
static void summarise_surface(const struct rob_run *r, const double *lo,
			      const double *hi)
{
	const struct rob_problem *p = r->p;
	struct rob_result *res = r->res;
	int nm = res->n_metrics, d = p->n_in, m_ok = 0;
	long ns = n_samples(p);
	double *u = xmalloc(sizeof(double) * res->n_rows * d);
	double *y = xmalloc(sizeof(double) * res->n_rows);
	double *xs = xmalloc(sizeof(double) * ns * d), *us = xmalloc(sizeof(double) * ns * d);
	double *pr = xmalloc(sizeof(double) * ns * nm);
	int *far = xcalloc(ns, sizeof(int));
	char msg[512];

	for (int k = 0; k < res->n_rows; k++)
		if (r->ok[k])
			doe_encode(d, 1, lo, hi, r->x + (size_t)k * d, u + (size_t)m_ok++ * d);
	make_sample(p, xs);
	to_values(p, ns, xs);
	doe_encode(d, (int)ns, lo, hi, xs, us);
	res->n_samples = (int)ns;
	res->fit_kind = xmalloc(sizeof(int) * nm);
	res->fit_r2_pred = xmalloc(sizeof(double) * nm);
	for (int m = 0; m < nm; m++) {
		struct surface sf;
		struct surf_opts so;
		struct err e;
		int c = 0, n_out = 0;
		for (int k = 0; k < res->n_rows; k++)
			if (r->ok[k])
				y[c++] = res->raw[(size_t)k * nm + m];
		surf_opts_init(&so);
		so.seed = p->seed;
		metric_range(metric_names[m], &so.lo, &so.hi);
		res->fit_kind[m] = -1;
		res->fit_r2_pred[m] = NAN;
		if (surf_fit(p->surface, d, c, u, y, &so, &sf, &e)) {
			for (long k = 0; k < ns; k++)
				pr[k * nm + m] = NAN;
			surf_release(&sf);
			continue;
		}
		res->fit_kind[m] = sf.kind;
		res->fit_r2_pred[m] = sf.r2_pred;
		for (long k = 0; k < ns; k++) {
			double v = surf_predict(&sf, us + k * d, NULL);
			unsigned fl = surf_trust(&sf, us + k * d, v, NAN);
			pr[k * nm + m] = v;
			n_out += !!(fl & SURF_OUT_OF_RANGE);
			if (m == 0)
				far[k] = !!(fl & SURF_FAR);
		}
		if (n_out) {
			snprintf(msg, sizeof(msg), "'%s': the surface predicts outside the "
				 "metric's physical range at %d of %ld samples",
				 metric_names[m], n_out, ns);
			add_warn(res, msg);
		}
		surf_release(&sf);
	}
	{
		int nf = 0;
		for (long k = 0; k < ns; k++)
			nf += far[k];
		if (nf) {
			snprintf(msg, sizeof(msg), "%d of %ld samples lie far from the "
				 "surface's design (the inputs' 0.1 %%..99.9 %% box): "
				 "extrapolated", nf, ns);
			add_warn(res, msg);
		}
	}
	summarise(p, res, pr, (int)ns);
	free(u);
	free(y);
	free(us);
	free(far);
	/* the samples on the surface, for sample_metrics (api/robustness.c) */
	if (p->n_keep) {
		res->surf_x = xs;
		res->surf_y = pr;
	} else {
		free(xs);
		free(pr);
	}
}

void *rob_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e)
{
	const struct rob_problem *p = problem;
	struct rob_result *res = xcalloc(1, sizeof *res);
	struct rob_run r;
	int workers = c->workers > 0 ? c->workers : 1, block;
	double lo[ROB_MAX_INPUTS], hi[ROB_MAX_INPUTS];

	if (workers > 64)
		workers = 64;
	memset(&r, 0, sizeof(r));
	r.p = p;
	r.res = res;
	r.c = c;
	r.first_fail = -1;
	r.t0 = clock_mono_s();
	pthread_mutex_init(&r.lock, NULL);
	res->n_rows = (int)rob_planned(p);
	res->n_metrics = n_named();
	res->resumed_at = -1;
	res->raw = xmalloc(sizeof(double) * (size_t)res->n_rows * res->n_metrics);
	r.x = xmalloc(sizeof(double) * (size_t)res->n_rows * (p->n_in ? p->n_in : 1));
	r.ok = xcalloc(res->n_rows, 1);
	if (p->on_surface) {
		doe_latin_hypercube(p->n_in, res->n_rows, p->seed, 20000, r.x);
		surface_box(p, lo, hi);
		doe_decode(p->n_in, res->n_rows, lo, hi, r.x, r.x);
	} else {
		make_sample(p, r.x);
		to_values(p, res->n_rows, r.x);
	}
	load_resume(&r);
	if (p->has_ext) {
		if (bind_external(&r, e)) {
			free(r.x);
			free(r.ok);
			pthread_mutex_destroy(&r.lock);
			rob_result_free(res);
			return NULL;
		}
		workers = p->ext.parallel;
	}
	block = 32 * workers > 256 ? 32 * workers : 256;
	while (r.done < res->n_rows) {
		int end = r.done + block < res->n_rows ? r.done + block : res->n_rows;
		if (study_cancelled(c)) {
			err_set(e, ERR_CANCELLED, "robustness study cancelled after "
				"%d of %d runs", r.done, res->n_rows);
			ext_binding_free(r.xb);
			free(r.x);
			free(r.ok);
			pthread_mutex_destroy(&r.lock);
			rob_result_free(res);
			return NULL;
		}
		run_block(&r, end, workers);
		save(&r);
		report(&r);
	}
	for (int k = 0; k < res->n_rows; k++)
		res->n_failed += !r.ok[k];
	external_failure(&r);
	ext_binding_free(r.xb);
	if (p->on_surface)
		summarise_surface(&r, lo, hi);
	else
		summarise(p, res, res->raw, res->n_rows);
	res->evaluations = r.runs_before + r.done -
			   (res->resumed_at > 0 ? res->resumed_at : 0);
	res->wall_s = r.wall_before + clock_mono_s() - r.t0;
	if (p->on_surface)
		free(r.x);
	else
		res->x = r.x;
	free(r.ok);
	pthread_mutex_destroy(&r.lock);
	return res;
}

void rob_result_free(struct rob_result *r)
{
	if (!r)
		return;
	free(r->raw);
	free(r->x);
	free(r->first_failure);
	free(r->stats);
	free(r->sobol);
	free(r->fit_kind);
	free(r->fit_r2_pred);
	free(r->surf_x);
	free(r->surf_y);
	for (int k = 0; k < r->n_warn; k++)
		free(r->warn[k]);
	free(r->warn);
	free(r);
}
