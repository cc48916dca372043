/*
 * dopri.h - the fast non-stiff integrator: Dormand-Prince 5(4) with its
 * 4th-order continuous extension, on plain double arrays.
 *
 * Same contract as the CVODE driver (solve.c): the model's switching
 * functions are located as roots on the dense output and the integration
 * restarts at each one, element energies are carried as extra states out
 * of error control, samples are evaluated from the dense output, steps are
 * bounded by o->max_step_s (or the model's own, finer bound) and counted
 * against o->max_steps.  solve_run
 * (solve.h) is the entry point; it calls dopri_run and repeats the run
 * with CVODE BDF when dopri_run reports stiffness.
 */
#ifndef CRASHPULSE_DOPRI_H
#define CRASHPULSE_DOPRI_H

#include "model.h"
#include "solve.h"

/* Default tolerances (m, m/s) of DP5 runs (solve_opts_set_integrator),
 * steps of at most 5 ms (solve.c).  Measured by
 * tests/test_integrators.c against CVODE at rtol 1e-9 over every model's
 * design corners and published designs at 35/56/80 km/h: at 1e-7 the
 * worst metric is 0.0017 % off (limit 0.1 %), the worst sample of any
 * history 0.040 % of its peak (limit 0.2 %), the worst energy balance
 * 5.6e-6 (limit 1e-5: an undamped integrated stop at 80 km/h, which at
 * 2e-7 reaches 2.1e-5); at 1e-8 (with 2 ms steps) the three were
 * 0.0003 %, 0.007 % and 1.6e-6 for 1.5x the steps (eidv 551 instead of
 * 362).  The kamal
 * models keep 1e-8 and 2 ms steps (model.dopri_tol_factor 0.1,
 * dopri_max_step_s): at 1e-7, or at 5 ms, a late elastic reload of an
 * engine mount falls inside one step at 35 km/h (40 switches against
 * CVODE's 42, 0.18 % of that member's stored-energy peak). */
#define DOPRI_RTOL 1e-7
#define DOPRI_ATOL 1e-10

/* Returned by dopri_run for a stiff run: solve_run then uses CVODE BDF. */
#define DOPRI_STIFF (-2)
/* Returned when its switches stall (DOPRI_STALL_SWITCHES in a row at one
 * instant) or exceed o->max_switches: solve_run then uses CVODE, whose
 * root masking resolves switching functions that trade places at a
 * root. */
#define DOPRI_STALLED (-3)
#define DOPRI_STALL_SWITCHES 64

/* State plus two energies per element. */
enum { DOPRI_MAX_N = MODEL_MAX_STATE + 2 * MODEL_MAX_ELEMS };

/* The workspace of one run: a plain struct (no allocation), embedded in
 * struct solver; its contents are meaningless between runs. */
struct dopri {
	const struct model_inst *mi;
	struct model_mode md;
	int n, N;                       /* state size; with the energies */
	double t, h;                    /* step start, size */
	double hnext;                   /* the next step's size */
	double y[DOPRI_MAX_N];          /* at t */
	double y1[DOPRI_MAX_N];         /* at t + h (5th order) */
	double ys[DOPRI_MAX_N];         /* stage 6 (the stiffness test) */
	double yt[DOPRI_MAX_N];         /* scratch */
	double k[7][DOPRI_MAX_N];       /* stage derivatives, k[0] at t */
	double r[5][DOPRI_MAX_N];       /* dense output of the last step */
	double g0[MODEL_MAX_ROOTS];     /* switching functions at t */
	double g1[MODEL_MAX_ROOTS];     /* ... at the step end */
	double gm[MODEL_MAX_ROOTS];     /* ... at a trial point */
	int found[MODEL_MAX_ROOTS];
	double rtol, atol;              /* o's, times the model's factor */
	double hmax;                    /* the step bound (0: none) */
	double facold;                  /* the PI controller's last error */
	int stiff_hits, stiff_misses;   /* Hairer's stiffness test */
	double t_switch;                /* the last switch */
	int stalled;                    /* switches in a row at that time */
	long steps, rejected, nfe;
};

/* Integrate mi (prepared with model_inst_prepare; its init is called here)
 * over [0, o->end_time_s] into tr.  Returns 0; DOPRI_STIFF when the run
 * is stiff (Hairer's test on 15 steps, o->stiff_steps or o->max_steps
 * exceeded, or a step-size collapse), DOPRI_STALLED when its switches
 * stall, with tr incomplete; or -1 with e
 * set (400 parameters rejected, 500 model failure or chattering). */
int dopri_run(struct dopri *d, struct model_inst *mi,
	      const struct solve_opts *o, struct trace *tr, struct err *e);

#endif
