/*
 * This file contains the sampled histories of a run (struct trace of
 * solve.h) and the two steps every integrator shares: starting a run
 * (checks, the model's init, the trace reset) and recording one sample.
 * Both integrators (solve.c's CVODE driver, dopri.c) write their samples
 * through trace_record, so a trace means the same whichever one ran.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "solve.h"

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

void trace_reserve(struct trace *tr, int n, int nm, int ne)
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

int trace_begin(struct trace *tr, struct model_inst *mi,
		const struct solve_opts *o, double *y, struct model_mode *md,
		struct err *e)
{
	const struct model *m = mi->m;
	double T = o->end_time_s;

	if (!(T > 0) || !(o->sample_rate_hz > 0))
		return err_set(e, ERR_BAD_INPUT, "end time and sample rate must be > 0");
	int ns = (int)floor(T * o->sample_rate_hz + 1e-9) + 1;
	mi->why[0] = 0;
	memset(md, 0, sizeof(*md));
	memset(y, 0, sizeof(double) * (size_t)(m->n_state + 2 * m->n_elems));
	if (m->init(mi, y, md) != 0)
		return err_set(e, ERR_BAD_INPUT, "%s", mi->why[0] ? mi->why
				: "parameters rejected by the model");
	trace_reserve(tr, ns, m->n_masses, m->n_elems);
	tr->n = ns;
	tr->flags_any = 0;
	tr->steps = tr->rhs_evals = tr->switches = 0;
	tr->rtol = o->rtol;
	tr->atol = o->atol;
	tr->ke0 = 0;
	tr->lean_dmax = -INFINITY;
	for (int k = 0; k < m->n_masses; k++)
		tr->ke0 += 0.5 * mi->mass[k] * y[2 * k + 1] * y[2 * k + 1];
	return 0;
}

/* The states of sample i: positions, velocities. */
static inline void trace_states(struct trace *tr, int nm, int i, double t,
			 const double *y)
{
	tr->t[i] = t;
	for (int k = 0; k < nm; k++) {
		tr->x[i * nm + k] = y[2 * k];
		tr->v[i * nm + k] = y[2 * k + 1];
	}
}

void trace_energies(struct trace *tr, const struct model_inst *mi, int i,
		    const double *y)
{
	int ne = mi->m->n_elems;
	const double *q = y + mi->m->n_state;

	for (int k = 0; k < ne; k++) {
		tr->diss[i * ne + k] = q[k];
		tr->visc[i * ne + k] = q[ne + k];
	}
}

/* Sample i's outputs (accelerations, crush, element forces, flags). */
static inline void trace_outputs(struct trace *tr, const struct model_inst *mi,
			  const struct model_mode *md, int i, double t,
			  const double *y)
{
	const struct model *m = mi->m;
	struct model_out o;
	int nm = m->n_masses, ne = m->n_elems;

	if (m->record) {
		/* straight into the row: no model_out, no powers */
		struct model_row row = {tr->a + i * nm, tr->deformation + i,
					tr->excursion + i, tr->force + i * ne,
					tr->stroke + i * ne, tr->stored + i * ne,
					tr->flags + i};
		m->record(mi, md, t, y, &row);
		tr->flags_any |= tr->flags[i];
		return;
	}
	m->outputs(mi, md, t, y, &o);
	for (int k = 0; k < nm; k++)
		tr->a[i * nm + k] = o.acc[k];
	tr->deformation[i] = o.deformation;
	tr->excursion[i] = o.excursion;
	for (int k = 0; k < ne; k++) {
		tr->force[i * ne + k] = o.force[k];
		tr->stroke[i * ne + k] = o.stroke[k];
		tr->stored[i * ne + k] = o.stored[k];
	}
	tr->flags[i] = o.flags;
	tr->flags_any |= o.flags;
}

int trace_record_lean(struct trace *tr, const struct model_inst *mi,
		      const struct model_mode *md, int i, double t, const double *y)
{
	trace_states(tr, mi->m->n_masses, i, t, y);
	trace_outputs(tr, mi, md, i, t, y);
	/* metrics.c's peaks: the first sample of the largest crush wins
	 * (a scan with > from -INFINITY) */
	double d = tr->deformation[i];
	int need = (i == 0 || i == tr->n - 1) ? 2 : d > tr->lean_dmax;
	tr->lean_dmax = d > tr->lean_dmax ? d : tr->lean_dmax;
	return need;
}

void trace_record(struct trace *tr, const struct model_inst *mi,
		  const struct model_mode *md, int i, double t, const double *y)
{
	if (tr->lean) {
		if (trace_record_lean(tr, mi, md, i, t, y))
			trace_energies(tr, mi, i, y);
		return;
	}
	trace_states(tr, mi->m->n_masses, i, t, y);
	trace_energies(tr, mi, i, y);
	trace_outputs(tr, mi, md, i, t, y);
}
