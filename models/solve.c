/*
 * This file contains the CVODE driver (SUNDIALS CVODE) and solve_run, which
 * picks the integrator: Dormand-Prince 5(4) (dopri.c) by default, CVODE on
 * request (the reference), CVODE BDF for whatever turns out stiff.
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
#include <assert.h>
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
#include "dopri.h"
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
	struct dopri dp;    /* the Dormand-Prince workspace */
};

const char *const solve_integrator_names[] = {"dopri5", "cvode", NULL};

int solve_integrator_find(const char *name)
{
	for (int k = 0; solve_integrator_names[k]; k++)
		if (strcmp(solve_integrator_names[k], name) == 0)
			return k;
	return -1;
}

/* Each integrator's default tolerances (m, m/s), chosen so that its run
 * meets the cross-validation limits of tests/test_integrators.c: DP5 at
 * CVODE's 1e-6 shifts late contacts of the kamal models by ~1e-5 s (0.4 %
 * of a pulse peak) and leaves 3e-5 of energy unaccounted on an undamped
 * stop; CVODE at 1e-6 does the same (0.3 %, 1.5e-5).  CVODE's stay as they
 * were: its results must not change. */
/* The step bound, so that two switches cannot hide in one step: CVODE
 * keeps its 2 ms (its results must not change); DP5's 5 ms is wider than
 * its error control lets a step grow while forces act (bl at 56 km/h: 55
 * steps, 48 unbounded, 104 at 2 ms) and still short against a contact
 * phase (tens of ms); tests/test_integrators.c and tests/test_barrier.c
 * check it over every model's design box. */
static const struct { double rtol, atol, max_step_s; }
solve_tol[SOLVE_N_INTEGRATORS] = {
	[SOLVE_DOPRI5] = {DOPRI_RTOL, DOPRI_ATOL, 5e-3},
	[SOLVE_CVODE] = {1e-6, 1e-8, 2e-3},
};

void solve_opts_set_integrator(struct solve_opts *o, int integrator)
{
	assert(integrator >= 0 && integrator < SOLVE_N_INTEGRATORS);
	o->integrator = integrator;
	o->rtol = solve_tol[integrator].rtol;
	o->atol = solve_tol[integrator].atol;
	o->max_step_s = solve_tol[integrator].max_step_s;
}

void solve_opts_default(struct solve_opts *o)
{
	o->end_time_s = 0.2;
	o->sample_rate_hz = 10000;
	solve_opts_set_integrator(o, SOLVE_DOPRI5);
	o->max_steps = 200000; /* ~1000x a crash's need: a bound on a pathological run */
	o->stiff_steps = 20000; /* Adams or DP5 past this: stiff, switch to BDF */
	o->max_switches = 10000;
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

/* The step budget before step iters: 0 go on, SOLVE_STIFF (Adams past
 * what accuracy needs), or -1 with e set (BDF past o->max_steps). */
static int cv_budget(const struct solve_opts *o, long iters, int bdf,
		     double t, struct err *e)
{
	if (iters > o->max_steps) {
		if (!bdf)
			return SOLVE_STIFF;
		return err_set(e, ERR_UNUSABLE, "solver: more than %ld steps by t = %.6g s "
			       "(a pathologically stiff or chattering parameter set)",
			       o->max_steps, t);
	}
	if (!bdf && iters > o->stiff_steps)
		return SOLVE_STIFF; /* far more steps than accuracy needs: stiffness */
	return 0;
}

/* Samples *i.. up to the step end (or the root) t from the interpolant
 * of the last step.  0, or -1 with e set. */
static int cv_samples(struct solver *s, struct trace *tr,
		      const struct solve_opts *o, int *i, double t,
		      struct err *e)
{
	double *yt = N_VGetArrayPointer(s->ytmp), tn = 0;
	int order = 0;

	if (*i < tr->n && *i / o->sample_rate_hz <= t && taylor_load(s, &order, &tn))
		return err_set(e, ERR_INTERNAL, "solver: dense output failed at t = %.6g s", t);
	for (; *i < tr->n; (*i)++) {
		double ti = *i / o->sample_rate_hz;
		if (ti > t)
			break;
		taylor_eval(s, order, ti - tn, yt);
		trace_record(tr, s->mi, &s->md, *i, ti, yt);
	}
	return 0;
}

/* A root returned at t: the mode update and the restart.  0, or -1. */
static int cv_switch(struct solver *s, struct trace *tr,
		     const struct solve_opts *o, double t, struct err *e)
{
	const struct model *m = s->mi->m;
	double *y = N_VGetArrayPointer(s->y);
	int found[MODEL_MAX_ROOTS];
	struct model_out mo;

	if (++tr->switches > o->max_switches)
		return err_set(e, ERR_INTERNAL, "solver: more than %d switches "
			       "(chattering) by t = %.6g s", o->max_switches, t);
	CVodeGetRootInfo(s->cv, found);
	m->on_root(s->mi, &s->md, t, y, found);
	m->outputs(s->mi, &s->md, t, y, &mo);
	tr->flags_any |= mo.flags;
	add_stats(s, tr);
	if (CVodeReInit(s->cv, t, s->y))
		return err_set(e, ERR_INTERNAL, "solver: cannot restart at t = %.6g s", t);
	return 0;
}

static int run_method(struct solver *s, struct model_inst *mi,
		      const struct solve_opts *o, struct trace *tr,
		      struct err *e, int bdf)
{
	const struct model *m = mi->m;
	double t0 = clock_mono_s(), t = 0, T = o->end_time_s;
	int i = 0, rc = 0;

	if (solver_start(s, m->n_state, 2 * m->n_elems, bdf, o, m->n_roots))
		return err_set(e, ERR_INTERNAL, "solver: cannot set up CVODE");
	double *y = N_VGetArrayPointer(s->y);
	if (trace_begin(tr, mi, o, y, &s->md, e))
		return -1;
	s->mi = mi;
	s->rhs_failed = 0;
	if (CVodeReInit(s->cv, 0, s->y))
		return err_set(e, ERR_INTERNAL, "solver: cannot initialise CVODE");
	trace_record(tr, mi, &s->md, i++, 0, y);
	tr->method = bdf ? "cvode-bdf" : "cvode-adams";
	for (long iters = 1; i < tr->n && rc == 0; iters++) {
		if ((rc = cv_budget(o, iters, bdf, t, e)))
			break;
		int flag = CVode(s->cv, T, s->y, &t, CV_ONE_STEP);
		if (flag < 0) {
			rc = err_set(e, ERR_INTERNAL, "solver: CVODE failed at t = %.6g s (flag %d%s)",
				     t, flag, s->rhs_failed ? ", model rhs" : "");
			break;
		}
		rc = cv_samples(s, tr, o, &i, t, e);
		if (rc == 0 && flag == CV_ROOT_RETURN)
			rc = cv_switch(s, tr, o, t, e);
		else if (rc == 0 && flag == CV_TSTOP_RETURN && i < tr->n)
			/* rounding of the last sample time */
			trace_record(tr, mi, &s->md, i++, T, y);
	}
	add_stats(s, tr);
	tr->wall_s = clock_mono_s() - t0;
	s->mi = NULL;
	return rc;
}

/*
 * Dormand-Prince (the default) or Adams with fixed-point iteration are the
 * fast methods on these small, mildly stiff systems.  When a parameter
 * set makes one stiff (a light bumper on heavy damping: c / m of 1e5 /s)
 * its steps collapse to the stability limit; the run is then repeated
 * with BDF, whose cost per step is higher but whose steps are set by
 * accuracy alone.
 */
int solve_run(struct solver *s, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e)
{
	_Static_assert(DOPRI_STIFF == SOLVE_STIFF, "one stiffness code");
	double t0 = clock_mono_s();
	int rc;

	assert(o->integrator >= 0 && o->integrator < SOLVE_N_INTEGRATORS);
	if (o->integrator == SOLVE_DOPRI5)
		rc = dopri_run(&s->dp, mi, o, tr, e);
	else
		rc = run_method(s, mi, o, tr, e, 0);
	int fallback = rc == DOPRI_STALLED || rc == SOLVE_STIFF;
	if (rc == DOPRI_STALLED)
		rc = run_method(s, mi, o, tr, e, 0);
	if (rc == SOLVE_STIFF) {
		rc = run_method(s, mi, o, tr, e, 1);
		tr->wall_s = clock_mono_s() - t0;
	}
	tr->fallback = fallback;
	return rc;
}
