/*
 * This file contains the surrogate study of surrogate.h: the design in
 * coded and real units, its evaluation in batches through the cached
 * evaluator with a checkpoint after each batch, the fit of one surface
 * per objective and constrained metric, the problem's algorithm run on
 * an optim/ problem whose eval is the surfaces, and the verification of
 * the optimum (or of each front point) with the real model.
 *
 * A checkpoint is: version, n, nr, N, the points done, then for each its
 * design (so a checkpoint of another design is never misread), ok flag
 * and raw outputs, then the real runs and wall time so far.  The design
 * and everything after it are deterministic in the problem, so only the
 * responses need keeping.
 */
#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "surrogate.h"
#include "external.h"
#include "../common/blob.h"
#include "../common/clock.h"
#include "../optim/front.h"
#include "../optim/uq.h"

#define SURR_CHECKPOINT_VERSION 1

static int n_metrics(void)
{
	int n = 0;
	while (metric_names[n])
		n++;
	return n;
}

int surr_points(const struct surr_problem *p)
{
	const struct surr_spec *sp = &p->sp;

	if (sp->design != SURR_FULL_FACTORIAL)
		return sp->points;
	return (int)doe_factorial_size(p->opt->n_var, sp->levels);
}

long surr_cost(const struct surr_problem *p)
{
	const struct opt_problem *s = p->opt;
	long ver = 0;

	if (p->sequential && !p->doe_only)
		return (long)p->iterations * (surr_points(p) +
					      (s->algo->flags & ALGO_FRONT ? s->pop : 1) +
					      (p->n_rel ? p->rel_verify : 0));
	if (!p->doe_only && p->sp.verify)
		ver = (s->algo->flags & ALGO_FRONT ? s->pop : 1) +
		      (p->n_rel ? p->rel_verify : 0);
	return surr_points(p) + ver;
}

int surr_fit_metrics(const struct opt_problem *s, int *m)
{
	int n = 0;

	for (int i = 0; i < s->n_obj; i++)
		m[n++] = s->obj_metric[i];
	for (int j = 0; j < s->n_con; j++) {
		int seen = 0;
		for (int k = 0; k < n; k++)
			seen |= m[k] == s->con_metric[j];
		if (!seen)
			m[n++] = s->con_metric[j];
	}
	return n;
}

int surr_raw_count(const struct opt_problem *s)
{
	int n = n_metrics() + 1;

	for (int i = 0; s->n_case && i < s->n_obj; i++)
		n += s->obj_over[i] != 0;
	for (int j = 0; s->n_case && j < s->n_con; j++)
		n += s->con_over[j] != 0;
	return n;
}

int surr_fit_columns(const struct opt_problem *s, int *m, int *col, int *over)
{
	int n = 0, extra = n_metrics() + 1;

	for (int i = 0; i < s->n_obj; i++) {
		int ov = s->n_case ? s->obj_over[i] : 0;
		m[n] = s->obj_metric[i];
		over[n] = ov;
		col[n++] = ov ? extra++ : s->obj_metric[i];
	}
	for (int j = 0; j < s->n_con; j++) {
		int ov = s->n_case ? s->con_over[j] : 0, seen = 0;
		for (int k = 0; k < n && !ov; k++)
			seen |= !over[k] && m[k] == s->con_metric[j];
		if (seen)
			continue;
		m[n] = s->con_metric[j];
		over[n] = ov;
		col[n++] = ov ? extra++ : s->con_metric[j];
	}
	return n;
}

static double make_d_optimal(const struct surr_problem *p, double *u)
{
	const struct surr_spec *sp = &p->sp;

	return doe_d_optimal(sp->surface, p->opt->n_var, sp->points,
			     sp->levels[0], SURR_DOPT_STARTS, (uint64_t)sp->seed, u);
}

static double make_latin_hypercube(const struct surr_problem *p, double *u)
{
	doe_latin_hypercube(p->opt->n_var, p->sp.points, (uint64_t)p->sp.seed,
			    SURR_LHS_ITERS, u);
	return -1;
}

static double make_full_factorial(const struct surr_problem *p, double *u)
{
	doe_full_factorial(p->opt->n_var, p->sp.levels, u);
	return -1;
}

/* Indexed by enum surr_design; each returns the D-efficiency when it
 * knows it, else -1. */
static double (*const design_makers[])(const struct surr_problem *, double *) = {
	[SURR_D_OPTIMAL] = make_d_optimal,
	[SURR_LATIN_HYPERCUBE] = make_latin_hypercube,
	[SURR_FULL_FACTORIAL] = make_full_factorial,
};

double surr_design_coded(const struct surr_problem *p, double *u)
{
	double d = design_makers[p->sp.design](p, u);

	return d >= 0 ? d : doe_d_efficiency(p->sp.surface, p->opt->n_var,
					      surr_points(p), u);
}

/* ---- the run ---- */

struct srun {
	const struct surr_problem *p;
	const struct study_ctx *ctx;
	struct surr_result *res;
	struct optim_problem real;     /* the model (or the solver) */
	struct opt_binding *ob;
	struct ext_binding *xb;
	struct optim_eval *ev;
	double t0, wall_before, last_progress;
	int done;                      /* design points evaluated */
	long runs_before;              /* real runs of earlier sessions */
	int workers;                   /* points evaluated at a time */
	int stage;
	int cancelled;
};

static long real_runs(const struct srun *r)
{
	return r->runs_before + (r->ev ? optim_eval_requested(r->ev) : 0);
}

static void report(struct srun *r, int force)
{
	struct study_progress pr;
	double now = clock_mono_s();

	if (!r->ctx->progress || (!force && now - r->last_progress < 1.0))
		return;
	r->last_progress = now;
	memset(&pr, 0, sizeof(pr));
	pr.done = real_runs(r);
	pr.planned = surr_cost(r->p);
	if (pr.done > pr.planned)
		pr.planned = pr.done;
	pr.generation = r->done;
	pr.stage = r->stage;
	pr.n_stages = 3;
	pr.elapsed_s = r->wall_before + now - r->t0;
	pr.eta_s = -1;
	study_report(r->ctx, &pr);
}

static int tick(void *ud)
{
	struct srun *r = ud;

	if (study_cancelled(r->ctx)) {
		r->cancelled = 1;
		return 1;
	}
	report(r, 0);
	return 0;
}

static void save(struct srun *r)
{
	const struct surr_result *res = r->res;
	struct strbuf sb = STRBUF_INIT;

	if (!r->ctx->checkpoint)
		return;
	blob_put_i64(&sb, SURR_CHECKPOINT_VERSION);
	blob_put_i64(&sb, res->n);
	blob_put_i64(&sb, res->nr);
	blob_put_i64(&sb, res->N);
	blob_put_i64(&sb, r->done);
	for (int k = 0; k < r->done; k++) {
		blob_put_f64s(&sb, res->x + (size_t)k * res->n, res->n);
		blob_put_i64(&sb, res->ok[k]);
		blob_put_f64s(&sb, res->raw + (size_t)k * res->nr, res->nr);
	}
	blob_put_i64(&sb, real_runs(r));
	blob_put_f64(&sb, r->wall_before + clock_mono_s() - r->t0);
	r->ctx->checkpoint(r->ctx->ud, sb.buf, sb.len);
	strbuf_release(&sb);
}

/* The responses a checkpoint of this design holds; the points go into
 * the evaluator's cache so later hits count as in an uninterrupted run.
 * A checkpoint that does not fit is ignored. */
static void load_resume(struct srun *r)
{
	struct surr_result *res = r->res;
	struct blob_reader br;
	double x[OPTIM_MAX_VAR];
	int k;

	if (!r->ctx->resume)
		return;
	blob_reader_init(&br, r->ctx->resume, r->ctx->resume_len);
	if (blob_get_i64(&br) != SURR_CHECKPOINT_VERSION ||
	    blob_get_i64(&br) != res->n || blob_get_i64(&br) != res->nr ||
	    blob_get_i64(&br) != res->N)
		return;
	k = (int)blob_get_i64(&br);
	if (!blob_ok(&br) || k < 0 || k > res->N)
		return;
	for (int i = 0; i < k; i++) {
		blob_get_f64s(&br, x, res->n);
		if (memcmp(x, res->x + (size_t)i * res->n,
			   sizeof(double) * res->n))
			return;
		res->ok[i] = (int)blob_get_i64(&br);
		blob_get_f64s(&br, res->raw + (size_t)i * res->nr, res->nr);
	}
	r->runs_before = (long)blob_get_i64(&br);
	r->wall_before = blob_get_f64(&br);
	if (!blob_ok(&br)) {
		r->runs_before = 0;
		r->wall_before = 0;
		return;
	}
	for (int i = 0; i < k; i++)
		optim_eval_seed(r->ev, res->x + (size_t)i * res->n,
				res->raw + (size_t)i * res->nr, res->ok[i]);
	r->done = k;
	res->resumed_at = k;
}

static int eval_design(struct srun *r, struct err *e)
{
	struct surr_result *res = r->res;
	int batch = r->workers;
	double f[OPTIM_MAX_OBJ * EXT_MAX_PARALLEL];

	while (r->done < res->N) {
		int m = res->N - r->done < batch ? res->N - r->done : batch;
		const double *x = res->x + (size_t)r->done * res->n;
		optim_eval_points(r->ev, m, x, NULL, f, NULL, NULL);
		if (optim_eval_stopped(r->ev) || study_cancelled(r->ctx))
			return err_set(e, ERR_CANCELLED, "surrogate study "
				       "cancelled");
		for (int i = 0; i < m; i++) {
			int k = r->done + i;
			if (!optim_eval_lookup(r->ev, x + (size_t)i * res->n,
					       res->raw + (size_t)k * res->nr,
					       &res->ok[k]))
				res->ok[k] = 0;
		}
		r->done += m;
		save(r);
		report(r, 1);
	}
	return 0;
}

/* The design's points from p->remote: seeded into the evaluator's cache
 * and counted as the real runs a local evaluation counts (one per point),
 * so what follows -- fit, optimisation, verification, counters -- is
 * that of a local run. */
static int eval_design_remote(struct srun *r, struct err *e)
{
	struct surr_result *res = r->res;
	int from = r->done;

	if (r->done >= res->N)
		return 0;
	if (r->p->remote->run(r->p->remote->ud, r->p, res, r->ctx, e) < 0)
		return -1;
	for (int k = from; k < res->N; k++)
		optim_eval_seed(r->ev, res->x + (size_t)k * res->n,
				res->raw + (size_t)k * res->nr, res->ok[k]);
	r->runs_before += res->N - from;
	r->done = res->N;
	save(r);
	report(r, 1);
	return 0;
}

void surr_metric_range(int metric, double *lo, double *hi)
{
	metric_range(metric_names[metric], lo, hi);
}

static void add_warn(struct surr_result *res, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

static void add_warn(struct surr_result *res, const char *fmt, ...)
{
	char buf[512];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	res->warn = realloc(res->warn, sizeof(char *) * (res->n_warn + 1));
	if (!res->warn)
		abort();
	res->warn[res->n_warn++] = xstrdup(buf);
}

/* One surface per fitted metric over the points that ran. */
static int fit_surfaces(struct srun *r, struct err *e)
{
	struct surr_result *res = r->res;
	int n = res->n, m = 0, rc = 0;
	double *u = xmalloc(sizeof(double) * res->N * n);
	double *y = xmalloc(sizeof(double) * res->N);
	struct surf_opts so;
	enum surf_kind kind = r->p->sp.learn;

	/* a problem built without `learn` means its polynomial */
	if (kind != SURF_KRIGING && kind != SURF_RBF && kind != SURF_AUTO)
		kind = r->p->sp.surface == DOE_LINEAR ? SURF_LINEAR : SURF_QUADRATIC;
	res->n_fit = surr_fit_columns(r->p->opt, res->fit_metric, res->fit_col,
				      res->fit_over);
	res->surf = xcalloc(SURR_MAX_FIT, sizeof(*res->surf));
	for (int k = 0; k < res->N; k++) {
		if (!res->ok[k]) {
			res->n_failed++;
			continue;
		}
		memcpy(u + (size_t)m * n, res->u + (size_t)k * n,
		       sizeof(double) * n);
		m++;
	}
	surf_opts_init(&so);
	so.seed = (uint64_t)r->p->sp.seed;
	so.trend = r->p->sp.trend;
	so.corr = r->p->sp.corr;
	so.kernel = r->p->sp.kernel;
	if (r->p->sp.nugget_set)
		so.nugget = r->p->sp.nugget;
	for (int j = 0; !rc && j < res->n_fit; j++) {
		int c = 0, mj = res->fit_metric[j];
		for (int k = 0; k < res->N; k++)
			if (res->ok[k])
				y[c++] = res->raw[(size_t)k * res->nr + res->fit_col[j]];
		surr_metric_range(mj, &so.lo, &so.hi);
		rc = surf_fit(kind, n, m, u, y, &so, &res->surf[j], e);
		if (!rc && (res->surf[j].kind == SURF_LINEAR ||
			    res->surf[j].kind == SURF_QUADRATIC))
			res->fit[j] = res->surf[j].rsm;
		if (!rc && res->surf[j].note[0])
			add_warn(res, "'%s' surface: %s", metric_names[mj],
				 res->surf[j].note);
		if (rc && res->n_failed) {
			char why[sizeof(e->msg)];
			snprintf(why, sizeof(why), "%s", e->msg);
			err_set(e, ERR_UNUSABLE, "%d of %d design points failed; "
				"the rest cannot fit '%s': %.150s", res->n_failed,
				res->N, metric_names[mj], why);
		}
	}
	free(u);
	free(y);
	return rc;
}

/* The best feasible design point of a one-objective problem. */
static void best_design_point(struct srun *r)
{
	struct surr_result *res = r->res;
	double f[OPTIM_MAX_OBJ], g[OPTIM_MAX_CON], cv, bf = 0, bcv = 0;

	res->best_doe = -1;
	if (optim_nf(&r->real) != 1)
		return;
	for (int k = 0; k < res->N; k++) {
		if (!res->ok[k])
			continue;
		optim_map(&r->real, res->raw + (size_t)k * res->nr, 1, f, g, &cv);
		if (res->best_doe < 0 || optim_better(f[0], cv, bf, bcv) < 0) {
			res->best_doe = k;
			bf = f[0];
			bcv = cv;
		}
	}
}

/* ---- the surfaces as an optim/ problem ---- */

struct surf {
	const struct surr_result *res;
	const struct surr_problem *p;
	const double *lo, *hi;
	const double *z;          /* rel_samples * n_scatter standard normals */
};

/* n * d standard normals from a seeded Latin hypercube. */
static double *normals(int n, int d, uint64_t seed)
{
	double *z = xmalloc(sizeof(double) * (size_t)(n > 0 ? n : 1) * (d > 0 ? d : 1));

	uq_sample(UQ_LATIN_HYPERCUBE, d, n, seed, z);
	for (long i = 0; i < (long)n * d; i++)
		z[i] = uq_norm_inv(z[i]);
	return z;
}

static int cmp_dbl(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* The variables the optimiser moves: the design's (the scattered fields
 * past them stay at their nominal values). */
static int n_design(const struct surr_problem *p)
{
	return p->n_design ? p->n_design : p->opt->n_var;
}

/* The scattered fields of a point at their nominal values. */
static void with_nominal(const struct surr_problem *p, double *x)
{
	for (int i = n_design(p); i < p->opt->n_var; i++)
		x[i] = p->noise_nominal[i - n_design(p)];
}

/* The draws a reliability constraint is taken over: one standard normal
 * per scattered design variable, then per scattered field. */
static int n_draw(const struct surr_problem *p)
{
	return p->n_scatter + p->opt->n_var - n_design(p);
}

/* The design x (its first n_design values) with the scatter of draw
 * z[n_draw] applied: each scattered design variable x (1 + r z), each
 * scattered field its distribution's quantile at Phi(z). */
static void scattered(const struct surr_problem *p, const double *x,
		      const double *z, double *xs)
{
	int nd = n_design(p);

	memcpy(xs, x, sizeof(double) * nd);
	for (int i = 0; i < p->n_scatter; i++) {
		int v = p->scatter_var[i];
		xs[v] = x[v] * (1 + p->scatter_rel[i] * z[i]);
	}
	for (int i = nd; i < p->opt->n_var; i++)
		xs[i] = uq_dist_quantile(&p->noise[i - nd],
					 uq_norm_cdf(z[p->n_scatter + i - nd]));
}

/* Does the value y meet constraint j of o? */
static int con_holds(const struct opt_problem *o, int j, double y)
{
	return isfinite(y) && y != OPTIM_FAILED &&
	       (isnan(o->con_max[j]) || y <= o->con_max[j]) &&
	       (isnan(o->con_min[j]) || y >= o->con_min[j]);
}

/* The reliability constraints on the surfaces at x: into out[k] the
 * rel_prob quantile of the metric's predictions over the draws (the
 * lower quantile for a "min" bound), into pk[k] (if not NULL) the
 * fraction of draws that meet the constraint. */
static void rel_on_surfaces(const struct surf *sf, const double *x, double *out,
			    double *pk)
{
	const struct surr_problem *p = sf->p;
	const struct surr_result *res = sf->res;
	int M = p->rel_samples, n = res->n;
	double *y = xmalloc(sizeof(double) * M * (p->n_rel ? p->n_rel : 1));

	for (int m = 0; m < M; m++) {
		double xs[OPTIM_MAX_VAR], u[OPTIM_MAX_VAR];
		scattered(p, x, sf->z + (size_t)m * n_draw(p), xs);
		doe_encode(n, 1, sf->lo, sf->hi, xs, u);
		for (int k = 0; k < p->n_rel; k++) {
			int j = p->rel_con[k], mj = p->opt->con_metric[j];
			for (int f = 0; f < res->n_fit; f++)
				if (res->fit_metric[f] == mj)
					y[(size_t)k * M + m] = surf_predict(&res->surf[f], u, NULL);
		}
	}
	for (int k = 0; k < p->n_rel; k++) {
		int j = p->rel_con[k], hits = 0;
		double *yk = y + (size_t)k * M, q = p->rel_prob[k];
		for (int m = 0; m < M; m++)
			hits += con_holds(p->opt, j, yk[m]);
		if (pk)
			pk[k] = (double)hits / M;
		qsort(yk, M, sizeof(double), cmp_dbl);
		/* the q quantile against a max, the 1 - q one against a min */
		double h = (M - 1) * (isnan(p->opt->con_max[j]) ? 1 - q : q);
		int lo = (int)floor(h);
		out[k] = lo >= M - 1 ? yk[M - 1] : yk[lo] + (h - lo) * (yk[lo + 1] - yk[lo]);
	}
	free(y);
}

static int surf_eval(void *ud, void *tctx, const double *x, double *raw)
{
	const struct surf *s = ud;
	const struct surr_result *res = s->res;
	double u[OPTIM_MAX_VAR], xa[OPTIM_MAX_VAR];

	(void)tctx;
	memcpy(xa, x, sizeof(double) * n_design(s->p));
	with_nominal(s->p, xa);
	doe_encode(res->n, 1, s->lo, s->hi, xa, u);
	/* the evaluator counts a non-finite output as a failed point: the
	 * metrics without a surface read 0 (and are never reported) */
	for (int k = 0; k < res->nr; k++)
		raw[k] = 0;
	raw[n_metrics()] = 1;   /* a prediction is valid; verify runs the model */
	for (int j = 0; j < res->n_fit; j++)
		raw[res->fit_col[j]] = surf_predict(&res->surf[j], u, NULL);
	/* the reliability constraints read slots after the validity */
	if (s->p->n_rel)
		rel_on_surfaces(s, x, raw + res->nr, NULL);
	return 0;
}

struct surf_host {
	struct optim_eval *ev;    /* on the surfaces */
	struct srun *r;
};

static void host_save(void *ud, const struct strbuf *state)
{
	struct surf_host *sh = ud;

	/* the surfaces are cheap: a resumed study optimises them again */
	(void)state;
	if (study_cancelled(sh->r->ctx)) {
		sh->r->cancelled = 1;
		optim_eval_stop(sh->ev);
	}
}

static void host_report(void *ud, int gen, const struct algo_point *pts,
			int n, int front, int force)
{
	(void)ud, (void)gen, (void)pts, (void)n, (void)front, (void)force;
}

static int host_report_due(void *ud, int gen)
{
	(void)ud, (void)gen;
	return 0;
}

static int optimise_surfaces(struct srun *r, struct err *e)
{
	const struct opt_problem *s = r->p->opt;
	struct surf sf = {r->res, r->p, s->lo, s->hi, NULL};
	struct optim_problem p = r->real;
	struct algo_opts o;
	struct algo_host h;
	struct surf_host sh;
	int rc;

	p.eval = surf_eval;
	p.tctx_new = NULL;
	p.tctx_free = NULL;
	p.ud = &sf;
	p.n_var = n_design(r->p);
	if (r->p->n_rel) {
		sf.z = normals(r->p->rel_samples, n_draw(r->p), (uint64_t)r->p->sp.seed ^ 0x72656c);
		p.n_raw = r->res->nr + r->p->n_rel;
		for (int k = 0; k < r->p->n_rel; k++)
			p.con_raw[r->p->rel_con[k]] = r->res->nr + k;
	}
	opt_algo_opts(s, 0, &o);
	algo_result_init(&r->res->r);
	if (s->algo->prepare)
		s->algo->prepare(&p, &r->res->r);
	sh.ev = optim_eval_new(&p, 1);
	sh.r = r;
	h = (struct algo_host){sh.ev, &o, NULL, 0, host_save, host_report,
			       host_report_due, &sh};
	rc = s->algo->run(&h, &r->res->r);
	optim_eval_free(sh.ev);
	r->res->has_opt = 1;
	/* the points the model verifies: the scattered fields nominal */
	with_nominal(r->p, r->res->r.best.x);
	for (int i = 0; i < r->res->r.n_front; i++)
		with_nominal(r->p, r->res->r.front[i].x);
	if (!rc && r->p->n_rel && r->res->r.has_best) {
		double q[OPTIM_MAX_CON];
		rel_on_surfaces(&sf, r->res->r.best.x, q, r->res->rel_pred_p);
	}
	free((double *)sf.z);
	if (rc)
		return err_set(e, r->cancelled ? ERR_CANCELLED : ERR_INTERNAL,
			       "surrogate optimisation %s", r->cancelled ?
			       "cancelled" : "stopped");
	return 0;
}

/* The points optimised on the surfaces (best, or the front). */
static int predicted_points(const struct surr_result *res,
			    const struct algo_point **pts)
{
	const struct algo_result *a = &res->r;

	*pts = a->has_front ? a->front : &a->best;
	return a->has_front ? a->n_front : a->has_best;
}

/* Warnings where the predictions at the optimum (or the front) are not
 * to be believed: outside a metric's physical range, far from the
 * design, or (kriging) too uncertain. */
static void trust_warnings(struct srun *r)
{
	struct surr_result *res = r->res;
	const struct opt_problem *s = r->p->opt;
	const struct algo_point *pts;
	int np = predicted_points(res, &pts), n_far = 0;
	const char *what = res->r.has_front ? "front points" : "optimum";

	for (int j = 0; j < res->n_fit; j++) {
		int mj = res->fit_metric[j], n_out = 0, n_unc = 0;
		double vmin = INFINITY, vmax = -INFINITY, lo, hi;
		for (int i = 0; i < np; i++) {
			double u[OPTIM_MAX_VAR], sd, y = pts[i].raw[res->fit_col[j]];
			unsigned fl;
			doe_encode(res->n, 1, s->lo, s->hi, pts[i].x, u);
			surf_predict(&res->surf[j], u, &sd);
			fl = surf_trust(&res->surf[j], u, y, sd);
			if (fl & SURF_OUT_OF_RANGE) {
				n_out++;
				vmin = fmin(vmin, y);
				vmax = fmax(vmax, y);
			}
			n_unc += !!(fl & SURF_UNCERTAIN);
			if (j == 0)
				n_far += !!(fl & SURF_FAR);
		}
		surr_metric_range(mj, &lo, &hi);
		if (n_out) {
			add_warn(res, "'%s' is predicted outside its physical range "
				 "[%g, %g] at %d of %d %s (%.4g to %.4g): the "
				 "surface does not hold there", metric_names[mj],
				 lo, hi, n_out, np, what, vmin, vmax);
			for (int k = 0; k < s->n_obj; k++)
				if (s->obj_metric[k] == mj && res->r.has_front)
					res->hv_predicted_untrusted = 1;
		}
		if (n_unc)
			add_warn(res, "'%s': the kriging prediction's standard "
				 "deviation exceeds half the responses' at %d of "
				 "%d %s", metric_names[mj], n_unc, np, what);
	}
	if (n_far)
		add_warn(res, "%d of %d %s lie far from every design point (more "
			 "than twice the design's spacing): their predictions "
			 "are extrapolations", n_far, np, what);
	if (res->hv_predicted_untrusted)
		add_warn(res, "hypervolume_predicted is withheld (null): it would "
			 "be computed on predictions outside their physical range");
}

/* The reference of the verified hypervolume, by NSGA-II's rule on the
 * verified values (optim/nsga2.c): the problem's reference, else a
 * constraint's bound on the objective, else the nadir of the points plus
 * 10 % of their span (minimised units). */
static void verified_reference(const struct srun *r, const double *F, int n,
			       int nf, double *ref)
{
	const struct optim_problem *p = &r->real;
	const struct opt_problem *s = r->p->opt;

	for (int i = 0; i < nf; i++) {
		double sign = p->obj_sign[i], lo = INFINITY, hi = -INFINITY, span;
		int found = 0;
		if (s->has_ref) {
			ref[i] = sign * s->ref[i];
			continue;
		}
		for (int j = 0; j < p->n_con; j++) {
			double bound = sign > 0 ? p->con_hi[j] : p->con_lo[j];
			if (p->con_raw[j] == p->obj_raw[i] && !isnan(bound)) {
				ref[i] = sign * bound;
				found = 1;
			}
		}
		if (found)
			continue;
		for (int k = 0; k < n; k++) {
			lo = fmin(lo, F[(size_t)k * nf + i]);
			hi = fmax(hi, F[(size_t)k * nf + i]);
		}
		if (n == 0) {
			ref[i] = 0;
			continue;
		}
		span = hi - lo > 0 ? hi - lo : (fabs(hi) > 0 ? fabs(hi) : 1);
		ref[i] = hi + 0.1 * span;
	}
}

/* After the verification: a front keeps the verified runs that are ok,
 * feasible and not dominated by another verified run, with their
 * hypervolume; predictions the runs contradict by more than 10 % are
 * said. */
static void check_verified(struct srun *r)
{
	struct surr_result *res = r->res;
	const struct algo_point *pts;
	int np = predicted_points(res, &pts), nf = optim_nf(&r->real);
	const char *what = res->r.has_front ? "front points" : "optimum";

	for (int j = 0; j < res->n_fit; j++) {
		int mj = res->fit_metric[j], n_off = 0;
		double worst = 0;
		for (int i = 0; i < np && i < res->n_ver; i++) {
			int cj = res->fit_col[j];
			double v = res->ver[i].raw[cj], p = pts[i].raw[cj], rel;
			if (!res->ver[i].ok || !isfinite(v) || v == EXT_MISSING)
				continue;
			rel = fabs(p - v) / fmax(fabs(v), 1e-300);
			if (rel > 0.10) {
				n_off++;
				worst = fmax(worst, rel);
			}
		}
		if (n_off)
			add_warn(res, "'%s': the verification runs differ from the "
				 "predictions by more than 10 %% at %d of %d %s (up "
				 "to %.0f %%)", metric_names[mj], n_off, np, what,
				 100 * worst);
	}
	res->hv_verified = NAN;
	if (!res->r.has_front)
		return;
	{
		double *F = xmalloc(sizeof(double) * (res->n_ver + 1) * nf);
		double ref[OPTIM_MAX_OBJ], g[OPTIM_MAX_CON], cv;
		int *idx = xmalloc(sizeof(int) * (res->n_ver + 1));
		int *keep = xmalloc(sizeof(int) * (res->n_ver + 1)), m = 0;
		res->ver_keep = xcalloc(res->n_ver + 1, sizeof(int));
		for (int i = 0; i < res->n_ver; i++) {
			if (!res->ver[i].ok || !res->ver[i].feasible)
				continue;
			optim_map(&r->real, res->ver[i].raw, 1, F + (size_t)m * nf, g, &cv);
			if (cv > 0)
				continue;
			idx[m++] = i;
		}
		front_filter(F, m, nf, keep);
		res->n_kept = 0;
		for (int k = 0; k < m; k++)
			if (keep[k]) {
				res->ver_keep[idx[k]] = 1;
				memmove(F + (size_t)res->n_kept * nf, F + (size_t)k * nf,
					sizeof(double) * nf);
				res->n_kept++;
			}
		verified_reference(r, F, res->n_kept, nf, ref);
		res->hv_verified = front_hypervolume(F, res->n_kept, nf, ref);
		if (res->n_kept < res->n_ver)
			add_warn(res, "%d of %d front points are infeasible once "
				 "verified or dominated by another verified run: "
				 "'front' lists the %d that are not (the others are "
				 "in 'front_dropped')", res->n_ver - res->n_kept,
				 res->n_ver, res->n_kept);
		free(F);
		free(idx);
		free(keep);
	}
}

/* The reliability constraints at the optimum with the real model: P of
 * each over rel_verify scattered runs, its Wilson interval. */
static int verify_reliability(struct srun *r, struct err *e)
{
	const struct surr_problem *p = r->p;
	struct surr_result *res = r->res;
	int M = p->rel_verify, n = res->n, nr = res->nr;
	double *z = normals(M, n_draw(p), (uint64_t)p->sp.seed ^ 0x766572);
	double *x = xmalloc(sizeof(double) * M * n), *raw = xmalloc(sizeof(double) * nr);
	double *f = xmalloc(sizeof(double) * M * OPTIM_MAX_OBJ);
	int hits[OPTIM_MAX_CON] = {0}, runs = 0;

	int outside = 0;

	for (int m = 0; m < M; m++) {
		scattered(p, res->r.best.x, z + (size_t)m * n_draw(p), x + (size_t)m * n);
		for (int i = 0; i < n; i++)
			outside |= x[(size_t)m * n + i] < p->opt->lo[i] ||
				   x[(size_t)m * n + i] > p->opt->hi[i];
	}
	for (int m = 0; m < M; m += r->workers) {
		int b = M - m < r->workers ? M - m : r->workers;
		optim_eval_points(r->ev, b, x + (size_t)m * n, NULL, f, NULL, NULL);
		if (optim_eval_stopped(r->ev) || study_cancelled(r->ctx))
			break;
	}
	for (int m = 0; m < M; m++) {
		int ok;
		if (!optim_eval_lookup(r->ev, x + (size_t)m * n, raw, &ok) || !ok)
			continue;
		runs++;
		for (int k = 0; k < p->n_rel; k++)
			hits[k] += con_holds(p->opt, p->rel_con[k],
					     raw[p->opt->con_metric[p->rel_con[k]]]);
	}
	for (int k = 0; k < p->n_rel; k++) {
		int j = p->rel_con[k];
		res->rel_runs[k] = runs;
		res->rel_p[k] = runs ? (double)hits[k] / runs : NAN;
		uq_wilson(hits[k], runs, 1.959963984540054, &res->rel_ci[k][0], &res->rel_ci[k][1]);
		if (runs && (res->rel_pred_p[k] < res->rel_ci[k][0] ||
			     res->rel_pred_p[k] > res->rel_ci[k][1]))
			add_warn(res, "'%s': the surfaces predict it holds with probability "
				 "%.3f, outside the verification's interval [%.3f, %.3f]%s",
				 metric_names[p->opt->con_metric[j]], res->rel_pred_p[k],
				 res->rel_ci[k][0], res->rel_ci[k][1], outside ?
				 ": the scatter reaches beyond the design's box, where the "
				 "surfaces extrapolate" : "");
		if (!(res->rel_p[k] >= p->rel_prob[k]))
			add_warn(res, "'%s' holds with probability %.3f [%.3f, %.3f] over %d "
				 "verification runs, below the required %g (predicted on the "
				 "surfaces: %.3f)", metric_names[p->opt->con_metric[j]],
				 res->rel_p[k], res->rel_ci[k][0], res->rel_ci[k][1], runs,
				 p->rel_prob[k], res->rel_pred_p[k]);
	}
	free(z);
	free(x);
	free(raw);
	free(f);
	if (optim_eval_stopped(r->ev) || study_cancelled(r->ctx))
		return err_set(e, ERR_CANCELLED, "surrogate study cancelled");
	return 0;
}

/* The optimum, or each front point, run with the real model. */
static int verify(struct srun *r, struct err *e)
{
	struct surr_result *res = r->res;
	const struct algo_result *a = &res->r;
	int n = a->has_front ? a->n_front : a->has_best, nv = res->n;
	double *x = xmalloc(sizeof(double) * (n ? n : 1) * nv);
	double *f = xmalloc(sizeof(double) * (n ? n : 1) * OPTIM_MAX_OBJ);
	double *cv = xmalloc(sizeof(double) * (n ? n : 1));

	for (int i = 0; i < n; i++)
		memcpy(x + (size_t)i * nv, a->has_front ? a->front[i].x : a->best.x,
		       sizeof(double) * nv);
	optim_eval_points(r->ev, n, x, NULL, f, NULL, cv);
	res->ver = xcalloc(n ? n : 1, sizeof(*res->ver));
	for (int i = 0; i < n; i++)
		algo_point_of(r->ev, x + (size_t)i * nv, cv[i], &res->ver[i]);
	res->n_ver = n;
	free(x);
	free(f);
	free(cv);
	if (optim_eval_stopped(r->ev))
		return err_set(e, ERR_CANCELLED, "surrogate study cancelled");
	return 0;
}

static void alloc_result(const struct surr_problem *p, struct surr_result *res)
{
	const struct opt_problem *s = p->opt;

	memset(res, 0, sizeof(*res));
	algo_result_init(&res->r);
	res->n = s->n_var;
	res->N = surr_points(p);
	/* the metrics, the run's validity, then (load cases) the outputs
	 * that read one case or the mean (optimize.h) */
	res->nr = surr_raw_count(s);
	res->x = xmalloc(sizeof(double) * res->N * res->n);
	res->u = xmalloc(sizeof(double) * res->N * res->n);
	res->raw = xcalloc((size_t)res->N * res->nr, sizeof(double));
	res->ok = xcalloc(res->N, sizeof(int));
	res->why = xcalloc(res->N, sizeof(char *));
	res->best_doe = -1;
	res->resumed_at = -1;
	res->hv_verified = NAN;
	res->d_efficiency = surr_design_coded(p, res->u);
	doe_decode(res->n, res->N, s->lo, s->hi, res->u, res->x);
}

static int bind_real(struct srun *r, struct err *e)
{
	if (r->p->ext) {
		r->xb = ext_bind(r->p->ext, r->p->opt, &r->real, e);
		return r->xb ? 0 : -1;
	}
	r->ob = opt_bind(r->p->opt, &r->real);
	return 0;
}

/* The external solver's reasons for the design points that failed. */
static void keep_reasons(struct srun *r)
{
	struct surr_result *res = r->res;

	if (!r->xb)
		return;
	for (int k = 0; k < ext_n_failed(r->xb); k++) {
		int i;
		const char *why;
		ext_failed(r->xb, k, &i, &why);
		if (i >= 0 && i < res->N && !res->why[i])
			res->why[i] = xstrdup(why);
	}
}

static int run_stages(struct srun *r, struct err *e)
{
	if ((r->p->remote ? eval_design_remote(r, e) : eval_design(r, e)) ||
	    fit_surfaces(r, e))
		return -1;
	best_design_point(r);
	if (r->p->doe_only)
		return 0;
	r->stage = 1;
	report(r, 1);
	if (optimise_surfaces(r, e))
		return -1;
	trust_warnings(r);
	r->stage = 2;
	if (r->p->sp.verify && verify(r, e))
		return -1;
	if (r->p->sp.verify && r->p->n_rel && r->res->r.has_best &&
	    verify_reliability(r, e))
		return -1;
	if (r->p->sp.verify)
		check_verified(r);
	return 0;
}

int surr_run(const struct surr_problem *p, const struct study_ctx *c,
	     struct surr_result *res, struct err *e)
{
	struct srun r;
	int rc;

	memset(&r, 0, sizeof(r));
	r.p = p;
	r.ctx = c;
	r.res = res;
	r.t0 = clock_mono_s();
	r.last_progress = r.t0 - 1;
	alloc_result(p, res);
	if (bind_real(&r, e)) {
		surr_result_release(res);
		return -1;
	}
	/* an external solver runs "parallel" processes at a time */
	r.workers = p->ext ? p->ext->parallel : c->workers > 0 ? c->workers : 1;
	if (r.workers > EXT_MAX_PARALLEL)
		r.workers = EXT_MAX_PARALLEL;
	r.ev = optim_eval_new(&r.real, r.workers);
	if (r.xb)
		ext_set_design(r.xb, res->x, res->N);
	optim_eval_set_tick(r.ev, tick, &r, 0.25);
	load_resume(&r);
	rc = run_stages(&r, e);
	keep_reasons(&r);
	res->evaluations = real_runs(&r);
	res->wall_s = r.wall_before + clock_mono_s() - r.t0;
	if (!rc)
		report(&r, 1);
	optim_eval_free(r.ev);
	r.ev = NULL;
	opt_binding_free(r.ob);
	ext_binding_free(r.xb);
	if (rc)
		surr_result_release(res);
	return rc;
}

void surr_result_release(struct surr_result *res)
{
	free(res->x);
	free(res->u);
	free(res->raw);
	free(res->ok);
	for (int k = 0; res->why && k < res->N; k++)
		free(res->why[k]);
	free(res->why);
	free(res->ver);
	free(res->ver_keep);
	free(res->front_iter);
	for (int k = 0; res->iter && k < res->n_iter; k++)
		surr_result_release(&res->iter[k].res);
	free(res->iter);
	for (int j = 0; res->surf && j < SURR_MAX_FIT; j++)
		surf_release(&res->surf[j]);
	free(res->surf);
	for (int k = 0; k < res->n_warn; k++)
		free(res->warn[k]);
	free(res->warn);
	algo_result_release(&res->r);
	memset(res, 0, sizeof(*res));
}

/* ---- one shard of the design (an executor's task) ---- */

int surr_n_raw(void)
{
	return n_metrics() + 1;
}

/* Reasons of the failed points of [first, end) from the solver. */
static void range_reasons(const struct ext_binding *xb, int first, int end,
			  char **why)
{
	for (int k = 0; xb && k < ext_n_failed(xb); k++) {
		int i;
		const char *w;
		ext_failed(xb, k, &i, &w);
		if (i >= first && i < end && !why[i - first])
			why[i - first] = xstrdup(w);
	}
}

int surr_eval_range(const struct surr_problem *p, int first, int end, int workers,
		    double *raw, int *ok, char **why, struct err *e)
{
	struct surr_result res;
	struct srun r = {.p = p, .res = &res};
	double f[OPTIM_MAX_OBJ * EXT_MAX_PARALLEL];

	alloc_result(p, &res);
	assert(first >= 0 && first <= end && end <= res.N);
	if (bind_real(&r, e)) {
		surr_result_release(&res);
		return -1;
	}
	workers = p->ext ? p->ext->parallel : workers > 0 ? workers : 1;
	workers = workers < EXT_MAX_PARALLEL ? workers : EXT_MAX_PARALLEL;
	r.ev = optim_eval_new(&r.real, workers);
	if (r.xb)
		ext_set_design(r.xb, res.x, res.N);
	for (int k = first; k < end; k += workers) {
		int m = end - k < workers ? end - k : workers;
		optim_eval_points(r.ev, m, res.x + (size_t)k * res.n, NULL, f, NULL, NULL);
	}
	for (int k = first; k < end; k++) {
		why[k - first] = NULL;
		if (!optim_eval_lookup(r.ev, res.x + (size_t)k * res.n,
				       raw + (size_t)(k - first) * res.nr, &ok[k - first]))
			ok[k - first] = 0;
	}
	range_reasons(r.xb, first, end, why);
	optim_eval_free(r.ev);
	opt_binding_free(r.ob);
	ext_binding_free(r.xb);
	surr_result_release(&res);
	return 0;
}

void *opt_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e)
{
	const struct opt_study *st = problem;
	struct opt_study_result *r = xcalloc(1, sizeof *r);
	int rc;

	r->surrogate = st->surrogate;
	rc = !st->surrogate ? opt_run(&st->opt, c, &r->opt, e) :
	     st->sp.sequential && !st->sp.doe_only ? surr_seq_run(&st->sp, c, &r->surr, e) :
	     surr_run(&st->sp, c, &r->surr, e);
	if (rc == 0)
		return r;
	free(r);
	return NULL;
}

void opt_study_result_free(struct opt_study_result *r)
{
	if (!r)
		return;
	if (r->surrogate)
		surr_result_release(&r->surr);
	else
		opt_result_release(&r->opt);
	free(r);
}
