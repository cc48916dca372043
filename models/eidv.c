/*
 * eidv - extended + integrated dual Voigt absorbers, 3-DOF (SPEC 3).
 *
 *   barrier -> extended Voigt (k2, c2, extended stop) -> bumper m_b
 *           -> [structure || integrated Voigt (k1, c1, integrated stop)]
 *           -> vehicle m_v
 *   m_b x_b'' = F_str(d) + F_1(d, d') - F_2(x_b, v_b),   d = x_v - x_b
 *   m_v x_v'' = -F_str(d) - F_1(d, d') + F_rest
 *   F_i = k_i s + c_L,i s' + c_NL,i s'^3 + F_stop,i(s)
 *   k1 = lambda1 k_eqv, k2 = lambda2 k_eqv, c_i = mu_i (d_L, d_NL)
 *
 * Only the extended element touches the barrier (pushes only).
 * Deformation = x_v - x_b.  Optimisation ranges of the source: config 1
 * lambda1, lambda2 in [0.1, 0.3], mu1 in [0.1, 2.0], mu2 in [0.1, 5.0];
 * config 2 mu1 in [0.1, 5.0], mu2 in [0.1, 1.5].
 */
#include <math.h>
#include "model.h"
#include "chain.h"
#include "eidv.h"

enum {
	P_M_V, P_M_O, P_M_B, P_K_O, P_C_O, P_D_OC, P_K_L, P_K_NL, P_K_EQV,
	P_D_L, P_D_NL, P_K_R1, P_K_R2, P_S0_I, P_S1_I, P_S0_E, P_S1_E, P_N
};

_Static_assert(P_N == EIDV_N_PARAMS, "eidv.h knows the table size");
_Static_assert(CHAIN_N_STATE(1, 1) == EIDV_N_STATE, "eidv.h knows the state size");

const struct model_param eidv_params[P_N] = {
	PARAM_M_V, PARAM_M_O, PARAM_M_B, PARAM_K_O, PARAM_C_O, PARAM_D_OC,
	PARAM_K_L, PARAM_K_NL, PARAM_K_EQV, PARAM_D_L, PARAM_D_NL, PARAM_K_R1,
	PARAM_K_R2, PARAM_S0_I, PARAM_S1_I, PARAM_S0_E, PARAM_S1_E,
};

enum { D_LAMBDA1, D_LAMBDA2, D_MU1, D_MU2, D_N };

static const struct model_param eidv_design[D_N] = {
	{"lambda1", "1", "integrated stiffness factor, k1 = lambda1 k_eqv", 0.3, 0, 2, 0},
	{"lambda2", "1", "extended stiffness factor, k2 = lambda2 k_eqv", 0.1, 0, 2, 0},
	{"mu1", "1", "integrated damping factor, c1 = mu1 (d_L, d_NL)", 2.0, 0, 10, 0},
	{"mu2", "1", "extended damping factor, c2 = mu2 (d_L, d_NL)", 3.0, 0, 10, 0},
};

static const struct model_elem eidv_elems[] = {
	{"extended", "extended Voigt element with end stop, barrier to bumper", 1, 1, "s0_ext", "s1_ext"},
	{"structure", "vehicle structure (two rails), bumper to vehicle", 0, 0, NULL, NULL},
	{"integrated", "integrated Voigt element with end stop, bumper to vehicle", 1, 0, "s0_int", "s1_int"},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

const char *const eidv_masses[] = {"vehicle", "occupant", "bumper"};
const char *const eidv_flags[] = {"extended_stop", "integrated_stop"};
const int eidv_mass_params[] = {P_M_V, -1};

int eidv_setup(struct model_inst *mi, double lambda1, double lambda2,
	       double mu1, double mu2, double *y, struct model_mode *md)
{
	const double *p = mi->p;
	struct chain c = {
		.three_dof = 1,
		.m_v = p[P_M_V], .m_o = p[P_M_O], .m_b = p[P_M_B],
		.k_o = p[P_K_O], .c_o = p[P_C_O], .slack = p[P_D_OC],
		.restraint_elem = 3,
		.n_front = 1,
		.front = {{.e = {.k = lambda2 * p[P_K_EQV],
				 .cl = mu2 * p[P_D_L],
				 .cnl = mu2 * p[P_D_NL],
				 .stop = 1, .s0 = p[P_S0_E], .s1 = p[P_S1_E],
				 .kr1 = p[P_K_R1], .kr2 = p[P_K_R2]},
			   .elem = 0, .flag = 0}},
		.n_rear = 2,
		.rear = {
			{.e = {.k = p[P_K_L], .knl = p[P_K_NL]}, .elem = 1,
			 .flag = -1},
			{.e = {.k = lambda1 * p[P_K_EQV],
			       .cl = mu1 * p[P_D_L],
			       .cnl = mu1 * p[P_D_NL],
			       .stop = 1, .s0 = p[P_S0_I], .s1 = p[P_S1_I],
			       .kr1 = p[P_K_R1], .kr2 = p[P_K_R2]},
			 .elem = 2, .flag = 1},
		},
	};
	if (p[P_S1_I] <= p[P_S0_I])
		return model_why(mi, "'params.s1_int' must exceed 's0_int'");
	if (p[P_S1_E] <= p[P_S0_E])
		return model_why(mi, "'params.s1_ext' must exceed 's0_ext'");
	return chain_setup(mi, &c, y, md);
}

static int eidv_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	const double *d = mi->d;
	return eidv_setup(mi, d[D_LAMBDA1], d[D_LAMBDA2], d[D_MU1], d[D_MU2], y, md);
}

const struct model model_eidv = {
	.id = "eidv",
	.title = "Extended + integrated dual Voigt (3-DOF)",
	.doc = "An extended Voigt absorber carries a bumper ahead of the "
	       "structure; an integrated Voigt absorber works in parallel with "
	       "the structure.",
	.version = "eidv-2",
	.n_masses = 3,
	.mass_names = eidv_masses,
	.n_state = EIDV_N_STATE,
	.n_elems = 4,
	.elems = eidv_elems,
	.n_params = EIDV_N_PARAMS,
	.params = eidv_params,
	.n_design = D_N,
	.design = eidv_design,
	.n_roots = EIDV_N_ROOTS,
	.n_flags = 2,
	.flag_names = eidv_flags,
	.vehicle_mass_params = eidv_mass_params,
	.init = eidv_init,
	CHAIN_CALLBACKS,
};
