/*
 * This file contains the plain side of a scenario (study/sim.h): its
 * defaults, the range-checked setters and getters a sweep or an optimiser
 * uses, and running it (model instance, solver, metrics).  No JSON here:
 * parsing, canonical forms and ids are api/scenario.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"

void scenario_init(struct scenario *sc)
{
	memset(sc, 0, sizeof(*sc));
	sc->end_time_s = 0.2;
	sc->sample_rate_hz = 10000;
	sc->scale_with_mass = 1;
	sc->load_case.overlap = 1;
}

int scenario_set(struct scenario *sc, const char *name, double value,
		 struct err *e)
{
	const struct model *m = sc->model;
	const char *n = name;
	int i;

	value += 0.0; /* -0.0 is 0 (same canonical text, same id) */

	if (strcmp(n, "speed_kmh") == 0) {
		if (!(value >= 0 && value <= SCENARIO_MAX_SPEED_KMH))
			return err_field(e, ERR_BAD_INPUT, name, "'%s' must be in [0, %g], got %g",
					 name, SCENARIO_MAX_SPEED_KMH, value);
		sc->speed_kmh = value;
		if (!sc->target_set)
			target_pulse_default(value, &sc->target);
		return 0;
	}
	if (strcmp(n, "vehicle_mass_kg") == 0) {
		if (!(value >= 100 && value <= 10000))
			return err_field(e, ERR_BAD_INPUT, name, "'%s' must be in [100, 10000], got %g",
					 name, value);
		sc->vehicle_mass_kg = value;
		return 0;
	}
	if (strcmp(n, "end_time_s") == 0) {
		if (!(value >= 1e-3 && value <= SCENARIO_MAX_END_TIME_S) ||
		    value * sc->sample_rate_hz + 1 > SCENARIO_MAX_SAMPLES)
			return err_field(e, ERR_BAD_INPUT, name, "'%s' must be in [0.001, %g], got %g",
					 name, SCENARIO_MAX_END_TIME_S, value);
		sc->end_time_s = value;
		return 0;
	}
	int want_design = strncmp(n, "design.", 7) == 0;
	int want_param = strncmp(n, "params.", 7) == 0;
	if (want_design || want_param)
		n += 7;
	if (!want_param && (i = model_design_index(m, n)) >= 0) {
		const struct model_param *p = &m->design[i];
		if (!(value >= p->min && value <= p->max))
			return err_field(e, ERR_BAD_INPUT, name, "'%s' must be in [%g, %g], got %g",
					 name, p->min, p->max, value);
		sc->design[i] = value;
		return 0;
	}
	if (!want_design && (i = model_param_index(m, n)) >= 0) {
		const struct model_param *p = &m->params[i];
		if (!(value >= p->min && value <= p->max))
			return err_field(e, ERR_BAD_INPUT, name, "'%s' must be in [%g, %g] %s, got %g",
					 name, p->min, p->max, p->unit, value);
		sc->params[i] = value;
		sc->params_set[i] = 1;
		return 0;
	}
	return err_field(e, ERR_BAD_INPUT, name, "'%s' is not a field of model '%s' "
			 "(speed_kmh, vehicle_mass_kg, end_time_s, a design factor "
			 "or a parameter)", name, m->id);
}

int scenario_get(const struct scenario *sc, const char *name, double *value)
{
	const struct model *m = sc->model;
	int i;

	if (strcmp(name, "speed_kmh") == 0)
		*value = sc->speed_kmh;
	else if (strcmp(name, "vehicle_mass_kg") == 0)
		*value = sc->vehicle_mass_kg;
	else if (strcmp(name, "end_time_s") == 0)
		*value = sc->end_time_s;
	else if ((i = model_design_index(m, strncmp(name, "design.", 7) ? name : name + 7)) >= 0)
		*value = sc->design[i];
	else if ((i = model_param_index(m, strncmp(name, "params.", 7) ? name : name + 7)) >= 0)
		*value = sc->params[i];
	else
		return -1;
	return 0;
}

/* Values the run uses: defaults scaled, user overrides as given.
 * Without scale_with_mass the model keeps its own stiffness, damping and
 * strokes, and each vehicle mass the user did not set is multiplied by
 * m / M, so the vehicle weighs m and its masses keep their shares. */
void scenario_prepare(const struct scenario *sc, struct model_inst *mi)
{
	const struct model *m = sc->model;
	double ratio = sc->vehicle_mass_kg / model_own_mass(m);

	if (sc->scale_with_mass || !(sc->vehicle_mass_kg > 0)) {
		model_inst_prepare(mi, m, sc->speed_kmh, sc->vehicle_mass_kg,
				   sc->params, sc->params_set, sc->design, sc->model_data);
		return;
	}
	model_inst_prepare(mi, m, sc->speed_kmh, 0, sc->params, sc->params_set,
			   sc->design, sc->model_data);
	for (const int *i = m->vehicle_mass_params; *i >= 0; i++)
		if (!sc->params_set[*i])
			mi->p[*i] *= ratio;
}

/* The structure and the overlap on a prepared instance (SPEC 12). */
static void prepare_extras(struct model_inst *mi,
			   const struct scenario_structure *st, double overlap)
{
	if (st->plastic)
		model_inst_set_structure(mi, 1, st->unload_k);
	if (overlap > 0 && overlap < 1)
		mi->overlap = overlap;
}

void sim_init(struct sim *r)
{
	memset(&r->mi, 0, offsetof(struct model_inst, priv));
	trace_init(&r->tr);
	memset(&r->mx, 0, sizeof(r->mx));
	r->coll = NULL;
	r->metrics_skip = 0;
	r->lean = 0;
}

void sim_release(struct sim *r)
{
	trace_release(&r->tr);
	if (r->coll) {
		trace_release(&r->coll->ctr);
		trace_release(&r->coll->ptr);
		free(r->coll);
		r->coll = NULL;
	}
}

/* A run against a partner: the composite, then each side's own trace
 * and metrics, the collision figures, the subject's validity in the
 * interface's frame. */
static int sim_run_collision(const struct scenario *sc, struct solver *s,
			     struct sim *r, const struct solve_opts *o,
			     struct err *e)
{
	const struct scenario_load_case *lc = &sc->load_case;
	struct sim_collision *cx = r->coll;
	struct model_inst *partner = NULL;
	struct trace loc;
	struct metrics cmx;

	if (!cx) {
		cx = r->coll = xmalloc(sizeof(*cx));
		trace_init(&cx->ctr);
		trace_init(&cx->ptr);
	}
	if (lc->spec.type == COLLISION_VEHICLE) {
		const struct scenario_partner *p = &lc->partner;
		partner = &cx->pmi;
		model_inst_prepare(partner, p->model, lc->spec.partner_speed_kmh,
				   p->vehicle_mass_kg, p->params, p->params_set,
				   p->design, p->has_data ? p->data : NULL);
		prepare_extras(partner, &p->structure, lc->overlap);
	}
	r->tr.lean = 0;  /* the side traces are cut from the full composite */
	if (collision_prepare(&cx->c, &lc->spec, &r->mi, partner, &cx->cmi, e))
		return -1;
	if (solve_run(s, &cx->cmi, o, &cx->ctr, e)) {
		if (e->status == ERR_BAD_INPUT && !e->field[0])
			snprintf(e->field, sizeof(e->field), "load_case");
		return -1;
	}
	unsigned parts = METRICS_ALL & ~r->metrics_skip;
	/* of the composite's metrics only its energy balance is read */
	metrics_compute_parts(&cx->cmi, &cx->ctr, &sc->target, 0, &cmx);
	collision_side_trace(&cx->c, &cx->ctr, 0, &r->tr);
	metrics_compute_parts(&r->mi, &r->tr, &sc->target, parts, &r->mx);
	r->mx.energy_balance_error = cmx.energy_balance_error;
	memset(&cx->pmx, 0, sizeof(cx->pmx));
	if (partner) {
		struct target_pulse tp;
		target_pulse_default(lc->spec.partner_speed_kmh, &tp);
		collision_side_trace(&cx->c, &cx->ctr, 1, &cx->ptr);
		metrics_compute_parts(partner, &cx->ptr, &tp, parts, &cx->pmx);
		cx->pmx.energy_balance_error = cmx.energy_balance_error;
	}
	collision_summarize(&cx->c, &cx->ctr, &cx->sum);
	/* the barrier checks hold in the interface's frame, for both sides:
	 * a front through the interface is two fronts passing through each
	 * other */
	trace_init(&loc);
	collision_side_trace_local(&cx->c, &cx->ctr, 0, &loc);
	validity_check(&r->mi, &loc, &r->mx, &r->val);
	if (partner) {
		struct validity pv;
		collision_side_trace_local(&cx->c, &cx->ctr, 1, &loc);
		validity_check(partner, &loc, &cx->pmx, &pv);
		for (int i = 0; i < pv.n && r->val.n < VALIDITY_MAX; i++) {
			/* the balance is the same two-sided figure: once */
			if (strcmp(pv.items[i].code, "energy_balance") == 0 ||
			    strcmp(pv.items[i].code, "integrator_fallback") == 0)
				continue;
			struct validity_item *it = &r->val.items[r->val.n++];
			*it = pv.items[i];
			snprintf(it->message, sizeof(it->message), "partner: %.180s",
				 pv.items[i].message);
			if (it->kind == VALIDITY_INVALID)
				r->val.valid = 0;
		}
	}
	for (int i = 0; i < r->val.n; i++) {
		if (partner && strcmp(r->val.items[i].code, "integrator_fallback") == 0)
			snprintf(r->val.items[i].message, sizeof(r->val.items[i].message),
				 "a fallback integrator ran (%s): the contact plate between "
				 "the two fronts is stiff against a damped front (expected, "
				 "slower; docs/load_cases.md)", cx->ctr.method);
		if (strcmp(r->val.items[i].code, "barrier_penetration") == 0) {
			char m[sizeof(r->val.items[i].message)];
			snprintf(m, sizeof(m), "the fronts pass through each other: %.150s",
				 r->val.items[i].message);
			memcpy(r->val.items[i].message, m, sizeof(m));
		}
	}
	trace_release(&loc);
	return 0;
}

int sim_run(const struct scenario *sc, struct solver *s, struct sim *r,
	    struct err *e)
{
	struct solve_opts o;

	solve_opts_default(&o);
	solve_opts_set_integrator(&o, sc->integrator);
	o.end_time_s = sc->end_time_s;
	o.sample_rate_hz = sc->sample_rate_hz;
	scenario_prepare(sc, &r->mi);
	prepare_extras(&r->mi, &sc->structure, sc->load_case.overlap);
	if (sc->load_case.spec.type != COLLISION_RIGID_BARRIER)
		return sim_run_collision(sc, s, r, &o, e);
	if (r->coll) {
		/* a wall run on a sim that ran a collision before */
		trace_release(&r->coll->ctr);
		trace_release(&r->coll->ptr);
		free(r->coll);
		r->coll = NULL;
	}
	r->tr.lean = r->lean;
	if (solve_run(s, &r->mi, &o, &r->tr, e)) {
		if (e->status == ERR_BAD_INPUT && !e->field[0])
			snprintf(e->field, sizeof(e->field), "params");
		return -1;
	}
	metrics_compute_parts(&r->mi, &r->tr, &sc->target,
			      METRICS_ALL & ~r->metrics_skip, &r->mx);
	validity_check(&r->mi, &r->tr, &r->mx, &r->val);
	return 0;
}
