/*
 * model.h - the contract every crash model implements.
 *
 * A model is data (id, parameter table, design factors, element names) plus
 * pure callbacks over plain arrays.  The solver (solve.c) owns CVODE; a model
 * never sees it.  A model file includes only <math.h> and this header.
 *
 * State layout: masses first, y[2i] = x_i (m), y[2i+1] = v_i (m/s), positive
 * in the direction of travel; mass 0 is the vehicle body, mass 1 the
 * occupant.  Any further states (e.g. the compression of a massless element
 * whose front has left the barrier) follow the masses.
 *
 * Hybrid dynamics: the discrete state `struct model_mode` (which side of each
 * switch the system is on, plus history such as a member's maximum crush)
 * is held constant while the integrator runs (dopri.c's Dormand-Prince
 * 5(4) by default, CVODE in solve.c as the reference and stiff fallback).
 * `roots` returns switching functions whose sign change marks a switch;
 * the integrator locates it (DP5 on its continuous extension, CVODE with
 * its root finding), calls `on_root` to update the mode and restarts
 * there.  So the right-hand side is smooth on every integration interval
 * and results do not depend on a step size.
 */
#ifndef CRASHPULSE_MODEL_H
#define CRASHPULSE_MODEL_H

#include <stddef.h>

#define G_ACCEL 9.81 /* m/s^2, SPEC 1: exactly */

enum {
	/* room for a collision of two models (models/collision.h) */
	MODEL_MAX_MASSES = 12,
	MODEL_MAX_STATE = 32,
	MODEL_MAX_ELEMS = 32,
	MODEL_MAX_ROOTS = 64,
	MODEL_MAX_MODES = 80,
	MODEL_MAX_PARAMS = 256,
	MODEL_MAX_DESIGN = 8,
	MODEL_MAX_FLAGS = 8
};

/* How a parameter scales with the vehicle-mass factor B = (m/M)^(1/3)
 * (SPEC 7): the value is multiplied by B^bexp.  mass 3, length 1,
 * stiffness 1, linear/quadratic/cubic damping 2, cubic stiffness -1,
 * force 2, occupant and restraint 0. */
struct model_param {
	const char *name;
	const char *unit;
	const char *doc;
	double def;
	double min;
	double max;
	double bexp;
};

struct model_elem {
	const char *name; /* e.g. "structure", "integrated", "restraint" */
	const char *doc;
	int addon;        /* 1: an add-on absorber (counts in addon_energy_ratio) */
	int barrier;      /* 1: bears on the barrier and can only push
			   * (elem_barrier_eval); its stroke bounds the travel
			   * of the mass behind it */
	/* its elastic end stop (SPEC 1): the parameter names of the free
	 * travel s0 and the second stage s1, NULL if it has none */
	const char *stop_s0, *stop_s1;
};

/* Discrete state, constant between switches. */
struct model_mode {
	int s[MODEL_MAX_MODES];
	double h[MODEL_MAX_MODES];
};

/* A model with its parameter values fixed for one run. */
struct model_inst {
	const struct model *m;
	double p[MODEL_MAX_PARAMS];      /* parameter values, SI, after scaling */
	double d[MODEL_MAX_DESIGN];      /* design factor values */
	double mass[MODEL_MAX_MASSES];   /* filled by init, kg */
	double v0;                       /* impact speed, m/s */
	double scale_b;                  /* B of SPEC 7 (1 = unscaled) */
	const void *data;                /* model-specific data, owned by caller */
	/* The chain models' structure (SPEC 12): 0 unloads elastically (the
	 * source's reading, the default: the vehicle rebounds almost at its
	 * impact speed), 1 plastically along structure_unload_k (N/m) from
	 * its largest crush.  model_inst_prepare sets elastic and the
	 * default slope; model_inst_set_structure changes them.  Models
	 * other than the chain models ignore both. */
	int structure_plastic;
	double structure_unload_k;
	/* The share of the front's width engaged (SPEC 12), 0 < w <= 1, a
	 * 1-D reading (no yaw): the chain models scale their structure and
	 * add-ons by it; 0 (model_inst_prepare) means 1. */
	double overlap;
	char why[160];                   /* init's reason for rejecting */
	/* model-private workspace filled by init (e.g. the element set-up) */
	_Alignas(double) unsigned char priv[4096];
};

/* What a model reports at one instant (outputs callback). */
struct model_out {
	double acc[MODEL_MAX_MASSES];    /* x'' of each mass, m/s^2 */
	double deformation;              /* structural crush, m */
	double excursion;                /* occupant excursion x_o - x_v, m */
	double force[MODEL_MAX_ELEMS];   /* element force, N, compression > 0 */
	double stroke[MODEL_MAX_ELEMS];  /* element compression, m */
	double stored[MODEL_MAX_ELEMS];  /* elastic energy stored now, J */
	double pdiss[MODEL_MAX_ELEMS];   /* dissipated power, W (>= 0) */
	double pvisc[MODEL_MAX_ELEMS];   /* viscous part of pdiss, W */
	unsigned flags;                  /* bit i: flag_names[i] holds now */
};

/* One sample's outputs, written in place into a trace (solve.h):
 * acc n_masses entries, force / stroke / stored n_elems each. */
struct model_row {
	double *acc, *deformation, *excursion;
	double *force, *stroke, *stored;
	unsigned *flags;
};

struct model {
	const char *id;
	const char *title;
	const char *doc;
	const char *version;             /* bump on any physics change */
	int n_masses;
	const char *const *mass_names;
	int n_state;
	int n_elems;
	const struct model_elem *elems;
	int n_params;
	const struct model_param *params;
	int n_design;
	const struct model_param *design; /* bexp unused; min/max = allowed */
	int n_roots;
	int n_flags;
	/* A model whose switches come close together steps finer under
	 * DP5 (dopri.h): its tolerances times dopri_tol_factor (0: 1), its
	 * steps at most dopri_max_step_s (0: the integrator's bound). */
	double dopri_tol_factor, dopri_max_step_s;
	const char *const *flag_names;   /* e.g. "integrated_stop_reached" */
	/* indices into params[] of the masses that make up the model's own
	 * vehicle mass M of SPEC 7 (occupant and add-on bumper excluded);
	 * terminated by -1 */
	const int *vehicle_mass_params;
	/* indices of the masses that make up the vehicle, -1 terminated
	 * (the add-on energy ratio divides by their initial kinetic energy);
	 * NULL: mass 0 alone */
	const int *vehicle_masses;
	/* The format of data the model carries beyond its parameter table
	 * (a user's vehicle file), NULL if none: "kamal_vehicle" (its table
	 * is models/kamal_vehicle.h).  The format's JSON codec (parse,
	 * encode, extra metrics) is api/model_data.c's: models never speak
	 * JSON. */
	const char *data_format;
	/* The size in bytes of that data (mi->data): a scenario copies it
	 * as bytes.  0 without data. */
	size_t data_size;

	/* Fill mi->mass[], the initial state y (all masses at x = 0 moving
	 * at mi->v0) and the initial mode.  0 ok, -1 bad parameters (reason
	 * in mi->why, naming the parameters). */
	int (*init)(struct model_inst *mi, double *y, struct model_mode *md);
	/* CVODE convention: 0 ok, > 0 recoverable, < 0 fatal. */
	int (*rhs)(const struct model_inst *mi, const struct model_mode *md,
		   double t, const double *y, double *ydot);
	/* Optional: rhs and, in the same evaluation, each element's
	 * dissipated and viscous power (pdiss, pvisc: n_elems each, as
	 * outputs gives them); NULL: the integrators call rhs then outputs. */
	int (*rhs_power)(const struct model_inst *mi, const struct model_mode *md,
			 double t, const double *y, double *ydot, double *pdiss,
			 double *pvisc);
	/* n_roots switching functions for the current mode. */
	void (*roots)(const struct model_inst *mi, const struct model_mode *md,
		      double t, const double *y, double *g);
	/* A switch happened: found[i] is +1 / -1 where g_i crossed zero
	 * rising / falling, else 0.  Update md (and y, for an element whose
	 * state is re-initialised at the switch). */
	void (*on_root)(const struct model_inst *mi, struct model_mode *md,
			double t, double *y, const int *found);
	void (*outputs)(const struct model_inst *mi,
			const struct model_mode *md, double t, const double *y,
			struct model_out *o);
	/* Optional: what outputs gives but the powers, written straight
	 * into a trace row (the same values, bit for bit); NULL:
	 * trace_record calls outputs and copies. */
	void (*record)(const struct model_inst *mi, const struct model_mode *md,
		       double t, const double *y, const struct model_row *row);
};

#include "element.h"

/* Parameter rows shared by several models (SPEC 2).  Add-on elements are
 * "two of" the single-absorber values quoted in the source. */
#define PARAM_M_V   {"m_v", "kg", "vehicle body mass", 1500, 100, 10000, 3}
#define PARAM_M_O   {"m_o", "kg", "occupant mass", 65.7, 1, 300, 0}
#define PARAM_M_B   {"m_b", "kg", "bumper mass (add-on)", 50, 1, 1000, 3}
#define PARAM_K_O   {"k_o", "N/m", "restraint stiffness", 98.1e3, 1e3, 1e7, 0}
#define PARAM_C_O   {"c_o", "N*s/m", "restraint damping", 2.54e3, 0, 1e6, 0}
#define PARAM_D_OC  {"delta_oc", "m", "restraint slack", 0.005, 0, 0.5, 0}
#define PARAM_K_L   {"k_L", "N/m", "structure linear stiffness (two rails)", 100e3, 0, 1e8, 1}
#define PARAM_K_NL  {"k_NL", "N/m^3", "structure cubic stiffness (two rails)", 2000e3, 0, 1e10, -1}
#define PARAM_K_EQV {"k_eqv", "N/m", "nominal add-on stiffness (two elements)", 441.2e3, 0, 1e8, 1}
#define PARAM_D_L   {"d_L", "N*s/m", "nominal add-on linear damping (two elements)", 16000, 0, 1e7, 2}
#define PARAM_D_2   {"d_2", "N*s^2/m^2", "nominal add-on quadratic damping (two elements)", 200, 0, 1e7, 2}
#define PARAM_D_NL  {"d_NL", "N*s^3/m^3", "nominal add-on cubic damping (two elements)", 40, 0, 1e7, 2}
#define PARAM_K_R1  {"k_r1", "N/m", "end stop first stage stiffness", 1500e3, 0, 1e10, 1}
#define PARAM_K_R2  {"k_r2", "N/m", "end stop second stage stiffness", 15e6, 0, 1e11, 1}
#define PARAM_S0_I  {"s0_int", "m", "integrated stop free travel", 0.65, 0, 5, 1}
#define PARAM_S1_I  {"s1_int", "m", "integrated stop second stage", 0.70, 0, 5, 1}
#define PARAM_S0_E  {"s0_ext", "m", "extended stop free travel", 0.35, 0, 5, 1}
#define PARAM_S1_E  {"s1_ext", "m", "extended stop second stage", 0.40, 0, 5, 1}

/* Default unloading slope of a plastic chain structure (N/m) for a
 * 1500 kg vehicle, scaled like a stiffness (x B).  Chosen so that bl at
 * 56 km/h rebounds with a restitution of about 0.2 (real full-frontal
 * tests: 0.1-0.3): the energy given back is F_max^2 / (2 k_u), and bl's
 * peak structural force at 56 km/h is about 0.9 MN (docs/load_cases.md). */
#define STRUCTURE_UNLOAD_K_DEFAULT 5e7

/* Select the structure's unloading on a prepared instance: plastic 0/1,
 * k_u > 0 the unloading slope as given (N/m, unscaled), k_u <= 0 the
 * default scaled by the instance's B. */
void model_inst_set_structure(struct model_inst *mi, int plastic, double k_u);

/* Record why init rejects the parameters; returns -1. */
int model_why(struct model_inst *mi, const char *msg);

/* ---- the registry (models/registry.c) ---- */
extern const struct model *const model_table[];
int model_count(void);
const struct model *model_find(const char *id);
int model_param_index(const struct model *m, const char *name);
int model_design_index(const struct model *m, const char *name);

/* The model's own vehicle mass M (SPEC 7), kg. */
double model_own_mass(const struct model *m);

/* Fill mi for one run: parameter defaults scaled by B = (m/M)^(1/3) when
 * vehicle_mass_kg > 0 (0: the model's own mass), then the parameters
 * flagged in params_set taken as given (unscaled), then the design
 * factors (NULL: defaults).  data is model-specific and borrowed. */
void model_inst_prepare(struct model_inst *mi, const struct model *m,
			double speed_kmh, double vehicle_mass_kg,
			const double *params, const unsigned char *params_set,
			const double *design, const void *data);

#endif
