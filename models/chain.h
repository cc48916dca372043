/*
 * chain.h - the frontal chain shared by the lumped-parameter models of
 * SPEC 3 (bl, id, iv, ed, eidv, evis).
 *
 * Two topologies:
 *   2-DOF: barrier -> [front members in parallel] -> vehicle m_v
 *   3-DOF: barrier -> [front members] -> bumper m_b -> [rear members] -> vehicle
 * plus the occupant m_o tied to the vehicle by the restraint with slack.
 * Front members touch the barrier and can only push (elem_barrier_eval);
 * rear members are Voigt elements that carry load both ways.
 *
 * A model file fills a `struct chain` from its parameters and design
 * factors in its init (chain_setup), and uses the chain_* callbacks for
 * everything else, so each model file holds only its equations' data.
 *
 * State: y = [x_v, v_v, x_o, v_o, (x_b, v_b,) s_free of each front member].
 * Mode: s[0] restraint engaged; s[1 + j] front member j in contact;
 * s[CHAIN_S_PLASTIC] the structure's unloading mode (ELEM_PL_*) and h[0]
 * its largest crush, when it unloads plastically (SPEC 12).
 * Roots: restraint slack; each front member's contact root; then two per
 * member with an end stop (free travel, second stage); then the
 * structure's two plastic switches (held at 1 when it is elastic).
 *
 * The structure is front member 0 of a 2-DOF chain, rear member 0 of a
 * 3-DOF chain; it is the member that unloads plastically when the
 * instance asks for it (model_inst.structure_plastic).
 */
#ifndef CRASHPULSE_CHAIN_H
#define CRASHPULSE_CHAIN_H

#include "model.h"

enum { CHAIN_MAX_MEMBERS = 3, CHAIN_S_PLASTIC = 1 + CHAIN_MAX_MEMBERS };

struct chain_member {
	struct elem_voigt e;
	int elem;   /* index into the model's elems[] */
	int flag;   /* index into flag_names[] for "stop reached", or -1 */
};

struct chain {
	int three_dof;
	double m_v, m_o, m_b;
	double k_o, c_o, slack;
	int restraint_elem;
	int n_front, n_rear;
	/* filled by chain_setup from the instance: the structure unloads
	 * plastically along k_unload (N/m) */
	int plastic;
	double k_unload;
	struct chain_member front[CHAIN_MAX_MEMBERS];
	struct chain_member rear[CHAIN_MAX_MEMBERS];
};

/* Copy c into mi's workspace and fill masses, y and the mode. */
int chain_setup(struct model_inst *mi, const struct chain *c, double *y,
		struct model_mode *md);

/* Number of states and roots of a chain (for the model table). */
#define CHAIN_N_STATE(three_dof, n_front) (4 + 2 * (three_dof) + (n_front))
/* The restraint slack, one contact root per front member, two per member
 * with an end stop, two for the structure's plastic unloading
 * (chain_roots writes them in that order). */
#define CHAIN_N_ROOTS(n_front, n_stops) (1 + (n_front) + 2 * (n_stops) + 2)

int chain_rhs(const struct model_inst *mi, const struct model_mode *md,
	      double t, const double *y, double *ydot);
/* chain_rhs with the element powers (model.rhs_power). */
int chain_rhs_power(const struct model_inst *mi, const struct model_mode *md,
		    double t, const double *y, double *ydot, double *pdiss,
		    double *pvisc);
void chain_roots(const struct model_inst *mi, const struct model_mode *md,
		 double t, const double *y, double *g);
void chain_on_root(const struct model_inst *mi, struct model_mode *md,
		   double t, double *y, const int *found);
void chain_outputs(const struct model_inst *mi, const struct model_mode *md,
		   double t, const double *y, struct model_out *o);
/* chain_outputs but the powers, into a trace row (model.record). */
void chain_record(const struct model_inst *mi, const struct model_mode *md,
		  double t, const double *y, const struct model_row *row);

/* The callbacks of every chain model's struct model, in one place:
 * `.init = NAME_init, CHAIN_CALLBACKS,` */
#define CHAIN_CALLBACKS                                                    \
	.rhs = chain_rhs, .rhs_power = chain_rhs_power, .roots = chain_roots, \
	.on_root = chain_on_root, .outputs = chain_outputs,                   \
	.record = chain_record

#endif
