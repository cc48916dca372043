/*
 * This file contains the element laws of element.h that are not inline:
 * the stop stage, a free member's relaxation rate and the barrier
 * contact switch.
 */
#include <math.h>
#include "model.h"

int elem_stop_stage(double s, double s0, double s1)
{
	return (s >= s0) + (s >= s1);
}

double elem_visc_rate(double fk, double cl, double c2, double cnl)
{
	double target = -fk, f = fabs(target), hi = INFINITY;

	if (cl <= 0 && c2 <= 0 && cnl <= 0)
		return 0;
	if (target == 0)
		return 0;
	/* The viscous law is odd, strictly increasing and convex for v > 0,
	 * and each of its terms alone is at most f at the root: the root is
	 * below f / cl, sqrt(f / c2) and cbrt(f / cnl).  Newton from the
	 * least of these comes down to it monotonically (convexity), the
	 * bisection guard kept for rounding. */
	if (cl > 0)
		hi = f / cl;
	if (c2 > 0 && sqrt(f / c2) < hi)
		hi = sqrt(f / c2);
	if (cnl > 0 && cbrt(f / cnl) < hi)
		hi = cbrt(f / cnl);
	double lo = 0, v = hi;
	for (int i = 0; i < 100; i++) {
		double g = elem_visc_force(v, cl, c2, cnl) - f;
		double dg = cl + 2 * c2 * fabs(v) + 3 * cnl * v * v;
		if (g > 0)
			hi = v;
		else
			lo = v;
		double nv = dg > 0 ? v - g / dg : 0.5 * (lo + hi);
		if (nv < lo || nv > hi)
			nv = 0.5 * (lo + hi);
		if (fabs(nv - v) <= 1e-15 * (1 + fabs(v))) {
			v = nv;
			break;
		}
		v = nv;
	}
	return target > 0 ? v : -v;
}

/* Separation leaves the free member this far behind the mass (m): the
 * gap then starts strictly negative, so renewed contact is a true sign
 * change of the switching function for any integrator, even when the
 * mass turns back at the instant it separates. */
#define ELEM_SEPARATION_GAP 1e-9

int elem_barrier_switch(const struct elem_voigt *e, int contact, int found,
			double x, double v, double *s_free)
{
	int damped = e->cl > 0 || e->c2 > 0 || e->cnl > 0;
	struct elem_eval r;

	if (contact && found < 0) {
		/* With a damper the force falls through 0 only as the mass
		 * draws back faster than the member relaxes: a true
		 * separation.  Without one the force is the spring's alone:
		 * the member leaves only where its spring would pull (k > 0
		 * behind x = 0); a spring that is slack there (k = 0 below its
		 * stop) carries nothing either way and stays on, as it does
		 * while the mass still comes on. */
		if (!damped) {
			elem_voigt_eval(e, x - 1e-9 * (1 + fabs(x)), 0, &r);
			if (v >= 0 || r.fk >= 0)
				return 1;
		}
		*s_free = x + ELEM_SEPARATION_GAP;
		return 0;
	}
	if (!contact && found > 0)
		return 1;       /* the gap x - s_free closed: contact again */
	return contact;
}
