/*
 * This file contains the CVODE driver (SUNDIALS CVODE).
 *
 * Method: variable-order Adams-Moulton with fixed-point iteration -- the
 * models are small and mildly stiff at most (an end stop of 15 MN/m on a
 * 50 kg bumper: omega ~ 550 rad/s, far below 1/h), so no Jacobian is
 * needed.  The integrator runs in one-step mode with a stop time at
 * end_time_s.
 *
 * Energies.  Each element's dissipated energy (and its viscous part) is a
 * quadrature, E' = P(y).  They are carried as extra components of the one
 * CVODE vector, [y | E], with an absolute tolerance so large that they take
 * no part in step-size or convergence control: CVODE integrates them with
 * the same Adams formulas on the steps the state chooses, exactly as its
 * quadrature option does, at half the vector operations of a separate
 * quadrature vector on these tiny systems.
 *
 * Sampling.  Every output sample is CVODE's own interpolating polynomial
 * of the step that contains it (see taylor_load).  At every root of the
 * model's switching functions the mode is updated and CVODE is
 * re-initialised, so no step straddles a switch.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include "solve.h"
#include "../common/clock.h"

/* Adams' largest order. */
#define SOLVE_MAX_ORDER 12
/* absolute tolerance of the energy components: out of error control */
#define ENERGY_ATOL 1e30

struct solver {
	SUNContext ctx;
	void *cv;
	N_Vector y, ytmp, atol;
	/* derivatives of the interpolant at the step end, k = 0..order */
	N_Vector dy[SOLVE_MAX_ORDER + 1];
	double *py[SOLVE_MAX_ORDER + 1];
	SUNNonlinearSolver nls;
	SUNMatrix A;        /* BDF: dense Jacobian and its solver */
	SUNLinearSolver ls;
	int bdf;            /* the method of the CVODE memory */
	int n, nq;          /* state size, energy components after it */
	/* the run in progress, for the callbacks */
	struct model_inst *mi;
	struct model_mode md;
	int rhs_failed;
};

void solve_opts_default(struct solve_opts *o)
{
	o->end_time_s = 0.2;
	o->sample_rate_hz = 10000;
	o->rtol = 1e-6;
	o->atol = 1e-8;
	o->max_step_s = 2e-3;
	o->max_steps = 200000; /* ~1000x a crash's need: a bound on a pathological run */
	o->stiff_steps = 20000; /* Adams past this: stiff, switch to BDF */
	o->max_switches = 10000;
}

void trace_init(struct trace *tr)
{
	memset(tr, 0, sizeof(*tr));
}

void trace_release(struct trace *tr)
{
	free(tr->t);
	free(tr->x);
	free(tr->v);
	free(tr->a);
	free(tr->deformation);
	free(tr->excursion);
	free(tr->force);
	free(tr->stroke);
	free(tr->stored);
	free(tr->diss);
	free(tr->visc);
	free(tr->flags);
	trace_init(tr);
}

static void trace_reserve(struct trace *tr, int n, int nm, int ne)
{
	size_t N = (size_t)n;

	if (n <= tr->cap) {
		tr->n_masses = nm;
		tr->n_elems = ne;
		return;
	}
	trace_release(tr);
	tr->cap = n;
	tr->t = xmalloc(N * sizeof(double));
	tr->x = xmalloc(N * MODEL_MAX_MASSES * sizeof(double));
	tr->v = xmalloc(N * MODEL_MAX_MASSES * sizeof(double));
	tr->a = xmalloc(N * MODEL_MAX_MASSES * sizeof(double));
	tr->deformation = xmalloc(N * sizeof(double));
	tr->excursion = xmalloc(N * sizeof(double));
	tr->force = xmalloc(N * MODEL_MAX_ELEMS * sizeof(double));
	tr->stroke = xmalloc(N * MODEL_MAX_ELEMS * sizeof(double));
	tr->stored = xmalloc(N * MODEL_MAX_ELEMS * sizeof(double));
	tr->diss = xmalloc(N * MODEL_MAX_ELEMS * sizeof(double));
	tr->visc = xmalloc(N * MODEL_MAX_ELEMS * sizeof(double));
	tr->flags = xmalloc(N * sizeof(unsigned));
	tr->n_masses = nm;
	tr->n_elems = ne;
}

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
	struct solver *s = ud;
	const struct model *m = s->mi->m;
	const double *yp = N_VGetArrayPointer(y);
	double *dp = N_VGetArrayPointer(ydot);
	struct model_out o;
	int ne = m->n_elems;
	int rc = m->rhs(s->mi, &s->md, t, yp, dp);

	if (rc < 0)
		s->rhs_failed = 1;
	if (rc)
		return rc;
	m->outputs(s->mi, &s->md, t, yp, &o);
	for (int k = 0; k < ne; k++) {
		dp[s->n + k] = o.pdiss[k];
		dp[s->n + ne + k] = o.pvisc[k];
	}
	return 0;
}

static int cv_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *ud)
{
	struct solver *s = ud;
	s->mi->m->roots(s->mi, &s->md, t, N_VGetArrayPointer(y), g);
	return 0;
}

/* Failures are reported through solve_run's struct err; CVODE's own
 * warnings (e.g. a switching function identically zero at rest) are not
 * for the user. */
static void cv_quiet(int code, const char *module, const char *fn, char *msg,
		     void *ud)
{
	(void)code, (void)module, (void)fn, (void)msg, (void)ud;
}

static void solver_drop(struct solver *s)
{
	if (s->cv)
		CVodeFree(&s->cv);
	if (s->nls)
		SUNNonlinSolFree(s->nls);
	if (s->ls)
		SUNLinSolFree(s->ls);
	if (s->A)
		SUNMatDestroy(s->A);
	s->ls = NULL;
	s->A = NULL;
	N_Vector *v[] = {&s->y, &s->ytmp, &s->atol};
	for (size_t k = 0; k < sizeof(v) / sizeof(*v); k++) {
		if (*v[k])
			N_VDestroy(*v[k]);
		*v[k] = NULL;
	}
	for (int k = 0; k <= SOLVE_MAX_ORDER; k++) {
		if (s->dy[k])
			N_VDestroy(s->dy[k]);
		s->dy[k] = NULL;
	}
	s->cv = NULL;
	s->nls = NULL;
	s->n = s->nq = 0;
}

struct solver *solver_new(void)
{
	struct solver *s = xcalloc(1, sizeof(*s));
	if (SUNContext_Create(NULL, &s->ctx) != 0) {
		free(s);
		return NULL;
	}
	return s;
}

void solver_free(struct solver *s)
{
	if (!s)
		return;
	solver_drop(s);
	SUNContext_Free(&s->ctx);
	free(s);
}

/* (Re)build the CVODE memory for a state of n plus nq energies and the
 * method (Adams + fixed point, or BDF + Newton with a dense Jacobian), or
 * keep the existing one.  0 ok, -1 failure. */
static int solver_start(struct solver *s, int n, int nq, int bdf,
			const struct solve_opts *o, int nroots)
{
	int N = n + nq;

	if (s->cv && (s->n != n || s->nq != nq || s->bdf != bdf))
		solver_drop(s);
	if (!s->cv) {
		s->y = N_VNew_Serial(N, s->ctx);
		s->ytmp = N_VNew_Serial(N, s->ctx);
		s->atol = N_VNew_Serial(N, s->ctx);
		if (!s->y || !s->ytmp || !s->atol)
			return -1;
		/* fused vector operations: far fewer calls on tiny vectors */
		N_VEnableFusedOps_Serial(s->y, SUNTRUE);
		for (int k = 0; k <= SOLVE_MAX_ORDER; k++) {
			if (!(s->dy[k] = N_VNew_Serial(N, s->ctx)))
				return -1;
			s->py[k] = N_VGetArrayPointer(s->dy[k]);
		}
		s->cv = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, s->ctx);
		if (!s->cv)
			return -1;
		N_VConst(0, s->y);
		if (CVodeInit(s->cv, cv_rhs, 0, s->y) != CV_SUCCESS)
			return -1;
		if (bdf) {
			s->A = SUNDenseMatrix(N, N, s->ctx);
			s->ls = s->A ? SUNLinSol_Dense(s->y, s->A, s->ctx) : NULL;
			if (!s->ls || CVodeSetLinearSolver(s->cv, s->ls, s->A))
				return -1;
		} else {
			s->nls = SUNNonlinSol_FixedPoint(s->y, 0, s->ctx);
			if (!s->nls || CVodeSetNonlinearSolver(s->cv, s->nls))
				return -1;
		}
		s->bdf = bdf;
		CVodeSetUserData(s->cv, s);
		CVodeSetErrHandlerFn(s->cv, cv_quiet, NULL);
		s->n = n;
		s->nq = nq;
	}
	double *at = N_VGetArrayPointer(s->atol);
	for (int i = 0; i < N; i++)
		at[i] = i < n ? o->atol : ENERGY_ATOL;
	CVodeSVtolerances(s->cv, o->rtol, s->atol);
	CVodeSetMaxNumSteps(s->cv, o->max_steps);
	CVodeSetStopTime(s->cv, o->end_time_s);
	/* two switches must not hide inside one step: bound the step */
	CVodeSetMaxStep(s->cv, o->max_step_s);
	if (CVodeRootInit(s->cv, nroots, nroots ? cv_roots : NULL))
		return -1;
	return 0;
}

/* Store sample i from the full vector y = [state | energies]. */
static void record(struct solver *s, struct trace *tr, int i, double t,
		   const double *y)
{
	const struct model *m = s->mi->m;
	struct model_out o;
	int nm = m->n_masses, ne = m->n_elems;
	const double *q = y + s->n;

	m->outputs(s->mi, &s->md, t, y, &o);
	tr->t[i] = t;
	for (int k = 0; k < nm; k++) {
		tr->x[i * nm + k] = y[2 * k];
		tr->v[i * nm + k] = y[2 * k + 1];
		tr->a[i * nm + k] = o.acc[k];
	}
	tr->deformation[i] = o.deformation;
	tr->excursion[i] = o.excursion;
	for (int k = 0; k < ne; k++) {
		tr->force[i * ne + k] = o.force[k];
		tr->stroke[i * ne + k] = o.stroke[k];
		tr->stored[i * ne + k] = o.stored[k];
		tr->diss[i * ne + k] = q[k];
		tr->visc[i * ne + k] = q[ne + k];
	}
	tr->flags[i] = o.flags;
	tr->flags_any |= o.flags;
}

/*
 * CVODE's dense output is the Nordsieck interpolating polynomial of the
 * last step.  Rather than evaluating it through CVodeGetDky once per
 * sample (several N_Vector operations each), take its derivatives at the
 * step end once per step and evaluate the same polynomial as a Taylor sum:
 *   y(t) = sum_k y^(k)(t_n) (t - t_n)^k / k!
 * Identical to CVodeGetDky(t, 0) up to rounding.
 */
static int taylor_load(struct solver *s, int *order, double *tn)
{
	if (CVodeGetCurrentTime(s->cv, tn) || CVodeGetLastOrder(s->cv, order))
		return -1;
	if (*order > SOLVE_MAX_ORDER)
		return -1;
	for (int k = 0; k <= *order; k++)
		if (CVodeGetDky(s->cv, *tn, k, s->dy[k]))
			return -1;
	return 0;
}

static void taylor_eval(const struct solver *s, int order, double dt,
			double *y)
{
	int N = s->n + s->nq;

	memcpy(y, s->py[order], sizeof(double) * (size_t)N);
	for (int k = order; k > 0; k--) {
		double f = dt / k;
		const double *a = s->py[k - 1];
		for (int i = 0; i < N; i++)
			y[i] = a[i] + f * y[i];
	}
}

static void add_stats(struct solver *s, struct trace *tr)
{
	long nst = 0, nfe = 0;
	CVodeGetNumSteps(s->cv, &nst);
	CVodeGetNumRhsEvals(s->cv, &nfe);
	tr->steps += nst;
	tr->rhs_evals += nfe;
}

/* Returned by run_method when Adams spends more steps than a stiff
 * method would need. */
#define SOLVE_STIFF (-2)

static int run_method(struct solver *s, struct model_inst *mi,
		      const struct solve_opts *o, struct trace *tr,
		      struct err *e, int bdf)
{
	const struct model *m = mi->m;
	double t0 = clock_mono_s(), t = 0, T = o->end_time_s, tn = 0;
	int n = m->n_state, nq = 2 * m->n_elems, ns, i = 0, rc = -1, order = 0;
	int found[MODEL_MAX_ROOTS];

	if (!(T > 0) || !(o->sample_rate_hz > 0))
		return err_set(e, 400, "end time and sample rate must be > 0");
	ns = (int)floor(T * o->sample_rate_hz + 1e-9) + 1;
	mi->why[0] = 0;
	memset(&s->md, 0, sizeof(s->md));
	if (solver_start(s, n, nq, bdf, o, m->n_roots))
		return err_set(e, 500, "solver: cannot set up CVODE");
	double *y = N_VGetArrayPointer(s->y), *yt = N_VGetArrayPointer(s->ytmp);
	memset(y, 0, sizeof(double) * (size_t)(n + nq));
	if (m->init(mi, y, &s->md) != 0)
		return err_set(e, 400, "%s", mi->why[0] ? mi->why
				: "parameters rejected by the model");
	s->mi = mi;
	s->rhs_failed = 0;
	trace_reserve(tr, ns, m->n_masses, m->n_elems);
	tr->n = ns;
	tr->flags_any = 0;
	tr->steps = tr->rhs_evals = tr->switches = 0;
	tr->rtol = o->rtol;
	tr->atol = o->atol;
	tr->ke0 = 0;
	for (int k = 0; k < m->n_masses; k++)
		tr->ke0 += 0.5 * mi->mass[k] * y[2 * k + 1] * y[2 * k + 1];
	if (CVodeReInit(s->cv, 0, s->y))
		return err_set(e, 500, "solver: cannot initialise CVODE");
	record(s, tr, i++, 0, y);

	tr->method = bdf ? "CVODE BDF, Newton with dense Jacobian"
			 : "CVODE Adams-Moulton, fixed-point";
	long iters = 0;
	while (i < ns) {
		if (++iters > o->max_steps) {
			if (!bdf) {
				rc = SOLVE_STIFF;
				goto out;
			}
			err_set(e, 422, "solver: more than %ld steps by t = %.6g s "
				"(a pathologically stiff or chattering parameter set)",
				o->max_steps, t);
			goto out;
		}
		if (!bdf && iters > o->stiff_steps) {
			/* far more steps than accuracy needs: stiffness */
			rc = SOLVE_STIFF;
			goto out;
		}
		int flag = CVode(s->cv, T, s->y, &t, CV_ONE_STEP);
		if (flag < 0) {
			err_set(e, 500, "solver: CVODE failed at t = %.6g s (flag %d%s)",
				t, flag, s->rhs_failed ? ", model rhs" : "");
			goto out;
		}
		/* samples up to the step end (or the root) */
		if (i < ns && i / o->sample_rate_hz <= t && taylor_load(s, &order, &tn)) {
			err_set(e, 500, "solver: dense output failed at t = %.6g s", t);
			goto out;
		}
		for (; i < ns; i++) {
			double ti = i / o->sample_rate_hz;
			if (ti > t)
				break;
			taylor_eval(s, order, ti - tn, yt);
			record(s, tr, i, ti, yt);
		}
		if (flag == CV_ROOT_RETURN) {
			if (++tr->switches > o->max_switches) {
				err_set(e, 500, "solver: more than %d switches "
					"(chattering) by t = %.6g s",
					o->max_switches, t);
				goto out;
			}
			CVodeGetRootInfo(s->cv, found);
			m->on_root(mi, &s->md, t, y, found);
			struct model_out mo;
			m->outputs(mi, &s->md, t, y, &mo);
			tr->flags_any |= mo.flags;
			add_stats(s, tr);
			if (CVodeReInit(s->cv, t, s->y)) {
				err_set(e, 500, "solver: cannot restart at t = %.6g s", t);
				goto out;
			}
		} else if (flag == CV_TSTOP_RETURN && i < ns) {
			/* rounding of the last sample time */
			record(s, tr, i++, T, y);
		}
	}
	rc = 0;
out:
	add_stats(s, tr);
	tr->wall_s = clock_mono_s() - t0;
	s->mi = NULL;
	return rc;
}

/*
 * Adams with fixed-point iteration is the fast method on these small,
 * mildly stiff systems.  When a parameter set makes one stiff (a light
 * bumper on heavy damping: c / m of 1e5 /s) its steps collapse to the
 * stability limit; the run is then repeated with BDF, whose cost per step
 * is higher but whose steps are set by accuracy alone.
 */
int solve_run(struct solver *s, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e)
{
	double t0 = clock_mono_s();
	int rc = run_method(s, mi, o, tr, e, 0);

	if (rc == SOLVE_STIFF) {
		rc = run_method(s, mi, o, tr, e, 1);
		tr->wall_s = clock_mono_s() - t0;
	}
	return rc;
}
