/*
 * kamal - Kamal's elasto-plastic three-mass frontal vehicle (SPEC 7,
 * issue 6), and the same vehicle with add-on absorbers (kamal_iv,
 * kamal_eidv).
 *
 * Masses: body m1, engine m2, cross-member/suspension m3 (state order:
 * body, occupant, engine, cross-member[, bumper]).  Members and their
 * deflections (c_j = clearance):
 *   F1 torque box     m1-m3       d1 = x1 - x3
 *   F2 front frame    barrier-m3  d2 = x3            (x3 - xb with a bumper)
 *   F3 driveline      m1-m2       d3 = x1 - x2
 *   F4 sheet metal    barrier-m1  d4 = x1 - c4       (x1 - xb - c4)
 *   F5 firewall       m1-m2       d5 = x1 - x2 - c5
 *   F6 radiator       barrier-m2  d6 = x2 - c6       (x2 - xb - c6)
 *   F7 engine mount   m2-m3       d7 = x2 - x3
 *   F8 transm. mount  m2-m1       d8 = x2 - x1
 * Equations of motion:
 *   m1 x1'' = -F1 - F3 - F4 - F5 + F8 + F_rest + F_seat (- F_int)
 *   m2 x2'' = -F6 - F7 - F8 + F3 + F5
 *   m3 x3'' = -F2 + F1 + F7
 *   m_o x_o'' = -F_rest - F_seat
 * kamal_iv adds F_int = integrated Voigt element barrier-m1 on x1 (pushes
 * only).  kamal_eidv adds a bumper m_b: F2, F4, F6 bear on it,
 *   m_b x_b'' = F2 + F4 + F6 + F_int - F_ext,
 * F_ext the extended Voigt element barrier-bumper on x_b (pushes only),
 * F_int the integrated Voigt element bumper-body on x1 - x_b.  Add-on
 * elements and stops as SPEC 1-3 with the design factors of iv / eidv.
 *
 * Member law (one implementation, `law_*`): a one-sided crush law on a
 * deflection d with rate d'.  Static envelope f(d): piecewise linear from
 * (0, 0) through n points, constant past the last, scaled by the member's
 * factor.  Three modes, constant between switches:
 *   LOAD     F = f(d) (1 + K d'), d' >= 0       root d' (falls: unload)
 *   ELASTIC  F = F_max - S (d_max - d)          roots d - d_max (rises:
 *            on the line from the max-crush     reload onto the envelope),
 *            point down to the set d_p          d - d_p (falls: free)
 *   FREE     F = 0 (before contact, or past     root d - d_p (rises)
 *            the set: no tension)
 * with F_max = f(d_max), d_p = d_max - F_max / S; LOAD also restarts at
 * each breakpoint (the next one is a root) so no step straddles a kink.
 * The engine and transmission mounts carry a second law on u = -d for
 * the rearward curve, so their force is F_fwd(d) - F_rear(-d), the factor
 * (1 + K u') = (1 - K d').  K is given in % per km/h of crush rate.
 * Energy: the elastic energy recoverable on the unloading line, F_line^2 /
 * (2 S) with F_line = f(d) while loading, is `stored`; the rest of the
 * work is plastic and rate work, `pdiss` = F d' - d(stored)/dt.  This is
 * >= 0 because every segment of an envelope is at most as steep as S (init
 * rejects steeper curves).
 *
 * Occupant: restraint of SPEC 3 (slack, then k_o, c_o), optional seat
 * (param seat = 1) between occupant and body: k_s1 |r| up to s_knee, then
 * k_s2 beyond, plus c_s1 r' + c_s3 r'^3, r = x_o - x1.
 *
 * Scaling (SPEC 7) by the parameter table's exponents: deflections and
 * clearances B, forces B^2, slopes B, masses B^3, K B^0 (a crush rate is
 * a speed).  The add-on values of SPEC 2 hold at 1500 kg; their table
 * defaults are those values taken to the model's own 1945 kg, so scaling
 * to 1500 kg gives them exactly.
 *
 * A user's vehicle (mi->data non-NULL): a double array of the model's
 * n_params holding full-size values, then the members' lateral shares
 * (kamal_vehicle.h); the vehicle rows (masses, K, members) come from it
 * instead of the table, scaled by B = (m / M_vehicle)^(1/3) with m the
 * requested vehicle mass.
 *
 * Offset (SPEC 12, overlap w < 1, a 1-D reading with no yaw): member j
 * engages 1 - s_j (1 - w) of its curve forces and unloading slope, s_j
 * its lateral share (1 for the table's vehicle); the add-on absorbers
 * engage w.
 */
#include <math.h>
#include "model.h"
#include "kamal_vehicle.h"

enum { NPT = 6, NMEM = 8, NLAW = 10, LAW_ROWS = 1 + 2 * NPT };

enum {
	P_M1, P_M2, P_M3, P_DLF,
	P_MEMB,                              /* 8 x (clearance, S, scale) */
	P_LAWB = P_MEMB + 3 * NMEM,          /* 10 x (n, d1..d6, f1..f6) */
	P_VEH_END = P_LAWB + LAW_ROWS * NLAW,
	P_M_O = P_VEH_END, P_K_O, P_C_O, P_D_OC,
	P_SEAT, P_KS1, P_KS2, P_SKNEE, P_CS1, P_CS3,
	P_BASE_N,
	P_K_EQV = P_BASE_N, P_D_L, P_D_NL, P_K_R1, P_K_R2, P_S0_I, P_S1_I,
	P_IV_N,
	P_M_B = P_IV_N, P_S0_E, P_S1_E,
	P_EIDV_N
};

#define MEMBER(nm, clear, S, scale)                                           \
	{nm "_clearance_m", "m", "clearance before the member bears", clear,   \
	 0, 2, 1},                                                             \
	{nm "_S", "N/m", "unloading/reloading slope", S, 1e3, 1e10, 1},        \
	{nm "_scale", "1", "force factor on the curve (calibration knob)",     \
	 scale, 0, 10, 0}
#define PT_D(nm, k, v)                                                        \
	{nm "_d" #k, "m", "deflection of curve point " #k " (after the "       \
	 "clearance)", v, 0, 3, 1}
#define PT_F(nm, k, v)                                                        \
	{nm "_f" #k, "N", "static force of curve point " #k, v, 0, 1e7, 2}
#define LAW(nm, n, d1, d2, d3, d4, d5, d6, f1, f2, f3, f4, f5, f6)            \
	{nm "_n", "1", "number of curve points after (0, 0)", n, 1, NPT, 0},   \
	PT_D(nm, 1, d1), PT_D(nm, 2, d2), PT_D(nm, 3, d3), PT_D(nm, 4, d4),    \
	PT_D(nm, 5, d5), PT_D(nm, 6, d6),                                      \
	PT_F(nm, 1, f1), PT_F(nm, 2, f2), PT_F(nm, 3, f3), PT_F(nm, 4, f4),    \
	PT_F(nm, 5, f5), PT_F(nm, 6, f6)

/* (1945 / 1500)^(1/3): the add-on values of SPEC 2 taken from 1500 kg to
 * the model's own mass, so scaling back to 1500 kg restores them. */
#define R1 1.0904592702161808
#define R2 (R1 * R1)
#define R3 (R1 * R1 * R1)

/* The default vehicle: models/data/kamal.json (a calibration, see there
 * and docs/kamal.md); tests/test_kamal.c checks the two agree. */
#define KAMAL_VEHICLE_ROWS	\
	{"m1", "kg", "body mass", 1451, 100, 10000, 3},	\
	{"m2", "kg", "engine mass", 340, 10, 3000, 3},	\
	{"m3", "kg", "cross-member/suspension mass", 154, 5, 2000, 3},	\
	{"dlf_pct_per_kmh", "%/(km/h)", "dynamic load factor K: loading "	\
	 "force x (1 + K x crush rate)", 0.621, 0, 5, 0},	\
	MEMBER("F1", 0, 59437913.40119827, 1),	\
	MEMBER("F2", 0, 15477135.960313799, 1),	\
	MEMBER("F3", 0, 8715000, 1),	\
	MEMBER("F4", 0.0762, 60000000, 1),	\
	MEMBER("F5", 0.1016, 8715000, 1),	\
	MEMBER("F6", 0.2032, 8715000, 1),	\
	MEMBER("F7", 0, 2502000, 1),	\
	MEMBER("F8", 0, 2502000, 1),	\
	LAW("F1", 3, 0.011470675132258638, 0.3484640766006355, 0.386, 0, 0, 0,	\
	    207684.7586371128, 20000, 606128.7942959109, 0, 0, 0),	\
	LAW("F2", 5, 0.08003574501401794, 0.30213039130235797, 0.3467135119747755, 0.5048276409678971, 0.73, 0,	\
	    145568.05302639864, 183727.85019348032, 276689.36607570935, 103748.43363016483, 463323.3703785091, 0),	\
	LAW("F3", 2, 0.02, 0.3, 0, 0, 0, 0,	\
	    47551.96754709571, 7107.487732825313, 0, 0, 0, 0),	\
	LAW("F4", 4, 0.1392240794876365, 0.22681139367010114, 0.5050556890285305, 0.6, 0, 0,	\
	    43105.141771029674, 215791.86133934796, 50463.405625905136, 102016.25004336181, 0, 0),	\
	LAW("F5", 2, 0.016, 0.05, 0, 0, 0, 0,	\
	    105310.12056483341, 286360.3083594841, 0, 0, 0, 0),	\
	LAW("F6", 3, 0.1, 0.3928592259915983, 0.438, 0, 0, 0,	\
	    16866.05642419615, 19077.99026491781, 297689.23566517234, 0, 0, 0),	\
	LAW("F7", 2, 0.01, 0.1, 0, 0, 0, 0,	\
	    20149.348178424985, 31984.397186448638, 0, 0, 0, 0),	\
	LAW("F8", 2, 0.01, 0.1, 0, 0, 0, 0,	\
	    23836.48674076098, 52277.819297941365, 0, 0, 0, 0),	\
	LAW("F7r", 2, 0.01, 0.1, 0, 0, 0, 0,	\
	    21166.76063760511, 4014.07471680631, 0, 0, 0, 0),	\
	LAW("F8r", 2, 0.02, 0.2, 0, 0, 0, 0,	\
	    47248.093673158095, 118230.29942352578, 0, 0, 0, 0)

#define KAMAL_OCCUPANT_ROWS                                                   \
	PARAM_M_O, PARAM_K_O, PARAM_C_O, PARAM_D_OC,                           \
	{"seat", "1", "1: occupant on the seat cushion (body-occupant)", 0, 0, \
	 1, 0},                                                                \
	{"k_s1", "N/m", "seat stiffness up to s_knee", 30.12e3, 0, 1e8, 0},    \
	{"k_s2", "N/m", "seat stiffness past s_knee", 79.9e3, 0, 1e8, 0},      \
	{"s_knee", "m", "seat stiffness change", 0.01, 0, 1, 0},               \
	{"c_s1", "N*s/m", "seat linear damping", 92.06, 0, 1e6, 0},            \
	{"c_s3", "N*s^3/m^3", "seat cubic damping", 243.96, 0, 1e7, 0}

#define KAMAL_INT_ROWS                                                        \
	{"k_eqv", "N/m", "nominal add-on stiffness (441.2 kN/m at 1500 kg)",   \
	 441.2e3 * R1, 0, 1e8, 1},                                             \
	{"d_L", "N*s/m", "nominal add-on linear damping (16000 at 1500 kg)",   \
	 16000 * R2, 0, 1e7, 2},                                               \
	{"d_NL", "N*s^3/m^3", "nominal add-on cubic damping (40 at 1500 kg)",  \
	 40 * R2, 0, 1e7, 2},                                                  \
	{"k_r1", "N/m", "end stop first stage (1500 kN/m at 1500 kg)",         \
	 1500e3 * R1, 0, 1e10, 1},                                             \
	{"k_r2", "N/m", "end stop second stage (15 MN/m at 1500 kg)",          \
	 15e6 * R1, 0, 1e11, 1},                                               \
	{"s0_int", "m", "integrated stop free travel (0.65 m at 1500 kg)",     \
	 0.65 * R1, 0, 5, 1},                                                  \
	{"s1_int", "m", "integrated stop second stage (0.70 m at 1500 kg)",    \
	 0.70 * R1, 0, 5, 1}

#define KAMAL_EXT_ROWS                                                        \
	{"m_b", "kg", "bumper mass (50 kg at 1500 kg)", 50 * R3, 1, 1000, 3},  \
	{"s0_ext", "m", "extended stop free travel (0.35 m at 1500 kg)",       \
	 0.35 * R1, 0, 5, 1},                                                  \
	{"s1_ext", "m", "extended stop second stage (0.40 m at 1500 kg)",      \
	 0.40 * R1, 0, 5, 1}

/* What a vehicle file holds, row by row (kamal_vehicle.h): the one
 * member table, over the rows above. */
static const char *const kamal_free_keys[] = {"about", "calibration", NULL};

#define KV_LAW(l) (P_LAWB + LAW_ROWS * (l))
#define KV_MEMBER(j, id_, name_, a, b)                                        \
	{id_, name_, {a, b}, P_MEMB + 3 * (j), {"load_curve", KV_LAW(j)},     \
	 {NULL, -1}}
#define KV_MOUNT(j, id_, name_, a, b, rear)                                   \
	{id_, name_, {a, b}, P_MEMB + 3 * (j), {"load_curve", KV_LAW(j)},     \
	 {"rearward_curve", KV_LAW(rear)}}

const struct kamal_vehicle_format kamal_vehicle_format = {
	.name = "kamal_vehicle",
	.n_rows = P_VEH_END,
	.masses_key = "masses_kg",
	.masses = {{"body", NULL, P_M1, 1}, {"engine", NULL, P_M2, 1},
		   {"cross_member", NULL, P_M3, 1}},
	.dlf = {"dynamic_load_factor_pct_per_kmh", NULL, P_DLF, 0},
	.members_key = "members",
	/* the old spellings (_N) are still read: shipped and users' files
	 * use them */
	.member_fields = {{"clearance_m", NULL, 0, 1},
			  {"unloading_slope_n_per_m", "unloading_slope_N_per_m", 1, 1},
			  {"scale", NULL, 2, 0}},
	.member_name_key = "name",
	.member_between_key = "between",
	.member_lateral_key = "lateral_share",
	.curve_deflection = {"deflection_m", NULL, 0, 1},
	.curve_force = {"force_n", "force_N", 0, 1},
	.members = {
		KV_MEMBER(0, "F1", "torque box", "body", "cross_member"),
		KV_MEMBER(1, "F2", "front frame", "barrier", "cross_member"),
		KV_MEMBER(2, "F3", "driveline", "body", "engine"),
		KV_MEMBER(3, "F4", "sheet metal", "barrier", "body"),
		KV_MEMBER(4, "F5", "firewall", "body", "engine"),
		KV_MEMBER(5, "F6", "radiator", "barrier", "engine"),
		KV_MOUNT(6, "F7", "engine mount", "engine", "cross_member", 8),
		KV_MOUNT(7, "F8", "transmission mount", "engine", "body", 9),
	},
	.free_keys = kamal_free_keys,
	.scale_field = 2,
};

static const struct model_param kamal_params[P_BASE_N] = {
	KAMAL_VEHICLE_ROWS, KAMAL_OCCUPANT_ROWS,
};
static const struct model_param kamal_iv_params[P_IV_N] = {
	KAMAL_VEHICLE_ROWS, KAMAL_OCCUPANT_ROWS, KAMAL_INT_ROWS,
};
static const struct model_param kamal_eidv_params[P_EIDV_N] = {
	KAMAL_VEHICLE_ROWS, KAMAL_OCCUPANT_ROWS, KAMAL_INT_ROWS, KAMAL_EXT_ROWS,
};

enum { D_IV_LAMBDA1, D_IV_MU1, D_IV_N };
static const struct model_param kamal_iv_design[D_IV_N] = {
	{"lambda1", "1", "integrated stiffness factor, k1 = lambda1 k_eqv", 0.1, 0, 2, 0},
	{"mu1", "1", "integrated damping factor, c1 = mu1 (d_L, d_NL)", 1.65, 0, 10, 0},
};

enum { D_LAMBDA1, D_LAMBDA2, D_MU1, D_MU2, D_EIDV_N };
static const struct model_param kamal_eidv_design[D_EIDV_N] = {
	{"lambda1", "1", "integrated stiffness factor, k1 = lambda1 k_eqv", 0.3, 0, 2, 0},
	{"lambda2", "1", "extended stiffness factor, k2 = lambda2 k_eqv", 0.1, 0, 2, 0},
	{"mu1", "1", "integrated damping factor, c1 = mu1 (d_L, d_NL)", 2.0, 0, 10, 0},
	{"mu2", "1", "extended damping factor, c2 = mu2 (d_L, d_NL)", 3.33, 0, 10, 0},
};

/* Elements: the eight members, restraint, seat, then the add-ons. */
enum { E_REST = NMEM, E_SEAT, E_ADD1, E_ADD2 };

#define KAMAL_ELEMS                                                           \
	{"F1", "torque box, body to cross-member", 0, 0, NULL, NULL},                         \
	{"F2", "front frame, barrier (bumper) to cross-member", 0, 0, NULL, NULL},            \
	{"F3", "driveline, body to engine", 0, 0, NULL, NULL},                                \
	{"F4", "sheet metal, barrier (bumper) to body", 0, 0, NULL, NULL},                    \
	{"F5", "firewall, body to engine", 0, 0, NULL, NULL},                                 \
	{"F6", "radiator, barrier (bumper) to engine", 0, 0, NULL, NULL},                     \
	{"F7", "engine mount, engine to cross-member", 0, 0, NULL, NULL},                     \
	{"F8", "transmission mount, engine to body", 0, 0, NULL, NULL},                       \
	{"restraint", "occupant restraint (belt) with slack", 0, 0, NULL, NULL},              \
	{"seat", "seat cushion, occupant to body (param seat = 1)", 0, 0, NULL, NULL}

static const struct model_elem kamal_elems[] = {KAMAL_ELEMS};
static const struct model_elem kamal_iv_elems[] = {
	KAMAL_ELEMS,
	{"integrated", "integrated Voigt element with end stop, barrier to body", 1, 1, "s0_int", "s1_int"},
};
static const struct model_elem kamal_eidv_elems[] = {
	KAMAL_ELEMS,
	{"extended", "extended Voigt element with end stop, barrier to bumper", 1, 1, "s0_ext", "s1_ext"},
	{"integrated", "integrated Voigt element with end stop, bumper to body", 1, 0, "s0_int", "s1_int"},
};

static const char *const kamal_masses[] = {"body", "occupant", "engine",
					   "cross_member", "bumper"};
/* the vehicle: body, engine, cross-member (not the occupant, not the
 * add-on bumper) -- the add-on energy ratio's denominator */
static const int kamal_vehicle_masses[] = {0, 2, 3, -1};
static const char *const kamal_iv_flags[] = {"integrated_stop"};
static const char *const kamal_eidv_flags[] = {"extended_stop",
					       "integrated_stop"};
static const int kamal_mass_params[] = {P_M1, P_M2, P_M3, -1};

/* ---- the member law ---- */

enum { LAW_FREE, LAW_LOAD, LAW_ELASTIC };

struct law {
	int n;
	double d[NPT + 1], f[NPT + 1]; /* point 0 is the origin; forces scaled */
	double S;
};

/* Mode layout: s[law] mode, s[NLAW + law] envelope segment (LOAD);
 * h[3 law] d_max, h[3 law + 1] F_max, h[3 law + 2] set d_p. */
enum { S_REST = 2 * NLAW, S_SEAT, S_CONTACT, S_CONTACT2 };

struct kamal {
	int variant;            /* 0 kamal, 1 kamal_iv, 2 kamal_eidv */
	double m1, m2, m3, m_o, m_b, K;
	double clear[NMEM];
	struct law law[NLAW];
	double k_o, c_o, slack;
	int seat;
	double ks1, ks2, sknee, cs1, cs3;
	struct elem_voigt ext, in;
	int n_state;
};

struct law_eval {
	double f, stored, pdiss, pvisc;
};

/* The envelope on segment seg (linear, extended past its ends so the
 * force is smooth between switches), its slope in *slope. */
static double law_env(const struct law *lw, int seg, double d, double *slope)
{
	if (seg >= lw->n) {
		*slope = 0;
		return lw->f[lw->n];
	}
	double k = (lw->f[seg + 1] - lw->f[seg]) / (lw->d[seg + 1] - lw->d[seg]);
	*slope = k;
	return lw->f[seg] + k * (d - lw->d[seg]);
}

static int law_segment(const struct law *lw, double d)
{
	int seg = 0;
	while (seg < lw->n && d >= lw->d[seg + 1])
		seg++;
	return seg;
}

static void law_eval(const struct law *lw, double K, int mode, int seg,
		     const double *h, double d, double dd, struct law_eval *r)
{
	r->f = r->stored = r->pdiss = r->pvisc = 0;
	if (mode == LAW_LOAD) {
		double k, fs = law_env(lw, seg, d, &k);
		if (d <= 0 || fs <= 0)
			return; /* a member that has not yet taken a set */
		double fdyn = fs * (1 + K * dd);
		if (fdyn < 0)
			fdyn = 0;
		r->f = fdyn;
		r->stored = fs * fs / (2 * lw->S);
		r->pdiss = fdyn * dd - fs * k * dd / lw->S;
		r->pvisc = fs * K * dd * dd;
	} else if (mode == LAW_ELASTIC) {
		double f = h[1] - lw->S * (h[0] - d);
		if (f < 0)
			f = 0;
		r->f = f;
		r->stored = f * f / (2 * lw->S);
	}
}

static void law_roots(const struct law *lw, int mode, int seg, const double *h,
		      double d, double dd, double *g)
{
	switch (mode) {
	case LAW_LOAD:
		g[0] = dd;
		g[1] = seg < lw->n ? d - lw->d[seg + 1] : 1;
		break;
	case LAW_ELASTIC:
		g[0] = d - h[0];
		g[1] = d - h[2];
		break;
	default:
		g[0] = d - h[2];
		g[1] = 1;
	}
}

static void law_enter_load(const struct law *lw, int *mode, int *seg, double d)
{
	*mode = LAW_LOAD;
	*seg = law_segment(lw, d);
}

/* A switch of one law at deflection d, rate dd.  A switching function
 * that starts at 0 (d - d_max on entering ELASTIC, d - d_p on entering
 * FREE) takes its first sign after the restart from rounding when the
 * member's rate is ~0 there, so a reload or a new contact needs the
 * rate to agree (dd > 0): otherwise one of two twins falling at the
 * same instant could go back onto the envelope while unloading and stay
 * there (its unload root dd already past 0), the other not. */
static void law_on_root(const struct law *lw, int *mode, int *seg, double *h,
			double d, double dd, const int *found)
{
	switch (*mode) {
	case LAW_LOAD:
		if (found[0] < 0 && d > 0) {
			double k, fs = law_env(lw, *seg, d, &k);
			h[0] = d;
			h[1] = fs > 0 ? fs : 0;
			h[2] = d - h[1] / lw->S;
			*mode = LAW_ELASTIC;
		} else if (found[1] > 0) {
			*seg += 1;
		}
		break;
	case LAW_ELASTIC:
		if (found[0] > 0 && dd > 0)
			law_enter_load(lw, mode, seg, h[0]);
		else if (found[1] < 0)
			*mode = LAW_FREE;
		break;
	default:
		/* back in contact at the set: onto the unloading line, or
		 * straight onto the envelope when the root was located at or
		 * past the max-crush point already (a member whose set is
		 * below the root's rounding - it unloaded at a deflection of
		 * ~0 - would otherwise stay on the line S: its reload root
		 * d - d_max is never crossed) */
		if (found[0] > 0 && dd > 0) {
			if (h[2] >= h[0] || d >= h[0])
				law_enter_load(lw, mode, seg, d);
			else
				*mode = LAW_ELASTIC;
		}
	}
}

/* ---- the vehicle ---- */

static const struct kamal *kamal_of(const struct model_inst *mi)
{
	return (const struct kamal *)(const void *)mi->priv;
}

/* State indices. */
enum { X1 = 0, V1, XO, VO, X2, V2, X3, V3, XB, VB };

static int sfree_index(const struct kamal *k)
{
	return k->variant == 2 ? 10 : 8;
}

/* Deflection and rate of every law (after the clearance). */
static void kamal_defl(const struct kamal *k, const double *y, double *d,
		       double *dd)
{
	double xb = k->variant == 2 ? y[XB] : 0, vb = k->variant == 2 ? y[VB] : 0;

	d[0] = y[X1] - y[X3];            dd[0] = y[V1] - y[V3];
	d[1] = y[X3] - xb;               dd[1] = y[V3] - vb;
	d[2] = y[X1] - y[X2];            dd[2] = y[V1] - y[V2];
	d[3] = y[X1] - xb;               dd[3] = y[V1] - vb;
	d[4] = y[X1] - y[X2];            dd[4] = y[V1] - y[V2];
	d[5] = y[X2] - xb;               dd[5] = y[V2] - vb;
	d[6] = y[X2] - y[X3];            dd[6] = y[V2] - y[V3];
	d[7] = y[X2] - y[X1];            dd[7] = y[V2] - y[V1];
	for (int j = 0; j < NMEM; j++)
		d[j] -= k->clear[j];
	d[8] = -d[6];                    dd[8] = -dd[6];
	d[9] = -d[7];                    dd[9] = -dd[7];
}

struct kamal_state {
	double d[NLAW], dd[NLAW];
	struct law_eval le[NLAW];
	double fm[NMEM];                 /* member force, compression > 0 */
	double f_rest, w_rest, rel, relv;
	double f_seat, w_seat, p_seat;
	struct elem_eval ext, in;
	double acc[5];
};

static double seat_force(const struct kamal *k, double r, double rv, double *w,
			 double *p)
{
	double a = fabs(r), fs, ws;

	if (a <= k->sknee) {
		fs = k->ks1 * a;
		ws = 0.5 * k->ks1 * a * a;
	} else {
		double e = a - k->sknee;
		fs = k->ks1 * k->sknee + k->ks2 * e;
		ws = 0.5 * k->ks1 * k->sknee * k->sknee + k->ks1 * k->sknee * e +
		     0.5 * k->ks2 * e * e;
	}
	double fv = k->cs1 * rv + k->cs3 * rv * rv * rv;
	*w = ws;
	*p = fv * rv;
	return (r < 0 ? -fs : fs) + fv;
}

static void kamal_eval(const struct kamal *k, const struct model_mode *md,
		       const double *y, struct kamal_state *st)
{
	kamal_defl(k, y, st->d, st->dd);
	for (int l = 0; l < NLAW; l++)
		law_eval(&k->law[l], k->K, md->s[l], md->s[NLAW + l],
			 &md->h[3 * l], st->d[l], st->dd[l], &st->le[l]);
	for (int j = 0; j < NMEM; j++)
		st->fm[j] = st->le[j].f;
	st->fm[6] -= st->le[8].f;
	st->fm[7] -= st->le[9].f;

	st->rel = y[XO] - y[X1];
	st->relv = y[VO] - y[V1];
	st->f_rest = elem_restraint_force(md->s[S_REST], st->rel, st->relv,
					  k->k_o, k->c_o, k->slack, &st->w_rest);
	st->f_seat = st->w_seat = st->p_seat = 0;
	if (k->seat)
		st->f_seat = seat_force(k, st->rel, st->relv, &st->w_seat,
					&st->p_seat);

	const double *fm = st->fm;
	double f_int = 0, f_ext = 0;
	if (k->variant == 1) {
		elem_barrier_eval(&k->in, md->s[S_CONTACT], y[X1], y[V1],
				  y[sfree_index(k)], &st->in);
		f_int = st->in.f;
	} else if (k->variant == 2) {
		elem_barrier_eval(&k->ext, md->s[S_CONTACT], y[XB], y[VB],
				  y[sfree_index(k)], &st->ext);
		elem_voigt_eval(&k->in, y[X1] - y[XB], y[V1] - y[VB], &st->in);
		f_ext = st->ext.f;
		f_int = st->in.f;
	}
	st->acc[0] = (-fm[0] - fm[2] - fm[3] - fm[4] + fm[7] + st->f_rest +
		      st->f_seat - f_int) / k->m1;
	st->acc[1] = (-st->f_rest - st->f_seat) / k->m_o;
	st->acc[2] = (-fm[5] - fm[6] - fm[7] + fm[2] + fm[4]) / k->m2;
	st->acc[3] = (-fm[1] + fm[0] + fm[6]) / k->m3;
	st->acc[4] = k->variant == 2 ?
		(fm[1] + fm[3] + fm[5] + f_int - f_ext) / k->m_b : 0;
}

/* Reject with "member NAME: MSG" (no stdio in a model file). */
static int why_member(struct model_inst *mi, const char *name, const char *msg)
{
	static const char pre[] = "member ";
	size_t n = 0, cap = sizeof(mi->why) - 1;

	for (const char *c = pre; *c && n < cap; c++)
		mi->why[n++] = *c;
	for (const char *c = name; *c && n < cap; c++)
		mi->why[n++] = *c;
	for (const char *c = ": "; *c && n < cap; c++)
		mi->why[n++] = *c;
	for (const char *c = msg; *c && n < cap; c++)
		mi->why[n++] = *c;
	mi->why[n] = 0;
	return -1;
}

/* Build one law from the values v[] of its 13 rows; 0 ok, -1 with why. */
static int law_setup(struct model_inst *mi, struct law *lw, const double *v,
		     double S, double scale, const char *name)
{
	int n = (int)v[0];

	if (v[0] != n || n < 1 || n > NPT)
		return why_member(mi, name, "curve point count (_n) must be "
				  "an integer in [1, 6]");
	lw->n = n;
	lw->S = S;
	lw->d[0] = lw->f[0] = 0;
	for (int i = 1; i <= n; i++) {
		lw->d[i] = v[i];
		lw->f[i] = scale * v[NPT + i];
		if (!(lw->d[i] > lw->d[i - 1]))
			return why_member(mi, name, "curve deflections (_d1.._dn) "
					  "must increase from 0");
		double slope = (lw->f[i] - lw->f[i - 1]) / (lw->d[i] - lw->d[i - 1]);
		if (slope > S * (1 + 1e-12))
			return why_member(mi, name, "a curve segment is steeper "
					  "than the unloading slope S (_f, _d, "
					  "_S, _scale)");
	}
	return 0;
}

/* A 1-D offset (SPEC 12, overlap w < 1): each member engages its share
 * (kamal_engaged of its lateral share: the vehicle file's, 1 for the
 * table's vehicle), its curve forces and unloading slope alike, so its
 * law keeps its shape and its energy account. */
static void kamal_offset(struct kamal *k, const struct model_inst *mi)
{
	double w = mi->overlap;
	const double *share = mi->data ?
		(const double *)mi->data + mi->m->n_params : NULL;

	for (int l = 0; l < NLAW; l++) {
		int j = l < NMEM ? l : (l == 8 ? 6 : 7);
		double f = kamal_engaged(share ? share[j] : KAMAL_LATERAL_DEFAULT, w);
		for (int i = 1; i <= k->law[l].n; i++)
			k->law[l].f[i] *= f;
		k->law[l].S *= f;
	}
}

/* The vehicle rows -- the table's (already scaled) or the user's vehicle
 * scaled to the requested mass -- into the masses, K and the laws. */
static int kamal_setup_vehicle(struct model_inst *mi, struct kamal *k)
{
	static const char *const law_names[NLAW] = {
		"F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8", "F7r", "F8r"};
	double veh[P_VEH_END];

	if (mi->data) {
		const double *u = mi->data;
		double mu = u[P_M1] + u[P_M2] + u[P_M3];
		if (!(mu > 0))
			return model_why(mi, "vehicle masses must be positive");
		/* B = (m / M_vehicle)^(1/3) = B_table (M_table / M_vehicle)^(1/3) */
		double B = mi->scale_b * cbrt(model_own_mass(mi->m) / mu);
		for (int i = 0; i < P_VEH_END; i++)
			veh[i] = u[i] * pow(B, mi->m->params[i].bexp);
	} else {
		for (int i = 0; i < P_VEH_END; i++)
			veh[i] = mi->p[i];
	}
	k->m1 = veh[P_M1];
	k->m2 = veh[P_M2];
	k->m3 = veh[P_M3];
	k->K = veh[P_DLF] * 0.01 * 3.6;
	if (!(k->m1 > 0 && k->m2 > 0 && k->m3 > 0))
		return model_why(mi, "'params.m1', 'm2', 'm3' must be positive");
	for (int j = 0; j < NMEM; j++)
		k->clear[j] = veh[P_MEMB + 3 * j];
	for (int l = 0; l < NLAW; l++) {
		int j = l < NMEM ? l : (l == 8 ? 6 : 7);
		if (law_setup(mi, &k->law[l], &veh[P_LAWB + LAW_ROWS * l],
			      veh[P_MEMB + 3 * j + 1], veh[P_MEMB + 3 * j + 2],
			      law_names[l]))
			return -1;
	}
	if (mi->overlap > 0 && mi->overlap < 1)
		kamal_offset(k, mi);
	return 0;
}

static int kamal_setup_occupant(struct model_inst *mi, struct kamal *k)
{
	const double *p = mi->p;

	k->m_o = p[P_M_O];
	k->k_o = p[P_K_O];
	k->c_o = p[P_C_O];
	k->slack = p[P_D_OC];
	k->seat = p[P_SEAT] >= 0.5;
	k->ks1 = p[P_KS1];
	k->ks2 = p[P_KS2];
	k->sknee = p[P_SKNEE];
	k->cs1 = p[P_CS1];
	k->cs3 = p[P_CS3];
	if (!(k->m_o > 0))
		return model_why(mi, "'params.m_o' must be positive");
	return 0;
}

/* The add-on absorbers of kamal_iv / kamal_eidv.  An offset (overlap
 * w < 1) engages w of their stiffness, damping and stops, as the chain
 * models' members (w = 1: the values themselves, bit for bit). */
static int kamal_setup_addons(struct model_inst *mi, struct kamal *k, int variant)
{
	const double *p = mi->p, *dz = mi->d;
	double w = mi->overlap > 0 && mi->overlap < 1 ? mi->overlap : 1;
	double keq = p[P_K_EQV] * w, dl = p[P_D_L] * w, dnl = p[P_D_NL] * w;
	double kr1 = p[P_K_R1] * w, kr2 = p[P_K_R2] * w;

	k->m_b = 0;
	k->n_state = 8;
	if (variant >= 1) {
		double lam = dz[variant == 1 ? D_IV_LAMBDA1 : D_LAMBDA1];
		double mu = dz[variant == 1 ? D_IV_MU1 : D_MU1];
		k->in = (struct elem_voigt){
			.k = lam * keq, .cl = mu * dl, .cnl = mu * dnl, .stop = 1,
			.s0 = p[P_S0_I], .s1 = p[P_S1_I], .kr1 = kr1, .kr2 = kr2};
		if (p[P_S1_I] <= p[P_S0_I])
			return model_why(mi, "'params.s1_int' must exceed 's0_int'");
		k->n_state = 9;
	}
	if (variant == 2) {
		k->ext = (struct elem_voigt){
			.k = dz[D_LAMBDA2] * keq, .cl = dz[D_MU2] * dl,
			.cnl = dz[D_MU2] * dnl, .stop = 1, .s0 = p[P_S0_E],
			.s1 = p[P_S1_E], .kr1 = kr1, .kr2 = kr2};
		k->m_b = p[P_M_B];
		if (p[P_S1_E] <= p[P_S0_E])
			return model_why(mi, "'params.s1_ext' must exceed 's0_ext'");
		if (!(k->m_b > 0))
			return model_why(mi, "'params.m_b' must be positive");
		k->n_state = 11;
	}
	return 0;
}

static int kamal_init_any(struct model_inst *mi, double *y,
			  struct model_mode *md, int variant)
{
	_Static_assert(sizeof(struct kamal) <= sizeof(mi->priv),
		       "kamal must fit the model workspace");
	struct kamal *k = (struct kamal *)(void *)mi->priv;
	double d[NLAW], dd[NLAW];

	if (mi->overlap < 0 || mi->overlap > 1)
		return model_why(mi, "'load_case.overlap' must be in (0, 1]");
	k->variant = variant;
	if (kamal_setup_vehicle(mi, k) || kamal_setup_occupant(mi, k) ||
	    kamal_setup_addons(mi, k, variant))
		return -1;

	mi->mass[0] = k->m1;
	mi->mass[1] = k->m_o;
	mi->mass[2] = k->m2;
	mi->mass[3] = k->m3;
	if (variant == 2)
		mi->mass[4] = k->m_b;
	for (int i = 0; i < mi->m->n_state; i++)
		y[i] = 0;
	for (int i = 0; i < mi->m->n_masses; i++)
		y[2 * i + 1] = mi->v0;

	kamal_defl(k, y, d, dd);
	for (int l = 0; l < NLAW; l++) {
		md->s[l] = LAW_FREE;
		md->s[NLAW + l] = 0;
		md->h[3 * l] = md->h[3 * l + 1] = md->h[3 * l + 2] = 0;
		/* a member without clearance is in contact from the start */
		if (d[l] >= 0)
			law_enter_load(&k->law[l], &md->s[l], &md->s[NLAW + l], d[l]);
	}
	md->s[S_REST] = k->slack <= 0;
	md->s[S_SEAT] = 0;
	md->s[S_CONTACT] = 1;
	return 0;
}

static int kamal_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	return kamal_init_any(mi, y, md, 0);
}

static int kamal_iv_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	return kamal_init_any(mi, y, md, 1);
}

static int kamal_eidv_init(struct model_inst *mi, double *y,
			   struct model_mode *md)
{
	return kamal_init_any(mi, y, md, 2);
}

static int kamal_rhs(const struct model_inst *mi, const struct model_mode *md,
		     double t, const double *y, double *ydot)
{
	const struct kamal *k = kamal_of(mi);
	struct kamal_state st;
	int nm = mi->m->n_masses;

	(void)t;
	kamal_eval(k, md, y, &st);
	for (int i = 0; i < nm; i++) {
		ydot[2 * i] = y[2 * i + 1];
		ydot[2 * i + 1] = st.acc[i];
	}
	if (k->variant == 1)
		ydot[sfree_index(k)] = md->s[S_CONTACT] ? 0 : st.in.sd;
	else if (k->variant == 2)
		ydot[sfree_index(k)] = md->s[S_CONTACT] ? 0 : st.ext.sd;
	for (int i = 0; i < mi->m->n_state; i++)
		if (!isfinite(ydot[i]))
			return 1;
	return 0;
}

/* Roots: 2 per law, restraint slack, seat knee (+/-), then the add-on's
 * barrier contact and its two stop thresholds, then (eidv) the
 * integrated element's stop thresholds. */
static void kamal_roots(const struct model_inst *mi, const struct model_mode *md,
			double t, const double *y, double *g)
{
	const struct kamal *k = kamal_of(mi);
	struct kamal_state st;
	int n = 0;

	(void)t;
	kamal_eval(k, md, y, &st);
	for (int l = 0; l < NLAW; l++, n += 2)
		law_roots(&k->law[l], md->s[l], md->s[NLAW + l], &md->h[3 * l],
			  st.d[l], st.dd[l], &g[n]);
	g[n++] = st.rel - k->slack;
	g[n++] = k->seat ? st.rel - k->sknee : 1;
	g[n++] = k->seat ? st.rel + k->sknee : 1;
	if (k->variant == 1) {
		g[n++] = elem_barrier_root(md->s[S_CONTACT], &st.in, y[X1]);
		g[n++] = st.in.s - k->in.s0;
		g[n++] = st.in.s - k->in.s1;
	} else if (k->variant == 2) {
		g[n++] = elem_barrier_root(md->s[S_CONTACT], &st.ext, y[XB]);
		g[n++] = st.ext.s - k->ext.s0;
		g[n++] = st.ext.s - k->ext.s1;
		g[n++] = st.in.s - k->in.s0;
		g[n++] = st.in.s - k->in.s1;
	}
}

static void kamal_on_root(const struct model_inst *mi, struct model_mode *md,
			  double t, double *y, const int *found)
{
	const struct kamal *k = kamal_of(mi);
	double d[NLAW], dd[NLAW];
	int n = 2 * NLAW;

	(void)t;
	kamal_defl(k, y, d, dd);
	for (int l = 0; l < NLAW; l++)
		if (found[2 * l] || found[2 * l + 1])
			law_on_root(&k->law[l], &md->s[l], &md->s[NLAW + l],
				    &md->h[3 * l], d[l], dd[l], &found[2 * l]);
	if (found[n] > 0)
		md->s[S_REST] = 1;
	else if (found[n] < 0)
		md->s[S_REST] = 0;
	n += 3;
	if (k->variant >= 1) {
		int in = k->variant == 1;
		md->s[S_CONTACT] = elem_barrier_switch(in ? &k->in : &k->ext,
						       md->s[S_CONTACT], found[n],
						       in ? y[X1] : y[XB],
						       in ? y[V1] : y[VB],
						       &y[sfree_index(k)]);
	}
	/* stop and seat-knee roots change no mode: the solver restarts */
}

static void kamal_outputs(const struct model_inst *mi,
			  const struct model_mode *md, double t, const double *y,
			  struct model_out *o)
{
	const struct kamal *k = kamal_of(mi);
	struct kamal_state st;
	int nm = mi->m->n_masses;

	(void)t;
	kamal_eval(k, md, y, &st);
	*o = (struct model_out){0};
	for (int i = 0; i < nm; i++)
		o->acc[i] = st.acc[i];
	o->deformation = k->variant == 2 ? y[X1] - y[XB] : y[X1];
	o->excursion = st.rel;
	for (int j = 0; j < NMEM; j++) {
		o->force[j] = st.fm[j];
		o->stroke[j] = st.d[j] + k->clear[j];
		o->stored[j] = st.le[j].stored;
		o->pdiss[j] = st.le[j].pdiss;
		o->pvisc[j] = st.le[j].pvisc;
	}
	for (int r = 0; r < 2; r++) {
		o->stored[6 + r] += st.le[8 + r].stored;
		o->pdiss[6 + r] += st.le[8 + r].pdiss;
		o->pvisc[6 + r] += st.le[8 + r].pvisc;
	}
	o->force[E_REST] = st.f_rest;
	o->stroke[E_REST] = st.rel;
	o->stored[E_REST] = st.w_rest;
	if (md->s[S_REST])
		o->pdiss[E_REST] = o->pvisc[E_REST] = k->c_o * st.relv * st.relv;
	o->force[E_SEAT] = st.f_seat;
	o->stroke[E_SEAT] = st.rel;
	o->stored[E_SEAT] = st.w_seat;
	o->pdiss[E_SEAT] = o->pvisc[E_SEAT] = st.p_seat;
	const struct elem_eval *add[2] = {NULL, NULL};
	const struct elem_voigt *addv[2] = {NULL, NULL};
	if (k->variant == 1) {
		add[0] = &st.in;
		addv[0] = &k->in;
	} else if (k->variant == 2) {
		add[0] = &st.ext;
		add[1] = &st.in;
		addv[0] = &k->ext;
		addv[1] = &k->in;
	}
	for (int a = 0; a < 2 && add[a]; a++) {
		o->force[E_ADD1 + a] = add[a]->f;
		o->stroke[E_ADD1 + a] = add[a]->s;
		o->stored[E_ADD1 + a] = add[a]->stored;
		o->pdiss[E_ADD1 + a] = o->pvisc[E_ADD1 + a] = add[a]->pvisc;
		if (add[a]->s >= addv[a]->s0)
			o->flags |= 1u << a;
	}
}

const struct model model_kamal = {
	.id = "kamal",
	.title = "Kamal's elasto-plastic three-mass vehicle",
	.doc = "Body, engine and cross-member with eight elasto-plastic "
	       "members (torque box, front frame, driveline, sheet metal, "
	       "firewall, radiator, engine and transmission mounts), dynamic "
	       "load factor, occupant with restraint and optional seat.  "
	       "Default curves: a calibration to the published 56 km/h "
	       "responses (models/data/kamal.json).",
	.version = "kamal-3",
	.dopri_tol_factor = 0.1,
	.dopri_max_step_s = 2e-3,
	.n_masses = 4,
	.mass_names = kamal_masses,
	.n_state = 8,
	.n_elems = E_SEAT + 1,
	.elems = kamal_elems,
	.n_params = P_BASE_N,
	.params = kamal_params,
	.n_roots = 2 * NLAW + 3,
	.vehicle_mass_params = kamal_mass_params,
	.vehicle_masses = kamal_vehicle_masses,
	.data_format = "kamal_vehicle",
	.data_size = sizeof(double) * (P_BASE_N + KAMAL_NMEM),
	.init = kamal_init,
	.rhs = kamal_rhs,
	.roots = kamal_roots,
	.on_root = kamal_on_root,
	.outputs = kamal_outputs,
};

const struct model model_kamal_iv = {
	.id = "kamal_iv",
	.title = "Kamal's vehicle with an integrated Voigt element",
	.doc = "The kamal vehicle plus a Voigt absorber (spring lambda1 k_eqv, "
	       "damper mu1 (d_L, d_NL), end stop) between barrier and body.",
	.version = "kamal-4",
	.dopri_tol_factor = 0.1,
	.dopri_max_step_s = 2e-3,
	.n_masses = 4,
	.mass_names = kamal_masses,
	.n_state = 9,
	.n_elems = E_ADD1 + 1,
	.elems = kamal_iv_elems,
	.n_params = P_IV_N,
	.params = kamal_iv_params,
	.n_design = D_IV_N,
	.design = kamal_iv_design,
	.n_roots = 2 * NLAW + 3 + 3,
	.n_flags = 1,
	.flag_names = kamal_iv_flags,
	.vehicle_mass_params = kamal_mass_params,
	.vehicle_masses = kamal_vehicle_masses,
	.data_format = "kamal_vehicle",
	.data_size = sizeof(double) * (P_IV_N + KAMAL_NMEM),
	.init = kamal_iv_init,
	.rhs = kamal_rhs,
	.roots = kamal_roots,
	.on_root = kamal_on_root,
	.outputs = kamal_outputs,
};

const struct model model_kamal_eidv = {
	.id = "kamal_eidv",
	.title = "Kamal's vehicle with extended + integrated dual Voigt",
	.doc = "The kamal vehicle behind a 50 kg bumper on an extended Voigt "
	       "absorber; front frame, sheet metal and radiator bear on the "
	       "bumper; an integrated Voigt absorber joins bumper and body.",
	.version = "kamal-4",
	.dopri_tol_factor = 0.1,
	.dopri_max_step_s = 2e-3,
	.n_masses = 5,
	.mass_names = kamal_masses,
	.n_state = 11,
	.n_elems = E_ADD2 + 1,
	.elems = kamal_eidv_elems,
	.n_params = P_EIDV_N,
	.params = kamal_eidv_params,
	.n_design = D_EIDV_N,
	.design = kamal_eidv_design,
	.n_roots = 2 * NLAW + 3 + 5,
	.n_flags = 2,
	.flag_names = kamal_eidv_flags,
	.vehicle_mass_params = kamal_mass_params,
	.vehicle_masses = kamal_vehicle_masses,
	.data_format = "kamal_vehicle",
	.data_size = sizeof(double) * (P_EIDV_N + KAMAL_NMEM),
	.init = kamal_eidv_init,
	.rhs = kamal_rhs,
	.roots = kamal_roots,
	.on_root = kamal_on_root,
	.outputs = kamal_outputs,
};
