/*
 * solve.h - integrate a model instance with CVODE and sample its outputs.
 *
 * solve.c is the only file that includes SUNDIALS.  A `struct solver` is a
 * reusable integrator workspace: create one per thread and run many
 * simulations on it (the CVODE memory is re-initialised, not rebuilt).
 */
#ifndef CRASHPULSE_SOLVE_H
#define CRASHPULSE_SOLVE_H

#include "model.h"
#include "../common/err.h"

struct solve_opts {
	double end_time_s;       /* simulated duration */
	double sample_rate_hz;   /* output sampling from CVODE's dense output */
	double rtol, atol;       /* CVODE tolerances */
	double max_step_s;       /* bound on CVODE's step (0: none) */
	long max_steps;          /* total internal steps before giving up */
	long stiff_steps;        /* Adams steps that mean stiffness (then BDF) */
	int max_switches;        /* guard against chattering switches */
};

/* Defaults: 0.2 s, 10 kHz, rtol 1e-6, atol 1e-8 (m, m/s), steps of at
 * most 2 ms.  tests/test_models.c checks that tightening both by 100x
 * moves no metric by more than 0.1 %. */
void solve_opts_default(struct solve_opts *o);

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
	const char *method;           /* the integrator that produced it */
};

void trace_init(struct trace *tr);
void trace_release(struct trace *tr);

struct solver;
struct solver *solver_new(void);
void solver_free(struct solver *s);

/* Run mi (prepared with model_inst_prepare) to o->end_time_s.  Calls the
 * model's init.  Returns 0, or -1 with e set (400 for parameters the model
 * rejects, 500 for an integrator failure). */
int solve_run(struct solver *s, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e);

#endif
