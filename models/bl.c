/*
 * bl - baseline vehicle, 2-DOF (SPEC 3).
 *
 *   m_v x_v'' = -F_str(x_v) + F_rest          F_str(d) = k_L d + k_NL d^3
 *   m_o x_o'' = -F_rest
 *
 * The structure touches the barrier and can only push; deformation = x_v.
 * Validated against SPEC Table A (tests/test_validation.c).
 */
#include <math.h>
#include "model.h"
#include "chain.h"

enum { P_M_V, P_M_O, P_K_O, P_C_O, P_D_OC, P_K_L, P_K_NL, P_N };

static const struct model_param bl_params[P_N] = {
	PARAM_M_V, PARAM_M_O, PARAM_K_O, PARAM_C_O, PARAM_D_OC, PARAM_K_L,
	PARAM_K_NL,
};

static const struct model_elem bl_elems[] = {
	{"structure", "vehicle structure (two rails), barrier to vehicle", 0, 1, NULL, NULL},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

static const char *const bl_masses[] = {"vehicle", "occupant"};
static const int bl_mass_params[] = {P_M_V, -1};

static int bl_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	const double *p = mi->p;
	struct chain c = {
		.m_v = p[P_M_V], .m_o = p[P_M_O],
		.k_o = p[P_K_O], .c_o = p[P_C_O], .slack = p[P_D_OC],
		.restraint_elem = 1,
		.n_front = 1,
		.front = {{.e = {.k = p[P_K_L], .knl = p[P_K_NL]}, .elem = 0,
			   .flag = -1}},
	};
	return chain_setup(mi, &c, y, md);
}

const struct model model_bl = {
	.id = "bl",
	.title = "Baseline vehicle (2-DOF)",
	.doc = "Vehicle structure k_L d + k_NL d^3 against a rigid barrier, "
	       "occupant on a restraint with slack.",
	.version = "bl-2",
	.n_masses = 2,
	.mass_names = bl_masses,
	.n_state = CHAIN_N_STATE(0, 1),
	.n_elems = 2,
	.elems = bl_elems,
	.n_params = P_N,
	.params = bl_params,
	.n_design = 0,
	.design = NULL,
	.n_roots = CHAIN_N_ROOTS(1, 0),
	.vehicle_mass_params = bl_mass_params,
	.init = bl_init,
	CHAIN_CALLBACKS,
};
