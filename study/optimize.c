/*
 * This file contains the optimisation study (optimize.h): the binding of
 * a scenario to an optim/ problem (variables set with scenario_set on a
 * copy of the base scenario at the speed, raw outputs = every scalar
 * metric of metric_names[]), the run per speed dispatched from the
 * optimiser table, progress, cancellation, and checkpoints.
 *
 * A checkpoint is: version, problem sizes, the index of the speed in
 * progress, the results of the speeds already solved, the counters and
 * wall time so far, then the algorithm's own state (its phase name first,
 * see optim/algo.h), which a resumed run hands back to the driver.
 */
#include <assert.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "optimize.h"
#include "../common/blob.h"
#include "../common/clock.h"

/* 2: a solved speed also says whether its hypervolume is a Monte Carlo
 * estimate (algo_result.hv_monte_carlo) */
#define OPT_CHECKPOINT_VERSION 3  /* 3: raw outputs carry the validity */

static int n_metrics(void)
{
	int n = 0;
	while (metric_names[n])
		n++;
	return n;
}

void opt_problem_init(struct opt_problem *p)
{
	memset(p, 0, sizeof(*p));
	scenario_init(&p->base);
	p->require_valid = 1;
}

int opt_metric_written(const struct opt_problem *p, int k)
{
	if (p->metrics.n == 0)
		return 1;
	for (int i = 0; i < p->n_obj; i++)
		if (p->obj_metric[i] == k)
			return 1;
	for (int j = 0; j < p->n_con; j++)
		if (p->con_metric[j] == k)
			return 1;
	int t = (int)(metric_find(metric_names[k]) - metric_table);
	for (int i = 0; i < p->metrics.n; i++)
		if (p->metrics.idx[i] == t)
			return 1;
	return 0;
}

unsigned opt_metrics_skip(const struct opt_problem *p)
{
	unsigned need = 0;

	if (p->metrics.n == 0)
		return 0;
	for (int k = 0; metric_names[k]; k++)
		if (opt_metric_written(p, k))
			need |= metric_part(metric_find(metric_names[k]));
	return METRICS_ALL & ~need;
}

unsigned opt_search_skip(const struct opt_problem *p)
{
	unsigned need = 0;

	for (int i = 0; i < p->n_obj; i++)
		need |= metric_part(metric_find(metric_names[p->obj_metric[i]]));
	for (int j = 0; j < p->n_con; j++)
		need |= metric_part(metric_find(metric_names[p->con_metric[j]]));
	return METRICS_ALL & ~need;
}

int opt_metric_searched(const struct opt_problem *p, int k)
{
	return opt_metric_written(p, k) &&
	       !(metric_part(metric_find(metric_names[k])) & opt_search_skip(p));
}

int opt_sign(const struct opt_problem *p, int i)
{
	return (p->obj_max[i] ? -1 : 1) * (p->anti ? -1 : 1);
}

static void algo_opts_of(const struct opt_problem *s, int speed_index,
			 struct algo_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->pop = s->pop;
	o->gens = s->gens;
	o->starts = s->starts;
	o->max_iter = s->max_iter;
	o->local = s->local_method;
	o->stall = s->stall;
	o->tol = s->tol;
	o->cx = s->cx;
	o->seed = (uint64_t)s->seed;
	o->stream = (uint64_t)speed_index;
	o->has_ref = s->has_ref;
	memcpy(o->ref, s->ref, sizeof(o->ref));
	o->hv_exact_max = s->hv_exact_max;
}

/* Planned evaluations of one speed. */
static long speed_cost(const struct opt_problem *p)
{
	struct algo_opts o;

	algo_opts_of(p, 0, &o);
	return p->algo->cost(&o, p->n_var);
}

/* The stages of a run: each speed, then (a smooth schedule) each speed
 * but the first again, penalised. */
static int n_stages(const struct opt_problem *p)
{
	int n = p->n_speed > 0 ? p->n_speed : 1;
	return p->smoothing > 0 && n > 1 ? 2 * n - 1 : n;
}

long opt_runs_per_point(const struct opt_problem *s)
{
	long c = s->n_case > 0 ? s->n_case : 1;

	return s->n_rel ? c * (1 + s->rel_samples) : c;
}

/* The result points a reliability problem verifies at most: the best,
 * the GA phase's best, a front of up to the population. */
static long verify_rows(const struct opt_problem *s)
{
	return 2 + ((s->algo->flags & ALGO_FRONT) ? s->pop : 0);
}

long opt_problem_cost(const struct opt_problem *p)
{
	long c = p->n_case > 0 ? p->n_case : 1;

	long solves = p->adaptive ? 1 + p->n_case : 1;

	return speed_cost(p) * n_stages(p) * opt_runs_per_point(p) * solves +
	       (p->n_rel ? verify_rows(p) * p->rel_verify * c * n_stages(p) * solves : 0);
}

/* ---- binding a scenario to an optim problem ---- */

struct bind {
	const struct opt_problem *s;
	struct scenario sc;    /* the base at this speed (shares model data) */
	/* with load cases: the outputs past the worst case and the validity,
	 * each a metric over one case or the mean */
	int n_extra;
	int extra_metric[OPTIM_MAX_OBJ + OPTIM_MAX_CON];
	int extra_over[OPTIM_MAX_OBJ + OPTIM_MAX_CON];
	/* the metric parts the runs leave out (struct sim's metrics_skip) */
	unsigned skip;
	/* a smooth-schedule stage: the previous speed's design and the
	 * penalty weight (objective units per squared range fraction) */
	int smooth;
	double prev[OPTIM_MAX_VAR], weight;
	int smooth_raw;        /* the penalised objective's raw output */
	/* reliability constraints: their outputs from rel_base (each
	 * constraint's quantile, then its fraction met), the output each
	 * reads in a draw, the common draws (rel_samples * n_unc normals) */
	int rel_base;
	int rel_src[OPTIM_MAX_CON];
	const double *z;
};

struct bind_thread {
	struct solver *solver;
	struct sim sim;
};

static void *bind_tctx_new(void *ud)
{
	const struct bind *b = ud;
	struct bind_thread *t = xmalloc(sizeof(*t));
	t->solver = solver_new();
	sim_init(&t->sim);
	/* only the metric parts asked for (issue 24) */
	t->sim.metrics_skip = b ? b->skip : 0;
	/* the search reads the metrics and validity only: a lean trace */
	t->sim.lean = b != NULL;
	return t;
}

static void bind_tctx_free(void *ud, void *tctx)
{
	struct bind_thread *t = tctx;
	(void)ud;
	sim_release(&t->sim);
	solver_free(t->solver);
	free(t);
}

/* Load case c of s at x into sc: a shallow copy of base (scenario_set
 * only writes plain fields, and the model data is shared read-only, as
 * sweep_point does) with the case's partner and speed, then the design.
 * The one place a case's scenario is made, so a point's per-case metrics
 * and `crashpulse run` of the case agree bit for bit. */
static int case_scenario(const struct opt_problem *s, const struct scenario *base,
			 int c, const double *x, struct scenario *sc, struct err *e)
{
	memcpy(sc, base, sizeof(*sc));
	sc->load_case = s->cases[c].lc;
	if (scenario_set(sc, "speed_kmh", s->cases[c].speed_kmh, e))
		return -1;
	for (int i = 0; i < s->n_var; i++)
		if (scenario_set(sc, s->var[i], x[i], e))
			return -1;
	return 0;
}

/* Every load case of the problem at x: the worst case of each metric,
 * all valid, the single-case and mean outputs. */
static int bind_eval_cases(const struct bind *b, struct bind_thread *t,
			   const struct scenario *base, const double *x, double *raw)
{
	const struct opt_problem *s = b->s;
	int nm = n_metrics(), valid = 1;
	double sum[OPTIM_MAX_OBJ + OPTIM_MAX_CON] = {0};
	struct scenario sc;
	struct err e;

	for (int k = 0; k < nm; k++)
		raw[k] = -INFINITY;
	for (int c = 0; c < s->n_case; c++) {
		if (case_scenario(s, base, c, x, &sc, &e) ||
		    sim_run(&sc, t->solver, &t->sim, &e))
			return -1;
		for (int k = 0; k < nm; k++) {
			double v;
			if (metric_get(&t->sim.mx, metric_names[k], &v))
				return -1;
			raw[k] = fmax(raw[k], v);
		}
		valid &= t->sim.val.valid;
		for (int q = 0; q < b->n_extra; q++) {
			double v;
			metric_get(&t->sim.mx, metric_names[b->extra_metric[q]], &v);
			if (b->extra_over[q] == OPT_OVER_MEAN)
				sum[q] += v;
			else if (b->extra_over[q] == c + 1)
				raw[nm + 1 + q] = v;
		}
	}
	raw[nm] = valid;
	for (int q = 0; q < b->n_extra; q++)
		if (b->extra_over[q] == OPT_OVER_MEAN)
			raw[nm + 1 + q] = sum[q] / s->n_case;
	return 0;
}

/* The raw outputs of x on base: every metric, the validity, the
 * outputs that read one load case or the mean. */
static int eval_on(const struct bind *b, struct bind_thread *t,
		   const struct scenario *base, const double *x, double *raw)
{
	struct scenario sc;
	struct err e;
	int k;

	if (b->s->n_case)
		return bind_eval_cases(b, t, base, x, raw);
	/* a shallow copy: scenario_set only writes plain fields, and the
	 * model data is shared read-only (as sweep_point does) */
	memcpy(&sc, base, sizeof(sc));
	for (int i = 0; i < b->s->n_var; i++)
		if (scenario_set(&sc, b->s->var[i], x[i], &e))
			return -1;
	if (sim_run(&sc, t->solver, &t->sim, &e))
		return -1;
	for (k = 0; metric_names[k]; k++)
		if (metric_get(&t->sim.mx, metric_names[k], &raw[k]))
			return -1;
	raw[k] = t->sim.val.valid ? 1 : 0;
	return 0;
}

/* Draw z[n_unc] applied to the design x and the scenario base, into xs
 * and sc: a scattered design variable x (1 + b z), any other field its
 * distribution's quantile at Phi(z).  -1 when a field does not set. */
static int scatter_draw(const struct opt_problem *s, const struct scenario *base,
			const double *x, const double *z, double *xs,
			struct scenario *sc)
{
	struct err e;

	memcpy(xs, x, sizeof(double) * s->n_var);
	memcpy(sc, base, sizeof(*sc));
	for (int i = 0; i < s->n_unc; i++) {
		int v = s->unc_var[i];
		if (v >= 0)
			xs[v] = x[v] * (1 + s->unc[i].b * z[i]);
		else if (scenario_set(sc, s->unc_field[i],
				      uq_dist_quantile(&s->unc[i], uq_norm_cdf(z[i])), &e))
			return -1;
	}
	return 0;
}

/* Does y meet constraint j of s? */
static int con_holds(const struct opt_problem *s, int j, double y)
{
	return isfinite(y) && (isnan(s->con_max[j]) || y <= s->con_max[j]) &&
	       (isnan(s->con_min[j]) || y >= s->con_min[j]);
}

static int cmp_dbl(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* The q quantile of y[n] (sorted in place; Hyndman and Fan type 7). */
static double quantile_of(double *y, int n, double q)
{
	double h = (n - 1) * q;
	int lo = (int)floor(h);

	qsort(y, n, sizeof(double), cmp_dbl);
	return lo >= n - 1 ? y[n - 1] : y[lo] + (h - lo) * (y[lo + 1] - y[lo]);
}

/* The reliability outputs of x over the common draws: per constraint
 * the metric's rel_prob quantile (1 - rel_prob against a min; a failed
 * draw counts on the failing side), then the fraction of draws met. */
static void rel_eval(const struct bind *b, struct bind_thread *t, const double *x,
		     double *raw)
{
	const struct opt_problem *s = b->s;
	int N = s->rel_samples;
	double *y = xmalloc(sizeof(double) * N * s->n_rel);

	for (int m = 0; m < N; m++) {
		double dr[OPTIM_MAX_RAW], xs[OPTIM_MAX_VAR];
		struct scenario sc;
		int ok = scatter_draw(s, &b->sc, x, b->z + (size_t)m * s->n_unc, xs, &sc) == 0 &&
			 eval_on(b, t, &sc, xs, dr) == 0;
		for (int k = 0; k < s->n_rel; k++)
			y[(size_t)k * N + m] = ok ? dr[b->rel_src[k]] : NAN;
	}
	for (int k = 0; k < s->n_rel; k++) {
		int j = s->rel_con[k], hits = 0, upper = !isnan(s->con_max[j]);
		double *yk = y + (size_t)k * N;
		for (int m = 0; m < N; m++) {
			hits += con_holds(s, j, yk[m]);
			if (!isfinite(yk[m]))
				yk[m] = upper ? OPTIM_FAILED : -OPTIM_FAILED;
		}
		raw[b->rel_base + s->n_rel + k] = (double)hits / N;
		raw[b->rel_base + k] = quantile_of(yk, N, upper ? s->rel_prob[k]
								: 1 - s->rel_prob[k]);
	}
	free(y);
}

static int bind_eval(void *ud, void *tctx, const double *x, double *raw)
{
	const struct bind *b = ud;
	struct bind_thread *t = tctx;

	if (eval_on(b, t, &b->sc, x, raw))
		return -1;
	if (b->s->n_rel)
		rel_eval(b, t, x, raw);
	if (b->smooth) {
		/* the penalised objective (minimised), the last raw output */
		double pen = 0;
		for (int i = 0; i < b->s->n_var; i++) {
			double u = (x[i] - b->prev[i]) / (b->s->hi[i] - b->s->lo[i]);
			pen += u * u;
		}
		raw[b->smooth_raw] = opt_sign(b->s, 0) * raw[b->s->obj_metric[0]] +
				     b->weight * pen;
	}
	return 0;
}

static void bind_problem(const struct opt_problem *s, struct bind *b,
			 struct optim_problem *p)
{
	memset(p, 0, sizeof(*p));
	b->skip = opt_metrics_skip(s);
	p->n_var = s->n_var;
	for (int i = 0; i < s->n_var; i++) {
		p->lo[i] = s->lo[i];
		p->hi[i] = s->hi[i];
	}
	/* raw outputs: every metric, then the run's validity (1 / 0), which
	 * the result reports on every point */
	p->n_raw = n_metrics() + 1;
	p->n_obj = s->n_obj;
	b->n_extra = 0;
	for (int i = 0; i < s->n_obj; i++) {
		p->obj_raw[i] = s->obj_metric[i];
		if (s->n_case && s->obj_over[i]) {
			b->extra_metric[b->n_extra] = s->obj_metric[i];
			b->extra_over[b->n_extra] = s->obj_over[i];
			p->obj_raw[i] = p->n_raw + b->n_extra++;
		}
		p->obj_sign[i] = opt_sign(s, i);
		p->obj_weight[i] = s->weights[i];
		p->obj_scale[i] = 1;
	}
	p->weighted = (s->algo->flags & ALGO_WEIGHTS) != 0;
	p->n_con = s->n_con;
	for (int j = 0; j < s->n_con; j++) {
		p->con_raw[j] = s->con_metric[j];
		if (s->n_case && s->con_over[j]) {
			b->extra_metric[b->n_extra] = s->con_metric[j];
			b->extra_over[b->n_extra] = s->con_over[j];
			p->con_raw[j] = p->n_raw + b->n_extra++;
		}
		p->con_lo[j] = s->con_min[j];
		p->con_hi[j] = s->con_max[j];
	}
	p->n_raw += b->n_extra;
	/* a reliability constraint reads its quantile over the draws */
	b->rel_base = p->n_raw;
	for (int k = 0; k < s->n_rel; k++) {
		b->rel_src[k] = p->con_raw[s->rel_con[k]];
		p->con_raw[s->rel_con[k]] = b->rel_base + k;
	}
	p->n_raw += 2 * s->n_rel;
	if (b->smooth) {
		/* a smooth-schedule stage minimises the penalised objective,
		 * the last raw output */
		b->smooth_raw = p->n_raw;
		p->obj_raw[0] = p->n_raw++;
		p->obj_sign[0] = 1;
	}
	/* an invalid run (through the barrier, unfinished, energy not
	 * closing) looks like a perfect design: it must not win.  The
	 * validity is 1 or 0, so the violation is 0 or 1. */
	if (s->require_valid) {
		assert(p->n_con < OPTIM_MAX_CON); /* api/ keeps one slot free */
		p->con_raw[p->n_con] = n_metrics();
		p->con_lo[p->n_con] = 1;
		p->con_hi[p->n_con] = NAN;
		p->n_con++;
	}
	/* a local search goes derivative-free on a non-smooth metric */
	for (int i = 0; i < s->n_obj; i++)
		p->nonsmooth |= !metric_smooth(metric_names[s->obj_metric[i]]);
	for (int j = 0; j < s->n_con; j++)
		p->nonsmooth |= !metric_smooth(metric_names[s->con_metric[j]]);
	p->eval = bind_eval;
	p->tctx_new = bind_tctx_new;
	p->tctx_free = bind_tctx_free;
	p->ud = b;
}

/* ---- the run ---- */

struct run {
	const struct opt_problem *s;
	const struct study_ctx *ctx;
	struct opt_result *res;        /* res->n_speed: the speeds done */
	struct optim_eval *ev;
	double t0, wall_before, last_progress;
	long planned;                  /* < 0: from the speeds still to solve */
	long req_before, comp_before;  /* counters of the speeds done */
	long done_at_start;            /* evaluations before this session */
	int speed_index;
	int generation;
	int cancelled;
	const void *resume;            /* the algorithm state to resume */
	size_t resume_len;
	int no_checkpoint;             /* the adaptive solves: not resumable */
	struct opt_snapshot snap;      /* snap.n 0: none */
	struct algo_point *snap_pts;   /* owned, snap_cap points */
	int snap_cap;
};

static void report(struct run *r, int force)
{
	struct study_progress pr;
	double now = clock_mono_s(), el = now - r->t0;
	long here;

	if (!r->ctx->progress || (!force && now - r->last_progress < 1.0))
		return;
	r->last_progress = now;
	memset(&pr, 0, sizeof(pr));
	pr.done = r->req_before + (r->ev ? optim_eval_requested(r->ev) : 0);
	/* the speeds solved took what they took (a GA may stop on stall
	 * before its plan); the rest plan what one speed does */
	pr.planned = r->planned < 0 ? r->req_before + speed_cost(r->s) *
		     (n_stages(r->s) - r->speed_index) : r->planned;
	pr.generation = r->generation;
	pr.stage = r->speed_index;
	pr.n_stages = n_stages(r->s);
	pr.elapsed_s = r->wall_before + el;
	/* rate of this session only: a resumed job's earlier work took no
	 * time here */
	here = pr.done - r->done_at_start;
	pr.eta_s = pr.done >= pr.planned ? 0 :
		here > 0 && el > 0 ? (pr.planned - pr.done) * el / here : -1;
	pr.snapshot = r->snap.n > 0 || r->snap.front ? &r->snap : NULL;
	study_report(r->ctx, &pr);
}

static int tick(void *ud)
{
	struct run *r = ud;
	if (study_cancelled(r->ctx)) {
		r->cancelled = 1;
		return 1;
	}
	report(r, 0);
	return 0;
}

/* Cancellation is also polled at every checkpoint (each generation or
 * start), not only from the evaluator's timed tick, so a cancel lands at
 * the next boundary whatever the speed of the machine. */
static void poll_cancel(struct run *r)
{
	if (study_cancelled(r->ctx)) {
		r->cancelled = 1;
		optim_eval_stop(r->ev);
	}
}

/* The raw outputs a solved speed keeps in a checkpoint: the metrics and
 * the validity; with reliability constraints all up to theirs (a result
 * point reports them). */
static int saved_raw(const struct opt_problem *s)
{
	return s->n_rel ? opt_rel_raw(s, s->n_rel) : n_metrics() + 1;
}

static void host_save(void *ud, const struct strbuf *state)
{
	struct run *r = ud;
	const struct opt_result *res = r->res;
	struct strbuf sb = STRBUF_INIT;
	int nv = r->s->n_var, nr = saved_raw(r->s);

	if (!r->ctx->checkpoint || r->no_checkpoint) {
		poll_cancel(r);
		return;
	}
	blob_put_i64(&sb, OPT_CHECKPOINT_VERSION);
	blob_put_i64(&sb, nv);
	blob_put_i64(&sb, nr);
	blob_put_i64(&sb, r->speed_index);
	for (int i = 0; i < res->n_speed; i++) {
		blob_put_f64(&sb, res->speeds[i].speed_kmh);
		blob_put_i64(&sb, res->speeds[i].evaluations);
		blob_put_i64(&sb, res->speeds[i].computed);
		algo_result_put(&sb, &res->speeds[i].r, nv, nr);
	}
	blob_put_i64(&sb, r->req_before + optim_eval_requested(r->ev));
	blob_put_f64(&sb, r->wall_before + clock_mono_s() - r->t0);
	strbuf_add(&sb, state->buf, state->len);
	r->ctx->checkpoint(r->ctx->ud, sb.buf, sb.len);
	strbuf_release(&sb);
	poll_cancel(r);
}

static void host_report(void *ud, int gen, const struct algo_point *pts, int n,
			int front, int force)
{
	struct run *r = ud;

	r->generation = gen;
	if (n > r->snap_cap) {
		r->snap_cap = n;
		r->snap_pts = xrealloc(r->snap_pts, n * sizeof(*pts));
	}
	if (n)
		memcpy(r->snap_pts, pts, n * sizeof(*pts));
	r->snap.speed_index = r->speed_index;
	r->snap.front = front;
	r->snap.n = n;
	r->snap.pts = r->snap_pts;
	report(r, force);
}

static int host_report_due(void *ud, int gen)
{
	struct run *r = ud;

	r->generation = gen;
	return r->ctx->progress && clock_mono_s() - r->last_progress >= 1.0;
}

/* Run pt again with every metric the problem reports (the search left
 * some out): the same bits as a full search's run (the parts are
 * independent: tests/test_metric_parts.c).  Only the nominal run: its
 * metrics are what the search left out, the other raw outputs (the
 * reliability draws', the smoothing penalty) stay as the search had
 * them.  A point that failed stays. */
static void complete_point(const struct bind *b, const struct optim_problem *p,
			   struct bind_thread *t, struct algo_point *pt)
{
	double raw[OPTIM_MAX_RAW];

	(void)p;
	if (!pt->ok || eval_on(b, t, &b->sc, pt->x, raw))
		return;
	memcpy(pt->raw, raw, sizeof(double) * (size_t)n_metrics());
}

/* The points a result reports, completed (complete_point) when the
 * search left metric parts out that the problem reports. */
static void complete_points(struct bind *b, const struct optim_problem *p,
			    struct algo_result *res)
{
	unsigned search = b->skip;

	b->skip = opt_metrics_skip(b->s);
	if (search != b->skip) {
		struct bind_thread *t = bind_tctx_new(b);
		if (res->has_best)
			complete_point(b, p, t, &res->best);
		if (res->has_polish)
			complete_point(b, p, t, &res->ga_best);
		for (int i = 0; res->has_front && i < res->n_front; i++)
			complete_point(b, p, t, &res->front[i]);
		bind_tctx_free(NULL, t);
	}
	b->skip = search;
}

/* n * d standard normals from the sample (m, seed) of the unit cube. */
static double *rel_normals(enum uq_method m, int n, int d, uint64_t seed)
{
	double *z = xmalloc(sizeof(double) * (size_t)(n > 0 ? n : 1) * (d > 0 ? d : 1));

	uq_sample(m, d, n, seed, z);
	for (long i = 0; i < (long)n * d; i++)
		z[i] = uq_norm_inv(z[i]);
	return z;
}

/* The draws every candidate of s is scattered by (common random
 * numbers: the optimiser sees a deterministic, piecewise smooth
 * function of the design), and the independent ones that verify. */
static double *rel_common_draws(const struct opt_problem *s)
{
	return rel_normals(s->rel_method, s->rel_samples, s->n_unc,
			   (uint64_t)s->seed ^ 0x72656cu);
}

static double *rel_verify_draws(const struct opt_problem *s)
{
	return rel_normals(UQ_MONTE_CARLO, s->rel_verify, s->n_unc,
			   (uint64_t)s->seed ^ 0x766572u);
}

static int solve_speed(struct run *r, double speed, struct opt_speed *out,
		       struct err *e)
{
	const struct opt_problem *s = r->s;
	struct bind b;
	struct optim_problem p;
	struct algo_opts o;
	struct algo_host h;
	int rc, n = s->n_speed > 0 ? s->n_speed : 1;

	memset(&b, 0, sizeof(b));
	if (s->smoothing > 0 && r->speed_index >= n) {
		/* smooth stage of speed j: anchored on the smooth design of
		 * speed j - 1 (the optimum itself for j - 1 = 0), the weight
		 * relative to speed j's own optimum */
		int j = r->speed_index - n + 1;
		const struct algo_result *prev = &r->res->speeds[j == 1 ? 0 : r->speed_index - 1].r;
		const struct algo_result *opt = &r->res->speeds[j].r;
		double fj = opt->has_best ? fabs(opt->best.raw[s->obj_metric[0]]) : 1;
		b.smooth = 1;
		memcpy(b.prev, prev->best.x, sizeof(b.prev));
		b.weight = s->smoothing * (fj > 1e-12 ? fj : 1);
	}
	b.s = s;
	memcpy(&b.sc, &s->base, sizeof(b.sc));
	if (s->n_speed && scenario_set(&b.sc, "speed_kmh", speed, e))
		return -1;
	bind_problem(s, &b, &p);
	/* the search computes what its objectives and constraints need */
	b.skip = opt_search_skip(s);
	double *z = s->n_rel ? rel_common_draws(s) : NULL;
	b.z = z;
	algo_opts_of(s, r->speed_index, &o);
	if (b.smooth) {
		/* continuation: the previous speed's design is a start */
		o.has_x0 = 1;
		memcpy(o.x0, b.prev, sizeof(o.x0));
	}
	out->speed_kmh = speed;
	algo_result_init(&out->r);
	if (s->algo->prepare)
		s->algo->prepare(&p, &out->r);
	r->ev = optim_eval_new(&p, r->ctx->workers > 0 ? r->ctx->workers : 1);
	optim_eval_set_tick(r->ev, tick, r, 0.25);
	h = (struct algo_host){r->ev, &o, r->resume, r->resume_len, host_save,
			       host_report, host_report_due, r};
	rc = s->algo->run(&h, &out->r);
	out->evaluations = optim_eval_requested(r->ev);
	out->computed = optim_eval_computed(r->ev);
	r->req_before += out->evaluations;
	r->comp_before += out->computed;
	optim_eval_free(r->ev);
	r->ev = NULL;
	if (rc == 0)
		complete_points(&b, &p, &out->r);
	free(z);
	if (rc) {
		algo_result_release(&out->r);
		if (r->cancelled)
			return err_set(e, ERR_CANCELLED, "optimisation cancelled");
		return err_set(e, ERR_INTERNAL, "optimisation stopped");
	}
	return 0;
}

/* Take the speeds a checkpoint had solved, its counters and its algorithm
 * state; a checkpoint that does not fit this problem is ignored (the run
 * starts afresh).  Returns the speed to continue at. */
static int load_resume(struct run *r, int n_speed)
{
	struct blob_reader br;
	struct opt_result *res = r->res;
	int nv = r->s->n_var, nr = saved_raw(r->s), k;

	if (!r->ctx->resume)
		return 0;
	blob_reader_init(&br, r->ctx->resume, r->ctx->resume_len);
	if (blob_get_i64(&br) != OPT_CHECKPOINT_VERSION || blob_get_i64(&br) != nv ||
	    blob_get_i64(&br) != nr)
		return 0;
	k = (int)blob_get_i64(&br);
	if (!blob_ok(&br) || k < 0 || k >= n_speed)
		return 0;
	for (int i = 0; i < k; i++) {
		struct opt_speed *sp = &res->speeds[i];
		sp->speed_kmh = blob_get_f64(&br);
		sp->evaluations = (long)blob_get_i64(&br);
		sp->computed = (long)blob_get_i64(&br);
		if (algo_result_get(&br, &sp->r, nv, nr)) {
			for (int j = 0; j < i; j++)
				algo_result_release(&res->speeds[j].r);
			return 0;
		}
	}
	r->done_at_start = (long)blob_get_i64(&br);
	r->wall_before = blob_get_f64(&br);
	if (!blob_ok(&br)) {
		for (int j = 0; j < k; j++)
			algo_result_release(&res->speeds[j].r);
		r->done_at_start = 0;
		r->wall_before = 0;
		return 0;
	}
	for (int i = 0; i < k; i++) {
		r->req_before += res->speeds[i].evaluations;
		r->comp_before += res->speeds[i].computed;
	}
	res->n_speed = k;
	r->resume = br.p + br.off;
	r->resume_len = br.len - br.off;
	return k;
}

/* Objective 0 of q at x, one run per load case on this thread. */
static int objective_at(const struct opt_problem *q, const double *x,
			double *out)
{
	struct bind b;
	struct optim_problem p;
	double raw[OPTIM_MAX_RAW];
	struct bind_thread *t;
	int rc;

	memset(&b, 0, sizeof(b));
	b.s = q;
	memcpy(&b.sc, &q->base, sizeof(b.sc));
	bind_problem(q, &b, &p);
	t = bind_tctx_new(&b);
	/* the objective only: no reliability draws */
	rc = eval_on(&b, t, &b.sc, x, raw);
	bind_tctx_free(NULL, t);
	*out = raw[p.obj_raw[0]];
	return rc;
}

void opt_adapt_problem(const struct opt_problem *s, int c, struct opt_problem *q)
{
	*q = *s;
	q->adaptive = 0;
	for (int i = 0; i < q->n_obj; i++)
		q->obj_over[i] = c + 1;
}

/* "adaptive": each load case solved alone (the objective read in that
 * case, the constraints as they are), and the objective in that case at
 * its own design and at the passive one.  These solves leave no
 * checkpoint: a resumed run solves them again (the same seed, the same
 * answer). */
static int adaptive_solves(struct run *r, struct opt_result *res, struct err *e)
{
	const struct opt_problem *s = r->s;
	struct opt_problem *q = xmalloc(sizeof(*q));
	const double *xp = res->speeds[0].r.best.x;
	int rc = 0;

	if (!res->speeds[0].r.has_best) {
		free(q);
		return 0;
	}
	res->adapt = xcalloc(s->n_case, sizeof(*res->adapt));
	r->no_checkpoint = 1;
	for (int c = 0; c < s->n_case && !rc; c++) {
		struct opt_adapt *a = &res->adapt[c];
		opt_adapt_problem(s, c, q);
		r->s = q;
		r->speed_index = 1 + c;
		r->planned = r->req_before + speed_cost(s) * (s->n_case - c);
		rc = solve_speed(r, s->base.speed_kmh, &a->sp, e);
		if (rc)
			break;
		res->n_adapt = c + 1;
		if (!a->sp.r.has_best || objective_at(q, a->sp.r.best.x, &a->own) ||
		    objective_at(q, xp, &a->passive)) {
			a->own = a->passive = a->gain = NAN;
			continue;
		}
		a->gain = opt_sign(q, 0) * (a->passive - a->own);
	}
	r->s = s;
	free(q);
	return rc;
}

/* ---- each result point in every load case ---- */

int opt_case_scenario(const struct opt_problem *s, int c, const double *x,
		      struct scenario *sc, struct err *e)
{
	return case_scenario(s, &s->base, c, x, sc, e);
}

int opt_case_stride(const struct opt_problem *s)
{
	return s->n_case * (n_metrics() + 1);
}

const double *opt_point_cases(const struct opt_speed *sp,
			      const struct algo_point *pt)
{
	const struct algo_result *r = &sp->r;

	if (!sp->cases || !sp->case_stride)
		return NULL;
	if (pt == &r->best)
		return sp->cases;
	if (pt == &r->ga_best)
		return sp->cases + sp->case_stride;
	if (r->front && pt >= r->front && pt < r->front + r->n_front)
		return sp->cases + (size_t)(2 + (pt - r->front)) * sp->case_stride;
	return NULL;
}

/* The runs the per-case rows need: point k of a speed's result, case c. */
struct case_job {
	const struct opt_problem *s;
	struct opt_speed *sp;
	const double **x;              /* x of row k (NULL: no such point) */
	int n_rows;
	_Atomic int next;              /* the next task, k * n_case + c */
	const struct study_ctx *ctx;   /* polled by the driving thread only */
	_Atomic int stop;              /* 1: cancelled, every worker ends */
};

/* One run into its slot: every metric then the validity (1 / 0), or
 * NAN metrics and -1 when the run failed. */
static void case_task(struct case_job *j, struct bind_thread *t, int task)
{
	int nm = n_metrics(), k = task / j->s->n_case, c = task % j->s->n_case;
	double *out = j->sp->cases + (size_t)k * j->sp->case_stride + c * (nm + 1);
	struct scenario sc;
	struct err e;

	if (case_scenario(j->s, &j->s->base, c, j->x[k], &sc, &e) ||
	    sim_run(&sc, t->solver, &t->sim, &e)) {
		for (int q = 0; q < nm; q++)
			out[q] = NAN;
		out[nm] = -1;
		return;
	}
	for (int q = 0; q < nm; q++)
		if (metric_get(&t->sim.mx, metric_names[q], &out[q]))
			out[q] = NAN;
	out[nm] = t->sim.val.valid ? 1 : 0;
}

static void case_loop(struct case_job *j, int driving)
{
	struct bind_thread *t = bind_tctx_new(NULL);
	int n = j->n_rows * j->s->n_case, i;

	while (!atomic_load(&j->stop) && (i = atomic_fetch_add(&j->next, 1)) < n) {
		if (driving && study_cancelled(j->ctx)) {
			atomic_store(&j->stop, 1);
			break;
		}
		if (j->x[i / j->s->n_case])
			case_task(j, t, i);
	}
	bind_tctx_free(NULL, t);
}

static void *case_worker(void *ud)
{
	case_loop(ud, 0);
	return NULL;
}

/* Fill sp->cases: the best point, the GA phase's best and the front, each
 * run in every case on up to c->workers threads (each run is independent
 * and deterministic, so the rows do not depend on the thread count).
 * These runs are not counted in the evaluations: the search had them,
 * but kept only their worst case.  0, or -1 when c asked to stop. */
static int case_rows(const struct opt_problem *s, struct opt_speed *sp,
		     const struct study_ctx *c)
{
	struct algo_result *r = &sp->r;
	struct case_job j = {.s = s, .sp = sp, .n_rows = 2 + r->n_front, .ctx = c};
	pthread_t th[16];
	int nt = c->workers < 1 ? 1 : c->workers > 16 ? 16 : c->workers, started = 0;

	sp->case_stride = opt_case_stride(s);
	sp->cases = xcalloc((size_t)j.n_rows * sp->case_stride, sizeof(double));
	j.x = xcalloc(j.n_rows, sizeof(*j.x));
	j.x[0] = r->has_best ? r->best.x : NULL;
	j.x[1] = r->has_polish ? r->ga_best.x : NULL;
	for (int i = 0; r->has_front && i < r->n_front; i++)
		j.x[2 + i] = r->front[i].x;
	atomic_init(&j.next, 0);
	atomic_init(&j.stop, 0);
	for (int i = 1; i < nt; i++)
		if (pthread_create(&th[started], NULL, case_worker, &j) == 0)
			started++;
	case_loop(&j, 1);
	for (int i = 0; i < started; i++)
		pthread_join(th[i], NULL);
	free(j.x);
	return atomic_load(&j.stop) ? -1 : 0;
}

static int case_rows_all(const struct opt_problem *s, struct opt_result *res,
			 const struct study_ctx *c, struct err *e)
{
	for (int i = 0; s->n_case && i < res->n_speed; i++)
		if (case_rows(s, &res->speeds[i], c))
			return err_set(e, ERR_CANCELLED, "optimisation cancelled");
	for (int k = 0; s->n_case && k < res->n_adapt; k++)
		if (case_rows(s, &res->adapt[k].sp, c))
			return err_set(e, ERR_CANCELLED, "optimisation cancelled");
	return 0;
}

/* ---- each result point's reliability, verified ---- */

/* The rows of case_rows, each run at rel_verify independent draws. */
struct rel_job {
	const struct opt_problem *s;
	struct bind b;                 /* the problem bound at the speed */
	const double **x;              /* x of row k (NULL: no such point) */
	int n_rows;
	const double *z;               /* rel_verify * n_unc normals */
	signed char *hold;             /* (row * M + m) * n_rel + k: 1 met,
					* 0 not, -1 the run failed */
	_Atomic int next;
	const struct study_ctx *ctx;
	_Atomic int stop;
};

static void rel_task(struct rel_job *j, struct bind_thread *t, int task)
{
	const struct opt_problem *s = j->s;
	int M = s->rel_verify, k = task / M, m = task % M;
	signed char *h = j->hold + (size_t)task * s->n_rel;
	double dr[OPTIM_MAX_RAW], xs[OPTIM_MAX_VAR];
	struct scenario sc;
	int ok = scatter_draw(s, &j->b.sc, j->x[k], j->z + (size_t)m * s->n_unc,
			      xs, &sc) == 0 && eval_on(&j->b, t, &sc, xs, dr) == 0;

	for (int q = 0; q < s->n_rel; q++)
		h[q] = ok ? (signed char)con_holds(s, s->rel_con[q], dr[j->b.rel_src[q]]) : -1;
}

static void rel_loop(struct rel_job *j, int driving)
{
	struct bind_thread *t = bind_tctx_new(NULL);
	int M = j->s->rel_verify, n = j->n_rows * M, i;

	while (!atomic_load(&j->stop) && (i = atomic_fetch_add(&j->next, 1)) < n) {
		if (driving && study_cancelled(j->ctx)) {
			atomic_store(&j->stop, 1);
			break;
		}
		if (j->x[i / M])
			rel_task(j, t, i);
	}
	bind_tctx_free(NULL, t);
}

static void *rel_worker(void *ud)
{
	rel_loop(ud, 0);
	return NULL;
}

/* Per row and constraint: P (a failed run counts as not met), its
 * Wilson 95 % interval, the runs, the failed runs. */
static void rel_fill(const struct rel_job *j, struct opt_speed *sp)
{
	const struct opt_problem *s = j->s;
	int M = s->rel_verify;

	for (int k = 0; k < j->n_rows; k++)
		for (int q = 0; q < s->n_rel; q++) {
			double *o = sp->rel + (size_t)k * sp->rel_stride + q * OPT_REL_STRIDE;
			int hits = 0, failed = 0;
			for (int m = 0; j->x[k] && m < M; m++) {
				signed char h = j->hold[((size_t)k * M + m) * s->n_rel + q];
				hits += h == 1;
				failed += h < 0;
			}
			o[0] = j->x[k] ? (double)hits / M : NAN;
			o[1] = o[2] = NAN;
			if (j->x[k])
				uq_wilson(hits, M, 1.959963984540054, &o[1], &o[2]);
			o[3] = j->x[k] ? M : 0;
			o[4] = failed;
		}
}

/* Fill sp->rel: the best point, the GA phase's best and the front, each
 * run at rel_verify draws independent of the search's, on up to
 * c->workers threads.  0, or -1 when c asked to stop. */
static int rel_rows(const struct opt_problem *s, struct opt_speed *sp,
		    const struct study_ctx *c)
{
	struct algo_result *r = &sp->r;
	struct rel_job *j = xcalloc(1, sizeof(*j));
	struct optim_problem p;
	struct err e;
	pthread_t th[16];
	int nt = c->workers < 1 ? 1 : c->workers > 16 ? 16 : c->workers, started = 0, rc;

	j->s = s;
	j->n_rows = 2 + r->n_front;
	j->ctx = c;
	memcpy(&j->b.sc, &s->base, sizeof(j->b.sc));
	j->b.s = s;
	if (s->n_speed && scenario_set(&j->b.sc, "speed_kmh", sp->speed_kmh, &e)) {
		free(j);
		return 0;
	}
	bind_problem(s, &j->b, &p);
	sp->rel_stride = s->n_rel * OPT_REL_STRIDE;
	sp->rel = xcalloc((size_t)j->n_rows * sp->rel_stride, sizeof(double));
	j->x = xcalloc(j->n_rows, sizeof(*j->x));
	j->x[0] = r->has_best ? r->best.x : NULL;
	j->x[1] = r->has_polish ? r->ga_best.x : NULL;
	for (int i = 0; r->has_front && i < r->n_front; i++)
		j->x[2 + i] = r->front[i].x;
	double *z = rel_verify_draws(s);
	j->z = z;
	j->hold = xcalloc((size_t)j->n_rows * s->rel_verify * s->n_rel, 1);
	atomic_init(&j->next, 0);
	atomic_init(&j->stop, 0);
	for (int i = 1; i < nt; i++)
		if (pthread_create(&th[started], NULL, rel_worker, j) == 0)
			started++;
	rel_loop(j, 1);
	for (int i = 0; i < started; i++)
		pthread_join(th[i], NULL);
	rel_fill(j, sp);
	rc = atomic_load(&j->stop) ? -1 : 0;
	free(z);
	free(j->hold);
	free(j->x);
	free(j);
	return rc;
}

static int rel_rows_all(const struct opt_problem *s, struct opt_result *res,
			const struct study_ctx *c, struct err *e)
{
	struct opt_problem *q;
	int rc = 0;

	for (int i = 0; s->n_rel && i < res->n_speed; i++)
		if (rel_rows(s, &res->speeds[i], c))
			return err_set(e, ERR_CANCELLED, "optimisation cancelled");
	for (int i = 1; s->n_rel && i < res->n_smooth; i++)
		if (rel_rows(s, &res->smooth[i], c))
			return err_set(e, ERR_CANCELLED, "optimisation cancelled");
	if (s->n_rel && res->n_smooth && res->speeds[0].rel) {
		/* speed 0's smooth design is its optimum: the same runs */
		size_t n = (size_t)(2 + res->speeds[0].r.n_front) * res->speeds[0].rel_stride;
		res->smooth[0].rel_stride = res->speeds[0].rel_stride;
		res->smooth[0].rel = xmalloc(n * sizeof(double));
		memcpy(res->smooth[0].rel, res->speeds[0].rel, n * sizeof(double));
	}
	if (!s->n_rel || !res->n_adapt)
		return 0;
	/* each case's own design, as its own solve read it */
	q = xmalloc(sizeof(*q));
	for (int k = 0; k < res->n_adapt && !rc; k++) {
		opt_adapt_problem(s, k, q);
		rc = rel_rows(q, &res->adapt[k].sp, c);
	}
	free(q);
	return rc ? err_set(e, ERR_CANCELLED, "optimisation cancelled") : 0;
}

const double *opt_point_rel(const struct opt_speed *sp, const struct algo_point *pt)
{
	const struct algo_result *r = &sp->r;

	if (!sp->rel || !sp->rel_stride)
		return NULL;
	if (pt == &r->best)
		return sp->rel;
	if (pt == &r->ga_best)
		return sp->rel + sp->rel_stride;
	if (r->front && pt >= r->front && pt < r->front + r->n_front)
		return sp->rel + (size_t)(2 + (pt - r->front)) * sp->rel_stride;
	return NULL;
}

int opt_rel_raw(const struct opt_problem *s, int k)
{
	int n = n_metrics() + 1;

	for (int i = 0; s->n_case && i < s->n_obj; i++)
		n += s->obj_over[i] != 0;
	for (int j = 0; s->n_case && j < s->n_con; j++)
		n += s->con_over[j] != 0;
	return n + s->n_rel + k;
}

int opt_run(const struct opt_problem *s, const struct study_ctx *c,
	    struct opt_result *res, struct err *e)
{
	struct run r;
	int n_speed = s->n_speed ? s->n_speed : 1, n_stage = n_stages(s), start;

	memset(res, 0, sizeof(*res));
	res->algo = s->algo;
	res->per_speed = s->n_speed > 0;
	res->speeds = xcalloc(n_stage, sizeof(*res->speeds));
	memset(&r, 0, sizeof(r));
	r.s = s;
	r.ctx = c;
	r.res = res;
	r.t0 = clock_mono_s();
	r.last_progress = r.t0 - 1; /* report the first generation at once */
	r.planned = -1;
	start = load_resume(&r, n_stage);
	res->resumed_from = r.resume ? start : -1;
	for (int i = start; i < n_stage; i++) {
		int j = i < n_speed ? i : i - n_speed + 1;
		r.speed_index = i;
		if (solve_speed(&r, s->n_speed ? s->speeds[j] : s->base.speed_kmh,
				&res->speeds[i], e)) {
			free(r.snap_pts);
			opt_result_release(res);
			return -1;
		}
		res->n_speed = i + 1;
		r.resume = NULL; /* consumed by the first speed solved */
	}
	/* the smooth stages apart: speeds[] stays one entry a speed */
	if (n_stage > n_speed) {
		res->n_smooth = n_stage - n_speed + 1;
		res->smooth = xcalloc(res->n_smooth, sizeof(*res->smooth));
		/* speed 0's smooth design is its optimum (a copy, as the
		 * checkpoint bytes would give it) */
		{
			struct strbuf sb = STRBUF_INIT;
			struct blob_reader br;
			int nv = s->n_var, nr = saved_raw(s);
			algo_result_put(&sb, &res->speeds[0].r, nv, nr);
			blob_reader_init(&br, sb.buf, sb.len);
			algo_result_get(&br, &res->smooth[0].r, nv, nr);
			strbuf_release(&sb);
			res->smooth[0].speed_kmh = res->speeds[0].speed_kmh;
		}
		memcpy(res->smooth + 1, res->speeds + n_speed,
		       (n_stage - n_speed) * sizeof(*res->smooth));
		res->n_speed = n_speed;
	}
	if (s->adaptive && s->n_case && adaptive_solves(&r, res, e)) {
		free(r.snap_pts);
		opt_result_release(res);
		return -1;
	}
	if (case_rows_all(s, res, c, e) || rel_rows_all(s, res, c, e)) {
		free(r.snap_pts);
		opt_result_release(res);
		return -1;
	}
	res->evaluations = r.req_before;
	res->computed = r.comp_before;
	res->wall_s = r.wall_before + clock_mono_s() - r.t0;
	r.snap.n = 0;
	r.snap.front = 0;
	/* a GA may stop on stall before its plan: the last report says done */
	r.planned = r.req_before;
	report(&r, 1);
	free(r.snap_pts);
	return 0;
}

struct opt_binding {
	struct bind b;
};

struct opt_binding *opt_bind(const struct opt_problem *s,
			     struct optim_problem *p)
{
	struct opt_binding *ob = xcalloc(1, sizeof(*ob));  /* not a smooth stage */

	ob->b.s = s;
	memcpy(&ob->b.sc, &s->base, sizeof(ob->b.sc));
	bind_problem(s, &ob->b, p);
	return ob;
}

void opt_binding_free(struct opt_binding *b)
{
	free(b);
}

void opt_algo_opts(const struct opt_problem *s, int k, struct algo_opts *o)
{
	algo_opts_of(s, k, o);
}

void opt_result_release(struct opt_result *res)
{
	for (int i = 0; i < res->n_speed; i++) {
		algo_result_release(&res->speeds[i].r);
		free(res->speeds[i].cases);
		free(res->speeds[i].rel);
	}
	for (int i = 0; i < res->n_smooth; i++) {
		algo_result_release(&res->smooth[i].r);
		free(res->smooth[i].rel);
	}
	free(res->speeds);
	free(res->smooth);
	for (int i = 0; i < res->n_adapt; i++) {
		algo_result_release(&res->adapt[i].sp.r);
		free(res->adapt[i].sp.cases);
		free(res->adapt[i].sp.rel);
	}
	free(res->adapt);
	memset(res, 0, sizeof(*res));
}
