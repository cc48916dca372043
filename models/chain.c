/*
 * This file contains the frontal chain (chain.h): the equations of motion
 * shared by the lumped models of SPEC 3, their switching functions and
 * their outputs.
 *
 *   m_o x_o'' = -F_rest
 *   2-DOF: m_v x_v'' = -sum F_front(x_v) + F_rest
 *   3-DOF: m_b x_b'' = sum F_rear(x_v - x_b) - sum F_front(x_b)
 *          m_v x_v'' = -sum F_rear(x_v - x_b) + F_rest
 *   F_rest = k_o (x_o - x_v - delta_oc) + c_o (v_o - v_v) once the slack
 *            is taken up, else 0 (SPEC 3, exactly as written)
 */
#include <math.h>
#include <string.h>
#include "chain.h"

struct chain_state {
	struct elem_eval front[CHAIN_MAX_MEMBERS];
	struct elem_eval rear[CHAIN_MAX_MEMBERS];
	double f_rest, w_rest, rel, relv;
	double a_v, a_o, a_b;
	double p_plastic;       /* the plastic structure's dissipated power */
};

static const struct chain *chain_of(const struct model_inst *mi)
{
	return (const struct chain *)(const void *)mi->priv;
}

static int free_index(const struct chain *c, int j)
{
	return 4 + 2 * c->three_dof + j;
}

/* Mass the front members bear on: the bumper (3-DOF) or the vehicle. */
static void front_mass(const struct chain *c, const double *y, double *x,
		       double *v)
{
	*x = c->three_dof ? y[4] : y[0];
	*v = c->three_dof ? y[5] : y[1];
}

/* Inlined into each caller (measured: 5 % of a run's instructions, the
 * state no longer passed through memory). */
static inline __attribute__((always_inline)) void
chain_eval(const struct chain *c, const struct model_mode *md, const double *y,
	   struct chain_state *st)
{
	double xf, vf, sum_front = 0, sum_rear = 0;

	front_mass(c, y, &xf, &vf);
	for (int j = 0; j < c->n_front; j++) {
		elem_barrier_eval(&c->front[j].e, md->s[1 + j], xf, vf,
				  y[free_index(c, j)], &st->front[j]);
		if (c->plastic && j == 0 && !c->three_dof)
			elem_plastic_eval(&c->front[0].e, c->k_unload,
					  md->s[CHAIN_S_PLASTIC], md->h[0],
					  st->front[0].s, st->front[0].sd,
					  &st->front[0], &st->p_plastic);
		sum_front += st->front[j].f;
	}
	for (int j = 0; j < c->n_rear; j++) {
		elem_voigt_eval(&c->rear[j].e, y[0] - y[4], y[1] - y[5],
				&st->rear[j]);
		if (c->plastic && j == 0)
			elem_plastic_eval(&c->rear[0].e, c->k_unload,
					  md->s[CHAIN_S_PLASTIC], md->h[0],
					  y[0] - y[4], y[1] - y[5],
					  &st->rear[0], &st->p_plastic);
		sum_rear += st->rear[j].f;
	}
	st->rel = y[2] - y[0];
	st->relv = y[3] - y[1];
	st->f_rest = elem_restraint_force(md->s[0], st->rel, st->relv, c->k_o,
					  c->c_o, c->slack, &st->w_rest);
	st->a_o = -st->f_rest / c->m_o;
	if (c->three_dof) {
		st->a_b = (sum_rear - sum_front) / c->m_b;
		st->a_v = (-sum_rear + st->f_rest) / c->m_v;
	} else {
		st->a_b = 0;
		st->a_v = (-sum_front + st->f_rest) / c->m_v;
	}
}

int chain_setup(struct model_inst *mi, const struct chain *c, double *y,
		struct model_mode *md)
{
	_Static_assert(sizeof(struct chain) <= sizeof(mi->priv),
		       "chain must fit the model workspace");
	if (c->m_v <= 0 || c->m_o <= 0 || (c->three_dof && c->m_b <= 0))
		return -1;
	if (mi->structure_plastic && !(mi->structure_unload_k > 0))
		return model_why(mi, "'structure.unloading_slope_n_per_m' must be > 0");
	if (mi->overlap < 0 || mi->overlap > 1)
		return model_why(mi, "'load_case.overlap' must be in (0, 1]");
	memcpy(mi->priv, c, sizeof(*c));
	struct chain *cc = (struct chain *)(void *)mi->priv;
	cc->plastic = mi->structure_plastic;
	cc->k_unload = mi->structure_unload_k;
	if (mi->overlap > 0 && mi->overlap < 1) {
		/* a 1-D offset: that share of every member engages */
		double w = mi->overlap;
		struct chain_member *mb[2 * CHAIN_MAX_MEMBERS];
		int n = 0;
		for (int j = 0; j < cc->n_front; j++)
			mb[n++] = &cc->front[j];
		for (int j = 0; j < cc->n_rear; j++)
			mb[n++] = &cc->rear[j];
		for (int j = 0; j < n; j++) {
			struct elem_voigt *v = &mb[j]->e;
			v->k *= w;
			v->knl *= w;
			v->cl *= w;
			v->c2 *= w;
			v->cnl *= w;
			v->kr1 *= w;
			v->kr2 *= w;
		}
		cc->k_unload *= w;
	}
	mi->mass[0] = c->m_v;
	mi->mass[1] = c->m_o;
	if (c->three_dof)
		mi->mass[2] = c->m_b;
	memset(y, 0, sizeof(double) * (size_t)mi->m->n_state);
	y[1] = y[3] = mi->v0;
	if (c->three_dof)
		y[5] = mi->v0;
	memset(md, 0, sizeof(*md));
	md->s[0] = c->slack <= 0; /* no slack: engaged from the start */
	for (int j = 0; j < c->n_front; j++)
		md->s[1 + j] = 1;
	return 0;
}

/* The derivative from an evaluated state st; 1 if not finite. */
static int chain_deriv(const struct model_inst *mi, const struct chain *c,
		       const struct model_mode *md, const struct chain_state *st,
		       const double *y, double *ydot)
{
	ydot[0] = y[1];
	ydot[1] = st->a_v;
	ydot[2] = y[3];
	ydot[3] = st->a_o;
	if (c->three_dof) {
		ydot[4] = y[5];
		ydot[5] = st->a_b;
	}
	for (int j = 0; j < c->n_front; j++)
		ydot[free_index(c, j)] = md->s[1 + j] ? 0 : st->front[j].sd;
	for (int i = 0; i < mi->m->n_state; i++)
		if (!isfinite(ydot[i]))
			return 1;
	return 0;
}

int chain_rhs(const struct model_inst *mi, const struct model_mode *md,
	      double t, const double *y, double *ydot)
{
	const struct chain *c = chain_of(mi);
	struct chain_state st;

	(void)t;
	chain_eval(c, md, y, &st);
	return chain_deriv(mi, c, md, &st, y, ydot);
}

/* Every element's power, exactly as chain_outputs puts it. */
static void chain_powers(const struct chain *c, const struct model_mode *md,
			 const struct chain_state *st, double *pdiss,
			 double *pvisc)
{
	for (int j = 0; j < c->n_front; j++)
		pdiss[c->front[j].elem] = pvisc[c->front[j].elem] = st->front[j].pvisc;
	for (int j = 0; j < c->n_rear; j++)
		pdiss[c->rear[j].elem] = pvisc[c->rear[j].elem] = st->rear[j].pvisc;
	int r = c->restraint_elem;
	pvisc[r] = md->s[0] ? c->c_o * st->relv * st->relv : 0;
	pdiss[r] = pvisc[r];
	if (c->plastic)
		pdiss[c->three_dof ? c->rear[0].elem : c->front[0].elem] = st->p_plastic;
}

int chain_rhs_power(const struct model_inst *mi, const struct model_mode *md,
		    double t, const double *y, double *ydot, double *pdiss,
		    double *pvisc)
{
	const struct chain *c = chain_of(mi);
	struct chain_state st;

	(void)t;
	chain_eval(c, md, y, &st);
	chain_powers(c, md, &st, pdiss, pvisc);
	return chain_deriv(mi, c, md, &st, y, ydot);
}

static void stop_roots(const struct chain_member *mb, const struct elem_eval *r,
		       double *g, int *k)
{
	if (!mb->e.stop)
		return;
	g[(*k)++] = r->s - mb->e.s0;
	g[(*k)++] = r->s - mb->e.s1;
}

void chain_roots(const struct model_inst *mi, const struct model_mode *md,
		 double t, const double *y, double *g)
{
	const struct chain *c = chain_of(mi);
	struct chain_state st;
	double xf, vf;
	int k = 0;

	(void)t;
	chain_eval(c, md, y, &st);
	front_mass(c, y, &xf, &vf);
	g[k++] = st.rel - c->slack;
	for (int j = 0; j < c->n_front; j++)
		g[k++] = elem_barrier_root(md->s[1 + j], &st.front[j], xf);
	for (int j = 0; j < c->n_front; j++)
		stop_roots(&c->front[j], &st.front[j], g, &k);
	for (int j = 0; j < c->n_rear; j++)
		stop_roots(&c->rear[j], &st.rear[j], g, &k);
	if (c->plastic) {
		/* the structure's raw compression and rate */
		double s = c->three_dof ? y[0] - y[4] : xf;
		double sd = c->three_dof ? y[1] - y[5] : vf;
		if (!c->three_dof && !md->s[1]) {
			s = y[free_index(c, 0)];
			sd = 0;
		}
		elem_plastic_roots(c->three_dof ? &c->rear[0].e : &c->front[0].e,
				   c->k_unload, md->s[CHAIN_S_PLASTIC], md->h[0],
				   s, sd, &g[k]);
	} else {
		g[k] = g[k + 1] = 1;
	}
}

void chain_on_root(const struct model_inst *mi, struct model_mode *md,
		   double t, double *y, const int *found)
{
	const struct chain *c = chain_of(mi);
	double xf, vf;

	(void)t;
	front_mass(c, y, &xf, &vf);
	if (found[0] > 0)
		md->s[0] = 1;
	else if (found[0] < 0)
		md->s[0] = 0;
	if (c->plastic) {
		/* before the contact switches: the raw compression in the
		 * contact state the roots were evaluated in */
		double s = c->three_dof ? y[0] - y[4]
			   : md->s[1] ? xf : y[free_index(c, 0)];
		md->s[CHAIN_S_PLASTIC] = elem_plastic_switch(
			md->s[CHAIN_S_PLASTIC], &md->h[0], s,
			&found[mi->m->n_roots - 2]);
	}
	for (int j = 0; j < c->n_front; j++) {
		int was = md->s[1 + j];
		md->s[1 + j] = elem_barrier_switch(&c->front[j].e, md->s[1 + j],
						   found[1 + j], xf, vf,
						   &y[free_index(c, j)]);
		/* a plastic structure leaves the barrier only through its
		 * slack mode (force 0 at its permanent crush), where it stays
		 * in contact: its crush is held in the mode, not in s_free */
		if (c->plastic && j == 0 && !c->three_dof && was && !md->s[1]) {
			md->s[1] = 1;
			y[free_index(c, 0)] = 0;
		}
	}
	/* stop roots change no mode: the solver restarts at them */
}

static void put_elem(const struct model_row *row, int i,
		     const struct elem_eval *r)
{
	row->force[i] = r->f;
	row->stroke[i] = r->s;
	row->stored[i] = r->stored;
}

static unsigned stop_flag(const struct chain_member *mb,
			  const struct elem_eval *r)
{
	if (mb->flag < 0 || !mb->e.stop || r->s < mb->e.s0)
		return 0;
	return 1u << mb->flag;
}

/* The outputs of an evaluated state but the powers (model.record). */
static void chain_put(const struct chain *c, const double *y,
		      const struct chain_state *st, const struct model_row *row)
{
	unsigned flags = 0;

	row->acc[0] = st->a_v;
	row->acc[1] = st->a_o;
	if (c->three_dof)
		row->acc[2] = st->a_b;
	/* 2-DOF: the crush of the structure (front member 0 in every chain
	 * model), x_v while it touches the barrier, its own (relaxed)
	 * compression once the vehicle has left it */
	*row->deformation = !c->three_dof ? st->front[0].s
			    : c->plastic ? st->rear[0].s : y[0] - y[4];
	*row->excursion = st->rel;
	for (int j = 0; j < c->n_front; j++) {
		put_elem(row, c->front[j].elem, &st->front[j]);
		flags |= stop_flag(&c->front[j], &st->front[j]);
	}
	for (int j = 0; j < c->n_rear; j++) {
		put_elem(row, c->rear[j].elem, &st->rear[j]);
		flags |= stop_flag(&c->rear[j], &st->rear[j]);
	}
	int r = c->restraint_elem;
	row->force[r] = st->f_rest;
	row->stroke[r] = st->rel;
	row->stored[r] = st->w_rest;
	*row->flags = flags;
}

void chain_outputs(const struct model_inst *mi, const struct model_mode *md,
		   double t, const double *y, struct model_out *o)
{
	const struct chain *c = chain_of(mi);
	struct chain_state st;
	struct model_row row = {o->acc, &o->deformation, &o->excursion,
				o->force, o->stroke, o->stored, &o->flags};

	(void)t;
	chain_eval(c, md, y, &st);
	/* every element of a chain model is set here: no memset, this runs
	 * at every quadrature evaluation */
	chain_put(c, y, &st, &row);
	o->acc[2] = st.a_b;
	chain_powers(c, md, &st, o->pdiss, o->pvisc);
}

void chain_record(const struct model_inst *mi, const struct model_mode *md,
		  double t, const double *y, const struct model_row *row)
{
	const struct chain *c = chain_of(mi);
	struct chain_state st;

	(void)t;
	chain_eval(c, md, y, &st);
	chain_put(c, y, &st, row);
}
