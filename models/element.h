/*
 * element.h - the element laws shared by the crash models (SPEC 1 and 3):
 * the elastic end stop, the Voigt element, a barrier member that can only
 * push, and the occupant restraint with slack.
 *
 * The laws evaluated at every right-hand side and every sample are
 * defined here, static inline, so a model's evaluation compiles into one
 * flat function (measured with callgrind: 3 % fewer instructions a bl
 * run than with the laws behind calls); element.c holds the rest.
 */
#ifndef CRASHPULSE_ELEMENT_H
#define CRASHPULSE_ELEMENT_H

#include <math.h>

/* Elastic end stop of SPEC 1: free travel s0, second stage from s1.
 * Returns the force (N) and its stored energy in *energy. */
static inline double elem_stop_force(double s, double s0, double s1,
				     double k1, double k2, double *energy)
{
	double f = 0, w = 0;

	if (s >= s1) {
		double d1 = s1 - s0, d2 = s - s1;
		f = k1 * d1 + k2 * d2;
		w = 0.5 * k1 * d1 * d1 + k1 * d1 * d2 + 0.5 * k2 * d2 * d2;
	} else if (s >= s0) {
		double d = s - s0;
		f = k1 * d;
		w = 0.5 * k1 * d * d;
	}
	if (energy)
		*energy = w;
	return f;
}
/* Number of stop thresholds passed: 0 (< s0), 1 (< s1) or 2. */
int elem_stop_stage(double s, double s0, double s1);

/* Viscous force c_L v + c_2 v|v| + c_NL v^3 (N). */
static inline double elem_visc_force(double v, double cl, double c2,
				     double cnl)
{
	return cl * v + c2 * v * fabs(v) + cnl * v * v * v;
}

/* Relaxation rate of a massless element whose front is free:
 * solves cl v + c2 v|v| + cnl v^3 = -fk for v (unique: monotone).
 * Returns 0 when the element has no damping. */
double elem_visc_rate(double fk, double cl, double c2, double cnl);

/* Occupant restraint with slack (SPEC 3): engaged (md flag) when
 * x_o - x_v >= slack.  Force positive in tension of the belt (pulls
 * the occupant back, the vehicle forward). */
static inline double elem_restraint_force(int engaged, double rel,
					  double relv, double k, double c,
					  double slack, double *energy)
{
	double d = rel - slack;

	if (!engaged) {
		if (energy)
			*energy = 0;
		return 0;
	}
	if (energy)
		*energy = d > 0 ? 0.5 * k * d * d : 0;
	return k * d + c * relv;
}

/* A Voigt element (SPEC 1): spring k s + knl s^3 (+ end stop) in
 * parallel with a damper cl v + c2 v|v| + cnl v^3.  The structure is one
 * with no damper and no stop; a pure damper has k = knl = 0. */
struct elem_voigt {
	double k, knl;          /* N/m, N/m^3 */
	double cl, c2, cnl;     /* N s/m, N s^2/m^2, N s^3/m^3 */
	int stop;               /* 1: has an elastic end stop */
	double s0, s1, kr1, kr2;
};

/* The element evaluated at compression s and rate sd. */
struct elem_eval {
	double fk;      /* spring + stop force, N */
	double fv;      /* viscous force, N */
	double f;       /* total force carried, N (compression > 0) */
	double s, sd;   /* compression (m) and its rate (m/s) */
	double stored;  /* elastic energy, J */
	double pvisc;   /* viscous power fv * sd, W */
};

static inline void elem_voigt_eval(const struct elem_voigt *e, double s,
				   double sd, struct elem_eval *r)
{
	double wstop = 0, fstop = 0;

	if (e->stop)
		fstop = elem_stop_force(s, e->s0, e->s1, e->kr1, e->kr2, &wstop);
	r->s = s;
	r->sd = sd;
	r->fk = e->k * s + e->knl * s * s * s + fstop;
	r->fv = elem_visc_force(sd, e->cl, e->c2, e->cnl);
	r->f = r->fk + r->fv;
	r->stored = 0.5 * e->k * s * s + 0.25 * e->knl * s * s * s * s + wstop;
	r->pvisc = r->fv * sd;
}

/* A member between the barrier and a mass at x moving at v.  The barrier
 * can only push (SPEC 1): in contact (contact = 1) the compression is x;
 * once the force would turn to tension the front leaves the barrier and
 * the massless member relaxes on its own (contact = 0) with compression
 * s_free, a state of its own, at rate r->sd (its derivative). */
static inline void elem_barrier_eval(const struct elem_voigt *e, int contact,
				     double x, double v, double s_free,
				     struct elem_eval *r)
{
	if (contact) {
		elem_voigt_eval(e, x, v, r);
		return;
	}
	elem_voigt_eval(e, s_free, 0, r);
	/* Free front: the damper force balances the spring, F = 0. */
	double sd = elem_visc_rate(r->fk, e->cl, e->c2, e->cnl);
	r->sd = sd;
	r->fv = -r->fk;
	r->f = 0;
	r->pvisc = r->fv * sd;
}
/* Switching function of a barrier member: its force in contact (falls
 * through 0 at separation), the gap x - s_free when free (negative while
 * the front is off the barrier, rises through 0 at renewed contact). */
static inline double elem_barrier_root(int contact,
				       const struct elem_eval *r, double x)
{
	return contact ? r->f : x - r->s;
}
/* The contact state after the member's root fired in direction found
 * (+1 rising, -1 falling, 0 not this root): separation sets *s_free to
 * the compression it keeps; a free member whose gap closes is in contact
 * again, so the mass behind it can never pass the barrier.  Returns the
 * new contact state. */
int elem_barrier_switch(const struct elem_voigt *e, int contact, int found,
			double x, double v, double *s_free);

/* Plastic unloading of an undamped member whose loading curve is its
 * spring k s + knl s^3 (SPEC 12: the chain models' structure).  Three
 * modes, the largest crush h held in the mode between switches:
 *   LOAD    on the curve, F = k s + knl s^3 (s = h grows)
 *   UNLOAD  on the unloading line from (h, F_c(h)) with slope ku:
 *           F = F_c(h) - ku (h - s), also on reloading up to h
 *   SLACK   below the line's foot s0 = h - F_c(h) / ku: F = 0, the
 *           member keeps its permanent crush s0 (reported as its stroke)
 * The energy the line gives back, F^2 / (2 ku), is the member's stored
 * energy; the rest of the work F ds is dissipated: on loading the power
 * F sd (1 - F_c'(s) / ku), elsewhere none.  So stored + dissipated is the
 * work done on the member whatever the path.  Needs ku >= F_c'(s) over
 * the crush reached for the dissipation to stay >= 0. */
enum { ELEM_PL_LOAD, ELEM_PL_UNLOAD, ELEM_PL_SLACK };

static inline double elem_plastic_curve(const struct elem_voigt *e, double s)
{
	return e->k * s + e->knl * s * s * s;
}

/* Evaluate at compression s, rate sd, in mode (h: largest crush);
 * *pdiss the dissipated power. */
static inline void elem_plastic_eval(const struct elem_voigt *e, double ku,
				     int mode, double h, double s, double sd,
				     struct elem_eval *r, double *pdiss)
{
	double f = 0, p = 0;

	r->s = s;
	if (mode == ELEM_PL_LOAD) {
		f = elem_plastic_curve(e, s);
		p = f * sd * (1 - (e->k + 3 * e->knl * s * s) / ku);
	} else if (mode == ELEM_PL_UNLOAD) {
		f = elem_plastic_curve(e, h) - ku * (h - s);
	} else {
		r->s = h - elem_plastic_curve(e, h) / ku;
	}
	r->sd = sd;
	r->fk = f;
	r->fv = 0;
	r->f = f;
	r->stored = f * f / (2 * ku);
	r->pvisc = 0;
	*pdiss = p;
}

/* The member's two switching functions at raw compression s, rate sd:
 * LOAD: the rate (falls through 0 at the largest crush), -;
 * UNLOAD: s - h (rises back onto the curve), the force (falls to 0);
 * SLACK: s - s0 (rises back onto the line), -.  A function that cannot
 * fire in the mode is held at 1. */
static inline void elem_plastic_roots(const struct elem_voigt *e, double ku,
				      int mode, double h, double s, double sd,
				      double *g)
{
	double fh = elem_plastic_curve(e, h);

	if (mode == ELEM_PL_LOAD) {
		g[0] = sd;
		g[1] = 1;
	} else if (mode == ELEM_PL_UNLOAD) {
		g[0] = s - h;
		g[1] = fh - ku * (h - s);
	} else {
		g[0] = s - (h - fh / ku);
		g[1] = 1;
	}
}

/* The mode after the member's roots fired (found[0], found[1] as
 * model.on_root gives them), *h updated at the switch to unloading. */
static inline int elem_plastic_switch(int mode, double *h, double s,
				      const int *found)
{
	if (mode == ELEM_PL_LOAD && found[0] < 0) {
		*h = s > *h ? s : *h;
		return ELEM_PL_UNLOAD;
	}
	if (mode == ELEM_PL_UNLOAD && found[0] > 0)
		return ELEM_PL_LOAD;
	if (mode == ELEM_PL_UNLOAD && found[1] < 0)
		return ELEM_PL_SLACK;
	if (mode == ELEM_PL_SLACK && found[0] > 0)
		return ELEM_PL_UNLOAD;
	return mode;
}

#endif
