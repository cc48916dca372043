/*
 * solve.h - integrate a model instance and sample its outputs.
 *
 * Two integrators: Dormand-Prince 5(4) on plain arrays (dopri.c, the
 * default) and CVODE (solve.c, the only file that includes SUNDIALS: the
 * reference, and the fallback of both for stiff parameter sets).  A
 * `struct solver` is a reusable integrator workspace: create one per
 * thread and run many simulations on it (the CVODE memory is
 * re-initialised, not rebuilt).
 */
#ifndef CRASHPULSE_SOLVE_H
#define CRASHPULSE_SOLVE_H

#include "model.h"
#include "../common/err.h"

/* Which integrator solve_run starts with.  Each falls back to CVODE BDF
 * when the run turns out stiff; trace.method says what ran. */
enum solve_integrator {
	SOLVE_DOPRI5,   /* Dormand-Prince 5(4), dense output (default) */
	SOLVE_CVODE,    /* CVODE Adams-Moulton: the reference */
	SOLVE_N_INTEGRATORS
};

/* Names of enum solve_integrator ("dopri5", "cvode"), in its order,
 * NULL-terminated: the values of a scenario's solver.integrator. */
extern const char *const solve_integrator_names[];

/* The integrator named name; -1 for an unknown name. */
int solve_integrator_find(const char *name);

struct solve_opts {
	int integrator;          /* enum solve_integrator */
	double end_time_s;       /* simulated duration */
	double sample_rate_hz;   /* output sampling from the dense output */
	double rtol, atol;       /* tolerances (both integrators) */
	double max_step_s;       /* bound on the step (0: none) */
	long max_steps;          /* total internal steps before giving up */
	long stiff_steps;        /* Adams / DP5 steps that mean stiffness (then BDF) */
	int max_switches;        /* guard against chattering switches */
};

/* Defaults: Dormand-Prince 5(4) at its tolerances (solve_opts_set_integrator),
 * 0.2 s, 10 kHz, steps of at most 2 ms (CVODE) or 5 ms (DP5; solve.c).  tests/test_models.c checks that
 * tightening both tolerances by 100x moves no metric by more than 0.1 %;
 * tests/test_integrators.c that DP5 agrees with CVODE at rtol 1e-9. */
void solve_opts_default(struct solve_opts *o);

/* Select an integrator (enum solve_integrator) with its own default
 * tolerances: DP5 rtol DOPRI_RTOL, atol DOPRI_ATOL (dopri.h); CVODE rtol
 * 1e-6, atol 1e-8 (the reference's historical setting, so a run forced to
 * CVODE gives the results it always gave).  Setting o->integrator alone
 * keeps the tolerances as they are. */
void solve_opts_set_integrator(struct solve_opts *o, int integrator);

/* Sampled histories of one run.  Arrays are owned by the trace and reused
 * between runs; columns are per mass ([i * n_masses + k]) or per element
 * ([i * n_elems + k]). */
struct trace {
	int n, cap;
	int n_masses, n_elems;
	double *t;                    /* s */
	double *x, *v, *a;            /* m, m/s, m/s^2 per mass */
	double *deformation;          /* m */
	double *excursion;            /* m */
	double *force, *stroke;       /* N, m per element */
	double *stored;               /* J per element (elastic, now) */
	double *diss, *visc;          /* J per element (cumulative) */
	unsigned *flags;              /* model flags per sample */
	unsigned flags_any;           /* OR over the run, switch instants too */
	double ke0;                   /* initial kinetic energy of all masses, J */
	long steps, rhs_evals, switches;
	double wall_s;
	double rtol, atol;            /* the tolerances of the run */
	const char *method;           /* "dopri5", "cvode-adams" or "cvode-bdf" */
	int fallback;                 /* 1: the integrator asked for gave up
				       * (stiff, stalled) and another ran */
	/* 1: the run's reader needs only what metrics_compute_parts and
	 * validity_check read (issue 24: a sweep's run, no pulse): the
	 * element energies (diss, visc) are kept only at sample 0, the last
	 * sample and each sample whose deformation is a new maximum (so at
	 * the peak's, where the add-on ratio reads them), and DP5
	 * interpolates them only there.  The caller sets it before
	 * solve_run (trace_init: 0, every sample); what the trace keeps has
	 * the bits of a full run (tests/test_metric_parts.c). */
	int lean;
	double lean_dmax;             /* the deformation's maximum so far */
};

void trace_init(struct trace *tr);
void trace_release(struct trace *tr);
/* Room for n samples of nm masses and ne elements (the arrays kept when
 * they are large enough already); sets n_masses and n_elems. */
void trace_reserve(struct trace *tr, int n, int nm, int ne);

/* For the integrators (models/trace.c).  trace_begin checks o's end time
 * and sample rate, zeroes y (n_state + 2 n_elems: the state, then the
 * dissipated and the viscous energy of each element), calls the model's
 * init on y and md and resets tr for o's samples (tr->n of them).
 * 0, or -1 with e set (400). */
int trace_begin(struct trace *tr, struct model_inst *mi,
		const struct solve_opts *o, double *y, struct model_mode *md,
		struct err *e);
/* Store sample i at t from y = [state | energies] in mode md. */
void trace_record(struct trace *tr, const struct model_inst *mi,
		  const struct model_mode *md, int i, double t, const double *y);
/* A lean trace's sample (tr->lean): all of trace_record but the
 * energies.  2: sample i needs them (the first or the last sample); 1:
 * it may (a new crush maximum: only the last such sample before a later
 * one does); 0: not.  The caller then calls trace_energies with y's
 * energies filled, for a 1 at the latest before the next crush maximum
 * (DP5: once per step, from the step's continuous extension). */
int trace_record_lean(struct trace *tr, const struct model_inst *mi,
		      const struct model_mode *md, int i, double t, const double *y);
/* Sample i's element energies from y = [state | energies]. */
void trace_energies(struct trace *tr, const struct model_inst *mi, int i,
		    const double *y);

struct solver;
struct solver *solver_new(void);
void solver_free(struct solver *s);

/* Run mi (prepared with model_inst_prepare) to o->end_time_s with
 * o->integrator (CVODE BDF instead when the run is stiff).  Calls the
 * model's init.  Returns 0, or -1 with e set (400 for parameters the model
 * rejects, 422 past the step budget, 500 for an integrator failure). */
int solve_run(struct solver *s, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e);

#endif
