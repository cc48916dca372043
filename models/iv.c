/*
 * iv - integrated Voigt element, 2-DOF (SPEC 3).
 *
 *   m_v x_v'' = -F_str(x_v) - F_1(x_v, v_v) + F_rest
 *   F_1 = k1 x_v + mu1 (d_L v + d_NL v^3) + F_stop,i(x_v),  k1 = lambda1 k_eqv
 *   m_o x_o'' = -F_rest
 *
 * Structure and Voigt element are separate members between barrier and
 * vehicle, each pushing only.  Deformation = x_v.  Optimisation ranges of
 * the source: mu1 in [0.1, 5.0], lambda1 in [0.1, 0.8].
 */
#include <math.h>
#include "model.h"
#include "chain.h"

enum {
	P_M_V, P_M_O, P_K_O, P_C_O, P_D_OC, P_K_L, P_K_NL, P_K_EQV, P_D_L,
	P_D_NL, P_K_R1, P_K_R2, P_S0_I, P_S1_I, P_N
};

static const struct model_param iv_params[P_N] = {
	PARAM_M_V, PARAM_M_O, PARAM_K_O, PARAM_C_O, PARAM_D_OC, PARAM_K_L,
	PARAM_K_NL, PARAM_K_EQV, PARAM_D_L, PARAM_D_NL, PARAM_K_R1, PARAM_K_R2,
	PARAM_S0_I, PARAM_S1_I,
};

enum { D_LAMBDA1, D_MU1, D_N };

static const struct model_param iv_design[D_N] = {
	{"lambda1", "1", "integrated stiffness factor, k1 = lambda1 k_eqv", 0.1, 0, 2, 0},
	{"mu1", "1", "integrated damping factor, c1 = mu1 (d_L, d_NL)", 1.65, 0, 10, 0},
};

static const struct model_elem iv_elems[] = {
	{"structure", "vehicle structure (two rails), barrier to vehicle", 0, 1, NULL, NULL},
	{"integrated", "integrated Voigt element with end stop, barrier to vehicle", 1, 1, "s0_int", "s1_int"},
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},
};

static const char *const iv_masses[] = {"vehicle", "occupant"};
static const char *const iv_flags[] = {"integrated_stop"};
static const int iv_mass_params[] = {P_M_V, -1};

static int iv_init(struct model_inst *mi, double *y, struct model_mode *md)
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
			{.e = {.k = d[D_LAMBDA1] * p[P_K_EQV],
			       .cl = d[D_MU1] * p[P_D_L],
			       .cnl = d[D_MU1] * p[P_D_NL],
			       .stop = 1, .s0 = p[P_S0_I], .s1 = p[P_S1_I],
			       .kr1 = p[P_K_R1], .kr2 = p[P_K_R2]},
			 .elem = 1, .flag = 0},
		},
	};
	if (p[P_S1_I] <= p[P_S0_I])
		return model_why(mi, "'params.s1_int' must exceed 's0_int'");
	return chain_setup(mi, &c, y, md);
}

const struct model model_iv = {
	.id = "iv",
	.title = "Integrated Voigt element (2-DOF)",
	.doc = "Baseline plus a Voigt absorber (spring lambda1 k_eqv, damper "
	       "mu1 (d_L, d_NL), end stop) in parallel with the structure.",
	.version = "iv-2",
	.n_masses = 2,
	.mass_names = iv_masses,
	.n_state = CHAIN_N_STATE(0, 2),
	.n_elems = 3,
	.elems = iv_elems,
	.n_params = P_N,
	.params = iv_params,
	.n_design = D_N,
	.design = iv_design,
	.n_roots = CHAIN_N_ROOTS(2, 1),
	.n_flags = 1,
	.flag_names = iv_flags,
	.vehicle_mass_params = iv_mass_params,
	.init = iv_init,
	CHAIN_CALLBACKS,
};
