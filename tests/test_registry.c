/*
 * Registry-wide self-checks: every registered model's declared counts
 * agree with what its callbacks write.  For each model, at rest and along
 * a real run:
 *   - init writes exactly n_state states (no more: a sentinel past them
 *     survives) and outputs/rhs write no derivative past n_state;
 *   - roots writes exactly n_roots switching functions (all of them finite,
 *     none past n_roots);
 *   - outputs raise only flags below n_flags and report no element past
 *     n_elems;
 *   - the table's own lists have the lengths they declare (mass names,
 *     element names, flag names, vehicle-mass indices inside the table).
 * A hand-typed count that drifts from the code fails here.
 */
#include <string.h>
#include "test.h"
#include "../models/model.h"
#include "../models/solve.h"

#define SENTINEL 1234567.0

static int count_written(const double *v, int max)
{
	int n = 0;
	for (int i = 0; i < max; i++)
		if (v[i] != SENTINEL)
			n = i + 1;
	return n;
}

static void fill(double *v, int n)
{
	for (int i = 0; i < n; i++)
		v[i] = SENTINEL;
}

static void check_table(const struct model *m)
{
	CHECK(m->n_masses >= 2 && m->n_masses <= MODEL_MAX_MASSES, "%s: n_masses %d", m->id,
	      m->n_masses);
	CHECK(m->n_state >= 2 * m->n_masses && m->n_state <= MODEL_MAX_STATE,
	      "%s: n_state %d for %d masses", m->id, m->n_state, m->n_masses);
	CHECK(m->n_roots >= 0 && m->n_roots <= MODEL_MAX_ROOTS, "%s: n_roots", m->id);
	CHECK(m->n_elems >= 1 && m->n_elems <= MODEL_MAX_ELEMS, "%s: n_elems", m->id);
	CHECK(m->n_params <= MODEL_MAX_PARAMS && m->n_design <= MODEL_MAX_DESIGN &&
	      m->n_flags <= MODEL_MAX_FLAGS, "%s: table sizes within bounds", m->id);
	for (int k = 0; k < m->n_masses; k++)
		CHECK(m->mass_names[k] && *m->mass_names[k], "%s: mass %d named", m->id, k);
	for (int k = 0; k < m->n_elems; k++)
		CHECK(m->elems[k].name && *m->elems[k].name, "%s: element %d named", m->id, k);
	for (int k = 0; k < m->n_flags; k++)
		CHECK(m->flag_names[k] && *m->flag_names[k], "%s: flag %d named", m->id, k);
	int nvm = 0;
	for (const int *i = m->vehicle_mass_params; *i >= 0; i++, nvm++)
		CHECK(*i < m->n_params, "%s: vehicle mass index %d in the table", m->id, *i);
	CHECK(nvm >= 1, "%s: at least one vehicle mass parameter", m->id);
	for (int i = 0; i < m->n_params; i++)
		CHECK(model_param_index(m, m->params[i].name) == i, "%s: parameter '%s' unique",
		      m->id, m->params[i].name);
}

/* The optional fast paths give outputs' values bit for bit: record its
 * row, rhs_power rhs's derivative and outputs' powers. */
static void check_fast_paths(const struct model_inst *mi,
			     const struct model_mode *md, double t,
			     const double *y, const struct model_out *o,
			     const char *where)
{
	const struct model *m = mi->m;
	int nm = m->n_masses, ne = m->n_elems, same = 1;

	if (m->record) {
		double acc[MODEL_MAX_MASSES], def, exc, f[MODEL_MAX_ELEMS];
		double st[MODEL_MAX_ELEMS], sto[MODEL_MAX_ELEMS];
		unsigned flags;
		struct model_row row = {acc, &def, &exc, f, st, sto, &flags};
		m->record(mi, md, t, y, &row);
		for (int k = 0; k < nm; k++)
			same &= acc[k] == o->acc[k];
		for (int k = 0; k < ne; k++)
			same &= f[k] == o->force[k] && st[k] == o->stroke[k] &&
				sto[k] == o->stored[k];
		same &= def == o->deformation && exc == o->excursion &&
			flags == o->flags;
		CHECK(same, "%s %s: record writes what outputs gives", m->id, where);
	}
	if (m->rhs_power) {
		double a[MODEL_MAX_STATE], b[MODEL_MAX_STATE];
		double pd[MODEL_MAX_ELEMS], pv[MODEL_MAX_ELEMS];
		int ra = m->rhs(mi, md, t, y, a);
		int rb = m->rhs_power(mi, md, t, y, b, pd, pv);
		same = ra == rb;
		for (int i = 0; i < m->n_state; i++)
			same &= a[i] == b[i];
		for (int k = 0; k < ne; k++)
			same &= pd[k] == o->pdiss[k] && pv[k] == o->pvisc[k];
		CHECK(same, "%s %s: rhs_power is rhs with outputs' powers", m->id, where);
	}
}

/* The callbacks at one state: counts of what each writes. */
static void check_callbacks(const struct model_inst *mi, struct model_mode *md,
			    double t, const double *y, const char *where)
{
	const struct model *m = mi->m;
	double g[MODEL_MAX_ROOTS + 4], yd[MODEL_MAX_STATE + 4];
	struct model_out o;

	fill(g, MODEL_MAX_ROOTS + 4);
	m->roots(mi, md, t, y, g);
	CHECK(count_written(g, MODEL_MAX_ROOTS + 4) == m->n_roots,
	      "%s %s: roots writes %d functions, table says n_roots %d", m->id, where,
	      count_written(g, MODEL_MAX_ROOTS + 4), m->n_roots);
	int finite = 1;
	for (int i = 0; i < m->n_roots; i++)
		finite &= isfinite(g[i]);
	CHECK(finite, "%s %s: switching functions finite", m->id, where);
	fill(yd, MODEL_MAX_STATE + 4);
	CHECK(m->rhs(mi, md, t, y, yd) == 0, "%s %s: rhs ok", m->id, where);
	CHECK(count_written(yd, MODEL_MAX_STATE + 4) <= m->n_state,
	      "%s %s: rhs writes no derivative past n_state %d", m->id, where, m->n_state);
	memset(&o, 0, sizeof(o));
	m->outputs(mi, md, t, y, &o);
	CHECK((o.flags >> m->n_flags) == 0, "%s %s: flags 0x%x within n_flags %d", m->id,
	      where, o.flags, m->n_flags);
	int extra = 0;
	for (int k = m->n_elems; k < MODEL_MAX_ELEMS; k++)
		extra |= o.force[k] != 0 || o.stored[k] != 0 || o.pdiss[k] != 0;
	CHECK(!extra, "%s %s: no element output past n_elems %d", m->id, where, m->n_elems);
	check_fast_paths(mi, md, t, y, &o, where);
}

static void check_model(const struct model *m, struct solver *s)
{
	struct model_inst *mi = malloc(sizeof(*mi));
	double y[MODEL_MAX_STATE + 4];
	struct model_mode md;
	struct solve_opts o;
	struct trace tr;
	struct err e;

	check_table(m);
	model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
	fill(y, MODEL_MAX_STATE + 4);
	memset(&md, 0, sizeof(md));
	CHECK(m->init(mi, y, &md) == 0, "%s: init accepts the defaults (%s)", m->id, mi->why);
	CHECK(count_written(y, MODEL_MAX_STATE + 4) <= m->n_state,
	      "%s: init writes no state past n_state %d", m->id, m->n_state);
	for (int i = 0; i < m->n_state; i++)
		if (y[i] == SENTINEL)
			y[i] = 0; /* a state init leaves as it is (zeroed by prepare) */
	check_callbacks(mi, &md, 0, y, "at contact");

	/* along a run: re-evaluate at the state of a few samples, with the
	 * mode the run had there reconstructed by replaying init (the mode
	 * only changes the branch, not the count) */
	solve_opts_default(&o);
	trace_init(&tr);
	model_inst_prepare(mi, m, 56, 0, NULL, NULL, NULL, NULL);
	CHECK(solve_run(s, mi, &o, &tr, &e) == 0, "%s: runs at 56 km/h (%s)", m->id, e.msg);
	for (int q = 1; q <= 3 && tr.n > 4; q++) {
		int i = q * (tr.n - 1) / 4;
		double yq[MODEL_MAX_STATE + 4];
		char where[32];
		memcpy(yq, y, sizeof(yq));
		for (int k = 0; k < m->n_masses; k++) {
			yq[2 * k] = tr.x[i * m->n_masses + k];
			yq[2 * k + 1] = tr.v[i * m->n_masses + k];
		}
		snprintf(where, sizeof where, "at %.0f ms", 1e3 * tr.t[i]);
		check_callbacks(mi, &md, tr.t[i], yq, where);
	}
	trace_release(&tr);
	free(mi);
}

int main(void)
{
	struct solver *s = solver_new();
	int n = 0;

	for (int i = 0; model_table[i]; i++, n++)
		check_model(model_table[i], s);
	CHECK(n == model_count() && n >= 9, "registry lists %d models", n);
	solver_free(s);
	TEST_MAIN_END();
}
