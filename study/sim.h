/*
 * sim.h - a scenario as plain data and running it: the layer every study
 * (sweep, optimisation, calibration, sensitivity) works on.  Parsing a
 * scenario from JSON, its canonical form and id live in api/scenario.h;
 * nothing here knows JSON (model_data_json is carried, never read).
 */
#ifndef CRASHPULSE_SIM_H
#define CRASHPULSE_SIM_H

#include "../common/err.h"
#include "../models/model.h"
#include "../models/solve.h"
#include "../models/metrics.h"
#include "../models/validity.h"
#include "../models/collision.h"

struct json_t;

/* Bounds checked at the edge, before any work starts. */
#define SCENARIO_MAX_SPEED_KMH 120.0
#define SCENARIO_MAX_END_TIME_S 2.0
#define SCENARIO_MIN_RATE_HZ 100.0
#define SCENARIO_MAX_RATE_HZ 100000.0
#define SCENARIO_MAX_SAMPLES 100001

/* The chain models' structure (SPEC 12): elastic (default) or plastic
 * with an unloading slope (0: the default, scaled with the vehicle). */
struct scenario_structure {
	int plastic;
	double unload_k;               /* N/m, 0: STRUCTURE_UNLOAD_K_DEFAULT x B */
};

/* Room for a partner's model data (struct model.data_size bytes): a
 * kamal vehicle's values and lateral shares. */
#define SCENARIO_PARTNER_DATA_DOUBLES (MODEL_MAX_PARAMS + 16)

/* The partner vehicle of a vehicle-to-vehicle load case: a scenario's
 * vehicle fields by value (no pointers, so a scenario stays copyable),
 * its model data too (a kamal partner's own "vehicle" file; has_data 0:
 * the model's default vehicle). */
struct scenario_partner {
	const struct model *model;
	double vehicle_mass_kg;
	double params[MODEL_MAX_PARAMS];
	unsigned char params_set[MODEL_MAX_PARAMS];
	double design[MODEL_MAX_DESIGN];
	struct scenario_structure structure;
	int has_data;
	double data[SCENARIO_PARTNER_DATA_DOUBLES];
};

/* The collision partner (SPEC 12); type COLLISION_RIGID_BARRIER (0, the
 * default) is today's wall and leaves everything else unused. */
struct scenario_load_case {
	struct collision_spec spec;    /* type, trolley, partner speed, face */
	double overlap;                /* (0, 1], default 1 */
	struct scenario_partner partner;
};

/* A named load case of a study across crashes (SPEC 12): its name, its
 * speed and its partner (COLLISION_RIGID_BARRIER: the wall). */
struct scenario_case {
	char name[32];
	double speed_kmh;
	struct scenario_load_case lc;
};

struct scenario {
	const struct model *model;
	double speed_kmh;
	double vehicle_mass_kg;        /* the model's own mass by default */
	int scale_with_mass;           /* 1 (default): vehicle_mass_kg scales
					* the model (SPEC 7); 0: only the
					* vehicle masses change */
	double end_time_s;
	double sample_rate_hz;
	int pulse;                     /* 1: include the pulse arrays */
	double params[MODEL_MAX_PARAMS];
	unsigned char params_set[MODEL_MAX_PARAMS]; /* given by the user */
	double design[MODEL_MAX_DESIGN];
	int integrator;                /* SOLVE_DOPRI5 (default) or SOLVE_CVODE */
	int target_set;                /* 1: user's target pulse */
	struct target_pulse target;    /* the default for the speed otherwise */
	/* Model-specific data (e.g. a user's kamal vehicle), owned by the
	 * scenario and released by scenario_release; NULL for most models. */
	void *model_data;
	void (*model_data_free)(void *);
	/* its canonical JSON (api/'s json_t, opaque here), for the hash */
	struct json_t *model_data_json;
	struct scenario_structure structure;
	struct scenario_load_case load_case;
};

/* Defaults (end 0.2 s, 10 kHz, scale_with_mass); the model is still to
 * be set. */
void scenario_init(struct scenario *sc);

/* Set one field by name as a sweep or an optimiser does: "speed_kmh",
 * "vehicle_mass_kg", "end_time_s", a design factor or a parameter name
 * (also "params.NAME", "design.NAME").  Range-checked.  0 / -1. */
int scenario_set(struct scenario *sc, const char *name, double value,
		 struct err *e);
/* Read one such field; 0 / -1 unknown. */
int scenario_get(const struct scenario *sc, const char *name, double *value);

/* The model instance a run of sc uses: defaults scaled by mass (or,
 * without scale_with_mass, the vehicle masses alone multiplied by
 * vehicle_mass_kg / M), user overrides as given, the design factors, the
 * model data. */
void scenario_prepare(const struct scenario *sc, struct model_inst *mi);

/* What a run against a partner other than the wall adds (SPEC 12). */
struct sim_collision {
	struct model_inst pmi;         /* the partner vehicle */
	struct model_inst cmi;         /* the composite */
	struct collision c;
	struct trace ctr;              /* the composite's trace */
	struct trace ptr;              /* the partner's, in its own frame */
	struct metrics pmx;            /* the partner's metrics */
	struct collision_summary sum;
};

/* Everything one run produces.  Against a partner (coll != NULL) mi, tr
 * and mx are the subject vehicle's own (its trace cut out of the
 * composite, in the ground frame), except that mx.energy_balance_error
 * is the balance over both sides. */
struct sim {
	struct model_inst mi;
	struct trace tr;
	struct metrics mx;
	struct validity val;           /* can the run be trusted, and why not */
	struct sim_collision *coll;    /* NULL: the rigid wall */
	/* The metric parts (models/metrics.h, enum metrics_part) the
	 * caller does not need: sim_run leaves them out (their fields 0).
	 * 0 (sim_init): every metric. */
	unsigned metrics_skip;
	/* 1: the caller reads r->mx and r->val only, never r->tr (a
	 * sweep's run): a run into the wall keeps a lean trace (struct
	 * trace's lean: the element energies at the samples the metrics
	 * read).  0 (sim_init): the full trace. */
	int lean;
};
void sim_init(struct sim *r);
void sim_release(struct sim *r);
/* Run sc on solver s (one per thread).  0 ok, -1 with e set. */
int sim_run(const struct scenario *sc, struct solver *s, struct sim *r,
	    struct err *e);

#endif
