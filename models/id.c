/*
 * id - integrated damper, 2-DOF (SPEC 3).
 *
 *   m_v x_v'' = -F_str(x_v) - F_d(x_v, v_v) + F_rest
 *   F_d = alpha d_L v + beta d_2 v|v| + gamma d_NL v^3 + F_stop,i(x_v)
 *   m_o x_o'' = -F_rest
 *
 * Structure and damper are separate members in parallel between barrier
 * and vehicle; each can only push (a damper whose force would pull leaves
 * the barrier and keeps its stroke).  Deformation = x_v.  alpha, beta,
 * gamma are the damping-study factors (defaults 1, 0, 1).
 */
#include <math.h>
#include "model.h"
#include "chain.h"

enum {
	P_M_V, P_M_O, P_K_O, P_C_O, P_D_OC, P_K_L, P_K_NL, P_D_L, P_D_2,
	P_D_NL, P_K_R1, P_K_R2, P_S0_I, P_S1_I, P_N
};

static const struct model_param id_params[P_N] = {
	PARAM_M_V, PARAM_M_O, PARAM_K_O, PARAM_C_O, PARAM_D_OC, PARAM_K_L,
	PARAM_K_NL, PARAM_D_L, PARAM_D_2, PARAM_D_NL, PARAM_K_R1, PARAM_K_R2,
	PARAM_S0_I, PARAM_S1_I,
};

enum { D_ALPHA, D_BETA, D_GAMMA, D_N };

static const struct model_param id_design[D_N] = {
	{"alpha", "1", "factor on the linear damping d_L", 1, 0, 25, 0},
	{"beta", "1", "factor on the quadratic damping d_2", 0, 0, 25, 0},
	{"gamma", "1", "factor on the cubic damping d_NL", 1, 0, 25, 0},
};

static const struct model_elem id_elems[] = {
	{"structure", "vehicle structure (two rails), barrier to vehicle", 0, 1, NULL, NULL},
	{"integrated", "integrated damper with end stop, barrier to vehicle", 1, 1, "s0_int", "s1_int"},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

static const char *const id_masses[] = {"vehicle", "occupant"};
static const char *const id_flags[] = {"integrated_stop"};
static const int id_mass_params[] = {P_M_V, -1};

static int id_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	const double *p = mi->p, *d = mi->d;
	struct chain c = {
		.m_v = p[P_M_V], .m_o = p[P_M_O],
		.k_o = p[P_K_O], .c_o = p[P_C_O], .slack = p[P_D_OC],
		.restraint_elem = 2,
		.n_front = 2,
		.front = {
			{.e = {.k = p[P_K_L], .knl = p[P_K_NL]}, .elem = 0,
			 .flag = -1},
			{.e = {.cl = d[D_ALPHA] * p[P_D_L],
			       .c2 = d[D_BETA] * p[P_D_2],
			       .cnl = d[D_GAMMA] * p[P_D_NL],
			       .stop = 1, .s0 = p[P_S0_I], .s1 = p[P_S1_I],
			       .kr1 = p[P_K_R1], .kr2 = p[P_K_R2]},
			 .elem = 1, .flag = 0},
		},
	};
	if (p[P_S1_I] <= p[P_S0_I])
		return model_why(mi, "'params.s1_int' must exceed 's0_int'");
	return chain_setup(mi, &c, y, md);
}

const struct model model_id = {
	.id = "id",
	.title = "Integrated damper (2-DOF)",
	.doc = "Baseline plus a linear/quadratic/cubic damper with an elastic "
	       "end stop in parallel with the structure.",
	.version = "id-2",
	.n_masses = 2,
	.mass_names = id_masses,
	.n_state = CHAIN_N_STATE(0, 2),
	.n_elems = 3,
	.elems = id_elems,
	.n_params = P_N,
	.params = id_params,
	.n_design = D_N,
	.design = id_design,
	.n_roots = CHAIN_N_ROOTS(2, 1),
	.n_flags = 1,
	.flag_names = id_flags,
	.vehicle_mass_params = id_mass_params,
	.init = id_init,
	CHAIN_CALLBACKS,
};
