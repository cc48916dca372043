/*
 * This file contains the checks of a run's validity (validity.h).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "validity.h"

static void add(struct validity *v, const char *code, enum validity_kind kind,
		const char *fmt, ...)
{
	va_list ap;

	if (kind == VALIDITY_INVALID)
		v->valid = 0;
	if (v->n == VALIDITY_MAX)
		return;
	struct validity_item *it = &v->items[v->n++];
	it->code = code;
	it->kind = kind;
	va_start(ap, fmt);
	vsnprintf(it->message, sizeof it->message, fmt, ap);
	va_end(ap);
}

/* The mass behind barrier element e: the one whose travel equals the
 * element's stroke at most of the samples where it carries load (in
 * contact); -1 if none does at half of them. */
static int mass_behind(const struct trace *tr, int e)
{
	int nm = tr->n_masses, ne = tr->n_elems, best = -1, best_n = 0, loaded = 0;
	int n[MODEL_MAX_MASSES] = {0};

	/* one pass over the samples for every mass */
	for (int i = 1; i < tr->n; i++) {
		if (!(tr->force[i * ne + e] > 0))
			continue;
		loaded++;
		double s = tr->stroke[i * ne + e];
		for (int k = 0; k < nm; k++)
			n[k] += fabs(tr->x[i * nm + k] - s) <= 1e-9;
	}
	for (int k = 0; k < nm; k++)
		if (n[k] > best_n) {
			best_n = n[k];
			best = k;
		}
	return loaded && 2 * best_n >= loaded ? best : -1;
}

static void check_barrier(const struct model_inst *mi, const struct trace *tr,
			  struct validity *v)
{
	const struct model *m = mi->m;
	int nm = tr->n_masses, ne = tr->n_elems;

	for (int e = 0; e < m->n_elems; e++) {
		int k = m->elems[e].barrier ? mass_behind(tr, e) : -1;
		double worst = 0, tw = 0;
		for (int i = 0; k >= 0 && i < tr->n; i++) {
			double ahead = tr->x[i * nm + k] - tr->stroke[i * ne + e];
			if (ahead > worst) {
				worst = ahead;
				tw = tr->t[i];
			}
		}
		if (worst > VALIDITY_PENETRATION_M)
			add(v, "barrier_penetration", VALIDITY_INVALID, "the %s is %.3g m "
			    "ahead of the %s element's stroke at %.4f s (the barrier is "
			    "impenetrable: an integrator or model fault)", m->mass_names[k],
			    worst, m->elems[e].name, tw);
	}
}

static void check_unfinished(const struct model_inst *mi, const struct trace *tr,
			     struct validity *v)
{
	int nm = tr->n_masses, last = tr->n - 1;
	double ke = 0;

	if (last < 0 || !(tr->ke0 > 0))
		return;
	for (int k = 0; k < nm; k++) {
		double vk = tr->v[last * nm + k];
		if (vk > 0)
			ke += 0.5 * mi->mass[k] * vk * vk;
	}
	/* the occupant (mass 1) still moving into its restraint: its
	 * deceleration, and so HIC, is not over yet */
	double rel = tr->v[last * nm + 1] - tr->v[last * nm];
	if (ke > VALIDITY_UNFINISHED * tr->ke0)
		add(v, "crash_unfinished", VALIDITY_INVALID, "at end_time_s %.4g s, %.1f %% "
		    "of the initial kinetic energy is still moving toward the barrier: "
		    "simulate longer (end_time_s)", tr->t[last], 100 * ke / tr->ke0);
	else if (rel > VALIDITY_OCCUPANT_MS)
		add(v, "crash_unfinished", VALIDITY_INVALID, "at end_time_s %.4g s the "
		    "occupant still moves into its restraint at %.2f m/s: its pulse (and "
		    "HIC) is cut off; simulate longer (end_time_s)", tr->t[last], rel);
}

static void check_stops(const struct model_inst *mi, const struct trace *tr,
			struct validity *v)
{
	const struct model *m = mi->m;
	int ne = tr->n_elems;

	for (int e = 0; e < m->n_elems; e++) {
		const struct model_elem *el = &m->elems[e];
		int i0 = el->stop_s0 ? model_param_index(m, el->stop_s0) : -1;
		int i1 = el->stop_s1 ? model_param_index(m, el->stop_s1) : -1;
		if (i0 < 0 || i1 < 0)
			continue;
		double s0 = mi->p[i0], s1 = mi->p[i1], smax = 0;
		for (int i = 0; i < tr->n; i++)
			smax = fmax(smax, tr->stroke[i * ne + e]);
		if (smax > 2 * s1 - s0)
			add(v, "stop_overrun", VALIDITY_INVALID, "the %s element's stop is "
			    "driven to %.4g m, past its second stage (%.4g m) by more than the "
			    "travel of its first stage (%.4g m)", el->name, smax, s1, s1 - s0);
	}
}

void validity_check(const struct model_inst *mi, const struct trace *tr,
		    const struct metrics *mx, struct validity *v)
{
	memset(v, 0, sizeof(*v));
	v->valid = 1;
	check_barrier(mi, tr, v);
	check_unfinished(mi, tr, v);
	check_stops(mi, tr, v);
	if (!(fabs(mx->energy_balance_error) <= VALIDITY_ENERGY))
		add(v, "energy_balance", VALIDITY_INVALID, "the energy balance is off by "
		    "%.3g of the initial kinetic energy (limit %g)", mx->energy_balance_error,
		    VALIDITY_ENERGY);
	if (tr->fallback)
		add(v, "integrator_fallback", VALIDITY_WARNING, "a fallback integrator "
		    "ran (%s): the parameter set is extreme (stiff, or switches that "
		    "stall)", tr->method);
}
