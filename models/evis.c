/*
 * evis - extended Voigt + integrated damper, 3-DOF (SPEC 3).
 *
 *   barrier -> extended Voigt (k2, c2, extended stop) -> bumper m_b
 *           -> [structure || integrated damper (c1, integrated stop)]
 *           -> vehicle m_v
 *   F_2 = k2 s + c_L,2 s' + c_NL,2 s'^3 + F_stop,e(s),  k2 = lambda2 k_eqv
 *   F_1 = c_L,1 s' + c_NL,1 s'^3 + F_stop,i(s)  (no spring)
 *   c_i = mu_i (d_L, d_NL)
 *
 * That is eidv with lambda1 = 0: the equations, parameters and state are
 * eidv's (eidv.c); only the design factors differ.
 */
#include <math.h>
#include "model.h"
#include "chain.h"
#include "eidv.h"

enum { D_LAMBDA2, D_MU1, D_MU2, D_N };

static const struct model_param evis_design[D_N] = {
	{"lambda2", "1", "extended stiffness factor, k2 = lambda2 k_eqv", 0.1, 0, 2, 0},
	{"mu1", "1", "integrated damping factor, c1 = mu1 (d_L, d_NL)", 2.0, 0, 10, 0},
	{"mu2", "1", "extended damping factor, c2 = mu2 (d_L, d_NL)", 3.0, 0, 10, 0},
};

static const struct model_elem evis_elems[] = {
	{"extended", "extended Voigt element with end stop, barrier to bumper", 1, 1, "s0_ext", "s1_ext"},
	{"structure", "vehicle structure (two rails), bumper to vehicle", 0, 0, NULL, NULL},
	{"integrated", "integrated damper with end stop, bumper to vehicle", 1, 0, "s0_int", "s1_int"},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

static int evis_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	const double *d = mi->d;
	return eidv_setup(mi, 0, d[D_LAMBDA2], d[D_MU1], d[D_MU2], y, md);
}

const struct model model_evis = {
	.id = "evis",
	.title = "Extended Voigt + integrated damper (3-DOF)",
	.doc = "An extended Voigt absorber carries a bumper ahead of the "
	       "structure; an integrated damper (no spring) works in parallel "
	       "with the structure.",
	.version = "evis-2",
	.n_masses = 3,
	.mass_names = eidv_masses,
	.n_state = EIDV_N_STATE,
	.n_elems = 4,
	.elems = evis_elems,
	.n_params = EIDV_N_PARAMS,
	.params = eidv_params,
	.n_design = D_N,
	.design = evis_design,
	.n_roots = EIDV_N_ROOTS,
	.n_flags = 2,
	.flag_names = eidv_flags,
	.vehicle_mass_params = eidv_mass_params,
	.init = evis_init,
	CHAIN_CALLBACKS,
};
