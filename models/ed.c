/*
 * ed - extended damper, 3-DOF (SPEC 3).
 *
 *   barrier -> damper -> bumper m_b -> structure -> vehicle m_v
 *   m_b x_b'' = F_str(x_v - x_b) - F_d(x_b, v_b)
 *   m_v x_v'' = -F_str(x_v - x_b) + F_rest
 *   F_d = alpha d_L v + beta d_2 v|v| + gamma d_NL v^3 + F_stop,e(x_b)
 *   m_o x_o'' = -F_rest
 *
 * The damper touches the barrier and can only push.  Deformation is the
 * structure's crush x_v - x_b (the damper's stroke x_b is not vehicle
 * deformation).
 */
#include <math.h>
#include "model.h"
#include "chain.h"

enum {
	P_M_V, P_M_O, P_M_B, P_K_O, P_C_O, P_D_OC, P_K_L, P_K_NL, P_D_L, P_D_2,
	P_D_NL, P_K_R1, P_K_R2, P_S0_E, P_S1_E, P_N
};

static const struct model_param ed_params[P_N] = {
	PARAM_M_V, PARAM_M_O, PARAM_M_B, PARAM_K_O, PARAM_C_O, PARAM_D_OC,
	PARAM_K_L, PARAM_K_NL, PARAM_D_L, PARAM_D_2, PARAM_D_NL, PARAM_K_R1,
	PARAM_K_R2, PARAM_S0_E, PARAM_S1_E,
};

enum { D_ALPHA, D_BETA, D_GAMMA, D_N };

static const struct model_param ed_design[D_N] = {
	{"alpha", "1", "factor on the linear damping d_L", 1, 0, 25, 0},
	{"beta", "1", "factor on the quadratic damping d_2", 0, 0, 25, 0},
	{"gamma", "1", "factor on the cubic damping d_NL", 1, 0, 25, 0},
};

static const struct model_elem ed_elems[] = {
	{"extended", "extended damper with end stop, barrier to bumper", 1, 1, "s0_ext", "s1_ext"},
	{"structure", "vehicle structure (two rails), bumper to vehicle", 0, 0, NULL, NULL},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

static const char *const ed_masses[] = {"vehicle", "occupant", "bumper"};
static const char *const ed_flags[] = {"extended_stop"};
static const int ed_mass_params[] = {P_M_V, -1};

static int ed_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	const double *p = mi->p, *d = mi->d;
	struct chain c = {
		.three_dof = 1,
		.m_v = p[P_M_V], .m_o = p[P_M_O], .m_b = p[P_M_B],
		.k_o = p[P_K_O], .c_o = p[P_C_O], .slack = p[P_D_OC],
		.restraint_elem = 2,
		.n_front = 1,
		.front = {{.e = {.cl = d[D_ALPHA] * p[P_D_L],
				 .c2 = d[D_BETA] * p[P_D_2],
				 .cnl = d[D_GAMMA] * p[P_D_NL],
				 .stop = 1, .s0 = p[P_S0_E], .s1 = p[P_S1_E],
				 .kr1 = p[P_K_R1], .kr2 = p[P_K_R2]},
			   .elem = 0, .flag = 0}},
		.n_rear = 1,
		.rear = {{.e = {.k = p[P_K_L], .knl = p[P_K_NL]}, .elem = 1,
			  .flag = -1}},
	};
	if (p[P_S1_E] <= p[P_S0_E])
		return model_why(mi, "'params.s1_ext' must exceed 's0_ext'");
	return chain_setup(mi, &c, y, md);
}

const struct model model_ed = {
	.id = "ed",
	.title = "Extended damper (3-DOF)",
	.doc = "A damper with an end stop ahead of the structure carries a "
	       "bumper mass; the structure sits between bumper and vehicle.",
	.version = "ed-2",
	.n_masses = 3,
	.mass_names = ed_masses,
	.n_state = CHAIN_N_STATE(1, 1),
	.n_elems = 3,
	.elems = ed_elems,
	.n_params = P_N,
	.params = ed_params,
	.n_design = D_N,
	.design = ed_design,
	.n_roots = CHAIN_N_ROOTS(1, 1),
	.n_flags = 1,
	.flag_names = ed_flags,
	.vehicle_mass_params = ed_mass_params,
	.init = ed_init,
	CHAIN_CALLBACKS,
};
