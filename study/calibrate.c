/*
 * This file contains the calibration run (calibrate.h): the residuals of
 * one case at one point, the least-squares search over them
 * (optim/lsq.h: the cases of a point run in parallel), the report of
 * every residual at the start and at the fit, and the fitted data rows.
 *
 * Derivative-free because a response such as a peak time moves in steps
 * of the sampling interval and the model rejects curves that break its
 * rules (steeper than the unloading slope, deflections out of order): a
 * rejected point scores a large constant, which BOBYQA's trust region
 * steps back from.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "calibrate.h"
#include "../signal/j211.h"
#include "quantity.h"
#include "../common/blob.h"
#include "../common/clock.h"

void cal_problem_release(struct cal_problem *p)
{
	for (int c = 0; c < p->n_cases; c++) {
		for (int k = 0; k < p->cs[c].n_targets; k++) {
			free(p->cs[c].tg[k].pulse_t);
			free(p->cs[c].tg[k].pulse_g);
			p->cs[c].tg[k].pulse_t = p->cs[c].tg[k].pulse_g = NULL;
		}
	}
}

void cal_result_init(struct cal_result *r)
{
	memset(r, 0, sizeof(*r));
}

void cal_result_release(struct cal_result *r)
{
	free(r->cases);
	free(r->data);
	cal_result_init(r);
}

/* ---- one case at one point ---- */

/* What every thread reads and counts (the least-squares ud). */
struct cal_shared {
	const struct cal_problem *p;
	atomic_long invalid;             /* case runs that were not valid */
};

/* What one thread runs a case with. */
struct cal_tctx {
	struct solver *s;
	struct sim r;
	double *data;                    /* the copy of the model data varied */
};

static void *tctx_new(void *ud)
{
	const struct cal_problem *p = ((struct cal_shared *)ud)->p;
	struct cal_tctx *t = xcalloc(1, sizeof(*t));

	t->s = solver_new();
	sim_init(&t->r);
	if (p->has_data && p->base.model_data) {
		/* all of it (a kamal vehicle's lateral shares too) */
		t->data = xmalloc(p->base.model->data_size);
	}
	return t;
}

static void tctx_free(void *ud, void *tctx)
{
	struct cal_tctx *t = tctx;

	(void)ud;
	sim_release(&t->r);
	solver_free(t->s);
	free(t->data);
	free(t);
}

/* Set up case c at variables x on scenario sc; 0 ok, -1 rejected. */
static int case_scenario(const struct cal_problem *p, struct cal_tctx *t,
			 int c, const double *x, struct scenario *sc)
{
	const struct model *m = p->base.model;
	struct err e;

	*sc = p->base;
	if (t->data) {
		memcpy(t->data, p->base.model_data, m->data_size);
		sc->model_data = t->data;
	}
	if (scenario_set(sc, "speed_kmh", p->cs[c].speed_kmh, &e))
		return -1;
	for (int k = 0; k < p->cs[c].n_set; k++)
		if (scenario_set(sc, p->cs[c].set_name[k], p->cs[c].set_value[k], &e))
			return -1;
	for (int i = 0; i < p->n_vars; i++) {
		if (scenario_set(sc, p->var[i], x[i], &e))
			return -1;
		const char *n = strncmp(p->var[i], "params.", 7) ? p->var[i] : p->var[i] + 7;
		int ip = model_param_index(m, n);
		if (t->data && ip >= 0 && ip < p->data_rows)
			t->data[ip] = x[i];
	}
	return 0;
}

int cal_case_scenario(const struct cal_problem *p, int c, const double *x,
		      struct scenario *sc, double *data)
{
	struct cal_tctx t = {.data = p->has_data && p->base.model_data ? data : NULL};

	return case_scenario(p, &t, c, x, sc);
}

/* Body deceleration at t (g) from the samples dg[] of the trace's time
 * axis, linear between samples. */
static double decel_at(const struct trace *tr, const double *dg, double t)
{
	if (tr->n == 0 || t <= tr->t[0])
		return tr->n ? dg[0] : 0;
	if (t >= tr->t[tr->n - 1])
		return dg[tr->n - 1];
	double dt = tr->t[1] - tr->t[0];
	int i = (int)floor((t - tr->t[0]) / dt);
	if (i >= tr->n - 1)
		i = tr->n - 2;
	double w = (t - tr->t[i]) / (tr->t[i + 1] - tr->t[i]);
	return dg[i] + w * (dg[i + 1] - dg[i]);
}

/* The body deceleration of a run in g, filtered with class cfc (0: as
 * sampled) like the measured pulse it is compared with; malloc'd. */
static double *model_decel(const struct trace *tr, int cfc)
{
	int nm = tr->n_masses, n = tr->n > 0 ? tr->n : 1;
	double *dg = xmalloc(sizeof(double) * (size_t)n), *f;
	struct err e;

	for (int i = 0; i < tr->n; i++)
		dg[i] = -tr->a[i * nm] / G_ACCEL;
	if (!cfc || tr->n < 2)
		return dg;
	f = xmalloc(sizeof(double) * (size_t)n);
	if (j211_filter(cfc, tr->t[1] - tr->t[0], dg, tr->n, f, &e) == 0) {
		free(dg);
		return f;
	}
	free(f);
	return dg;      /* sampled too coarsely for the class: unfiltered */
}

/* The ISO/TS 18571 rating of the deceleration dg of run tr against
 * target pulse t, on the run's samples within the pulse's span (every
 * k-th when they are more than the rating takes).  0, or -1 (no common
 * span, a zero pulse). */
static int pulse_rating(const struct cal_target *t, const struct trace *tr, const double *dg,
			struct iso18571 *r)
{
	double lo = t->pulse_t[0], hi = t->pulse_t[t->pulse_n - 1], *c, *m;
	int n = 0, i0 = -1, stride = 1, j = 0, rc;
	struct err e;

	for (int i = 0; i < tr->n; i++)
		if (tr->t[i] >= lo && tr->t[i] <= hi) {
			if (i0 < 0)
				i0 = i;
			n++;
		}
	if (n < 3)
		return -1;
	while (n / stride > ISO18571_MAX_SAMPLES)
		stride++;
	c = xmalloc(sizeof(double) * 2 * (size_t)n);
	m = c + n;
	for (int k = 0, i = i0; k * stride < n; k++, i += stride) {
		double ti = tr->t[i];
		while (j + 1 < t->pulse_n - 1 && t->pulse_t[j + 1] < ti)
			j++;
		double w = t->pulse_t[j + 1] > t->pulse_t[j] ?
			   (ti - t->pulse_t[j]) / (t->pulse_t[j + 1] - t->pulse_t[j]) : 0;
		c[k] = t->pulse_g[j] + fmin(fmax(w, 0), 1) * (t->pulse_g[j + 1] - t->pulse_g[j]);
		m[k] = dg[i];
	}
	rc = iso18571_rate_grid(c, m, (n + stride - 1) / stride, r, &e);
	free(c);
	return rc;
}

/* Residuals res[n_targets] of case c on run r, and (model may be NULL)
 * the modelled quantity or a pulse's RMS error of each (for an iso18571
 * pulse: its rating); ratings (may be NULL) the pulses' ratings. */
static void case_residuals(const struct cal_problem *p, int c,
			   const struct sim *r, double *res, double *model,
			   struct cal_residual *ratings)
{
	const struct cal_case *cs = &p->cs[c];

	for (int k = 0; k < cs->n_targets; k++) {
		const struct cal_target *t = &cs->tg[k];
		if (t->pulse_n) {
			double s2 = 0, w = t->weight / (t->scale * sqrt(t->pulse_n));
			double *dg = model_decel(&r->tr, t->cfc);
			struct iso18571 iso;
			int rated = (t->iso18571 || ratings) && t->pulse_n >= 2 &&
				    pulse_rating(t, &r->tr, dg, &iso) == 0;
			for (int j = 0; j < t->pulse_n; j++) {
				double d = decel_at(&r->tr, dg, t->pulse_t[j]) - t->pulse_g[j];
				s2 += d * d;
			}
			free(dg);
			if (ratings) {
				ratings[k].has_rating = rated;
				if (rated)
					ratings[k].rating = iso;
			}
			if (t->iso18571) {
				/* no rating (no common span): the worst */
				double R = rated ? iso.overall : 0;
				res[k] = t->weight * (1 - R) / t->scale;
				if (model)
					model[k] = R;
				continue;
			}
			/* one residual: the RMS error, the pulse weighs as one */
			res[k] = w * sqrt(s2);
			if (model)
				model[k] = sqrt(s2 / t->pulse_n);
			continue;
		}
		double q = 0;
		quantity_get(r, t->quantity, &q);
		res[k] = t->weight * (q - t->value) / t->scale;
		if (model)
			model[k] = q;
	}
}

/* The least-squares evaluator's callback: case `group` at x. */
static int case_eval(void *ud, void *tctx, const double *x, int group,
		     double *res)
{
	struct cal_shared *sh = ud;
	const struct cal_problem *p = sh->p;
	struct cal_tctx *t = tctx;
	struct scenario sc;
	struct err e;

	if (case_scenario(p, t, group, x, &sc) || sim_run(&sc, t->s, &t->r, &e))
		return -1;
	/* an invalid run (through the barrier, unfinished) can fit a
	 * target by accident: with require_valid it scores as rejected */
	if (!t->r.val.valid) {
		atomic_fetch_add(&sh->invalid, 1);
		if (p->require_valid)
			return -1;
	}
	case_residuals(p, group, &t->r, res, NULL, NULL);
	return 0;
}

/* ---- the report ---- */

static void report_target(const struct cal_target *t, double res, double mod,
			  struct cal_residual *out)
{
	out->model = mod;
	out->residual = res;
	out->has_relative = !t->pulse_n && t->value != 0;
	out->relative_error = out->has_relative ? (mod - t->value) / fabs(t->value) : 0;
	out->within = -1;
	if (t->has_tol) {
		double dev = t->iso18571 ? (1 - mod) / t->scale : t->pulse_n ? mod / t->scale
									: fabs(mod - t->value) / t->scale;
		out->within = dev <= t->tol;
	}
}

/* Every residual of every case at x into cases[n_cases], their sum of
 * squares into *fsum.  0 / -1 with e set when the model rejects x. */
static int report(const struct cal_problem *p, struct cal_tctx *t,
		  const double *x, struct cal_case_result *cases, double *fsum,
		  struct err *e)
{
	*fsum = 0;
	for (int c = 0; c < p->n_cases; c++) {
		struct scenario sc;
		double res[CAL_MAX_TARGETS], mod[CAL_MAX_TARGETS];
		if (case_scenario(p, t, c, x, &sc) || sim_run(&sc, t->s, &t->r, e)) {
			if (!e->msg[0])
				err_set(e, ERR_UNUSABLE, "the model rejects the fitted values");
			return -1;
		}
		struct cal_residual rated[CAL_MAX_TARGETS];
		memset(rated, 0, sizeof(rated));
		case_residuals(p, c, &t->r, res, mod, rated);
		for (int k = 0; k < p->cs[c].n_targets; k++) {
			report_target(&p->cs[c].tg[k], res[k], mod[k], &cases[c].res[k]);
			cases[c].res[k].has_rating = p->cs[c].tg[k].pulse_n && rated[k].has_rating;
			cases[c].res[k].rating = rated[k].rating;
			*fsum += res[k] * res[k];
		}
		cases[c].mi = t->r.mi;
		cases[c].mi.data = NULL; /* the thread's copy, gone with it */
		cases[c].mx = t->r.mx;
		cases[c].valid = t->r.val.valid;
	}
	return 0;
}

/* The fitted parameter values of case 0 (full size, scales not folded):
 * the varied data copy, or the model instance; NULL if x is rejected. */
static double *fitted_data(const struct cal_problem *p, struct cal_tctx *t,
			   const double *x)
{
	const struct model *m = p->base.model;
	struct scenario sc;

	if (!p->has_data || case_scenario(p, t, 0, x, &sc))
		return NULL;
	double *vals = xmalloc(sizeof(double) * (size_t)m->n_params);
	if (t->data) {
		memcpy(vals, t->data, sizeof(double) * (size_t)m->n_params);
	} else {
		struct model_inst *mi = xmalloc(sizeof(*mi));
		model_inst_prepare(mi, m, sc.speed_kmh, 0, sc.params, sc.params_set,
				   sc.design, NULL);
		memcpy(vals, mi->p, sizeof(double) * (size_t)m->n_params);
		free(mi);
	}
	return vals;
}

/* ---- progress, cancellation, checkpoints ---- */

struct cal_run {
	const struct cal_problem *p;
	const struct study_ctx *c;
	double t0, last_progress;
};

/* Evaluations the options plan: every phase's budget (as
 * api/calibration.c's cost, without the cases). */
static long cal_planned(const struct cal_problem *p)
{
	return p->opt.max_evals * (1 + p->opt.restarts) + p->opt.polish_evals;
}

static int cal_tick(void *ud, const struct lsq_state *st)
{
	struct cal_run *cr = ud;
	double now = clock_mono_s();
	int stop = study_cancelled(cr->c);

	if (cr->c->progress && now - cr->last_progress > 1.0) {
		struct cal_snapshot snap = {.objective = st->best_f, .evaluations = st->evals};
		struct study_progress pr = {.done = st->evals,
			.planned = cal_planned(cr->p), .n_stages = 1,
			.elapsed_s = now - cr->t0, .eta_s = -1, .snapshot = &snap};
		cr->last_progress = now;
		study_report(cr->c, &pr);
	}
	return stop;
}

static void cal_checkpoint(void *ud, const struct lsq_state *st)
{
	struct cal_run *cr = ud;
	struct strbuf b = STRBUF_INIT;

	if (!cr->c->checkpoint)
		return;
	blob_put_i64(&b, cr->p->n_vars);
	blob_put_i64(&b, cr->p->n_cases);
	blob_put_i64(&b, st->phase);
	blob_put_i64(&b, st->evals);
	blob_put_f64(&b, st->best_f);
	blob_put_i64(&b, st->status);
	blob_put_f64s(&b, st->best_x, (size_t)cr->p->n_vars);
	cr->c->checkpoint(cr->c->ud, b.buf, b.len);
	strbuf_release(&b);
}

/* The state saved after a phase, if c->resume holds one for p. */
static void cal_resume(const struct cal_problem *p, const struct study_ctx *c,
		       struct lsq_state *st)
{
	struct blob_reader r;
	struct lsq_state s = *st;

	if (!c->resume)
		return;
	blob_reader_init(&r, c->resume, c->resume_len);
	int nv = (int)blob_get_i64(&r), nc = (int)blob_get_i64(&r);
	s.phase = (int)blob_get_i64(&r);
	s.evals = (long)blob_get_i64(&r);
	s.best_f = blob_get_f64(&r);
	s.status = (int)blob_get_i64(&r);
	if (nv != p->n_vars || nc != p->n_cases)
		return;
	blob_get_f64s(&r, s.best_x, (size_t)nv);
	if (blob_ok(&r) && s.phase >= 1 && s.evals >= 1)
		*st = s;
}

/* ---- the run ---- */

static void lsq_bind(struct cal_shared *sh, struct lsq_problem *lp)
{
	const struct cal_problem *p = sh->p;

	memset(lp, 0, sizeof(*lp));
	lp->n_var = p->n_vars;
	memcpy(lp->lo, p->lo, sizeof(p->lo));
	memcpy(lp->hi, p->hi, sizeof(p->hi));
	memcpy(lp->x0, p->x0, sizeof(p->x0));
	lp->n_groups = p->n_cases;
	for (int c = 0; c < p->n_cases; c++)
		lp->n_res[c] = p->cs[c].n_targets;
	lp->eval = case_eval;
	lp->tctx_new = tctx_new;
	lp->tctx_free = tctx_free;
	lp->ud = sh;
	lp->rejected = CAL_REJECTED;
}

int cal_run(const struct cal_problem *p, const struct study_ctx *c,
	    struct cal_result *res, struct err *e)
{
	struct cal_run cr = {.p = p, .c = c, .t0 = clock_mono_s()};
	struct lsq_hooks hooks = {.tick = cal_tick, .phase_done = cal_checkpoint, .ud = &cr};
	struct lsq_problem lp;
	struct lsq_state st;
	struct cal_shared sh = {.p = p};
	struct cal_tctx *t = tctx_new(&sh);
	int rc = -1;

	res->cases = xcalloc((size_t)p->n_cases, sizeof(*res->cases));
	if (report(p, t, p->x0, res->cases, &res->objective_start, e))
		goto out;
	lsq_bind(&sh, &lp);
	lsq_state_init(&st, &lp);
	cal_resume(p, c, &st);
	int stopped = lsq_run(&lp, &p->opt, c->workers, &hooks, &st);
	res->evaluations = st.evals;
	res->invalid_runs = atomic_load(&sh.invalid);
	res->status = st.status;
	if (stopped) {
		err_set(e, ERR_CANCELLED, "calibration cancelled after %ld evaluations",
			st.evals);
		goto out;
	}
	if (!isfinite(st.best_f)) {
		err_set(e, ERR_INTERNAL, "calibration failed (nlopt status %d)", st.status);
		goto out;
	}
	/* the fit is over: what it took is what was planned */
	struct cal_snapshot snap = {.objective = st.best_f, .evaluations = st.evals};
	struct study_progress pr = {.done = st.evals, .planned = st.evals, .n_stages = 1,
		.elapsed_s = clock_mono_s() - cr.t0, .eta_s = 0, .snapshot = &snap};
	study_report(c, &pr);
	memcpy(res->x, st.best_x, sizeof(double) * (size_t)p->n_vars);
	if (report(p, t, res->x, res->cases, &res->objective, e))
		goto out;
	res->valid = 1;
	for (int c = 0; c < p->n_cases; c++)
		res->valid &= res->cases[c].valid;
	res->data = fitted_data(p, t, res->x);
	res->wall_s = clock_mono_s() - cr.t0;
	rc = 0;
out:
	tctx_free(NULL, t);
	return rc;
}

void *cal_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e)
{
	struct cal_result *r = xmalloc(sizeof *r);

	cal_result_init(r);
	if (cal_run(problem, c, r, e) == 0)
		return r;
	cal_result_free(r);
	return NULL;
}

void cal_result_free(struct cal_result *r)
{
	if (!r)
		return;
	cal_result_release(r);
	free(r);
}
