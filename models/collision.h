/*
 * collision.h - the two-body collision core of SPEC 12: a subject vehicle
 * (any model) against a partner other than the rigid wall.
 *
 * Partners (enum collision_type):
 *   COLLISION_MOVING_BARRIER      a rigid trolley of mass M at speed vp
 *                                 toward the vehicle, with or without a
 *                                 deformable face
 *   COLLISION_DEFORMABLE_BARRIER  a fixed wall behind a deformable face
 *   COLLISION_VEHICLE             a second vehicle (any model), head-on,
 *                                 with its own occupant
 *
 * The collision is itself a model (struct model, built per run in
 * struct collision): its state holds both sides' states, so both
 * integrators (dopri.c, solve.c), the trace, the energy account and the
 * metrics run on it unchanged.  Each side's model is evaluated in the
 * frame of the contact interface: the side's own rigid-barrier equations
 * with the barrier at the interface (positions and velocities relative
 * to it).  The force a side puts on the interface is read off its
 * accelerations, F = -sum m_i a_i (no new callback).  The interface is a
 * mass:
 *   - a rigid trolley: the trolley itself (M);
 *   - a face: the face's front plate (the face mass), the face a member
 *     between the plate and the trolley (its mass M minus the face's) or
 *     the fixed wall;
 *   - a partner vehicle: a small contact plate (interface_mass_kg,
 *     default COLLISION_INTERFACE_KG; tests/test_collision.c shows that
 *     halving it moves no metric by more than 0.1 %).  By default (no
 *     interface_mass_kg given, both fronts declaring their members) the
 *     plate rides its slow manifold while a damped front is in contact:
 *     its velocity solved from the force balance at every right-hand
 *     side plus its inertia as one Newton step (mode s[66]), its fast
 *     mode gone so DP5 keeps the run; the plate is integrated where the
 *     balance degenerates (a root where its damping falls below 1e4
 *     N s/m), at a switch the manifold would contradict, for good once
 *     a damped member lets go while another stays (s[67]), and in a
 *     run restarted under CVODE BDF (the second init).  Within 0.1 % of
 *     the integrated plate on every metric (tests/test_collision.c,
 *     docs/load_cases.md).
 * Contact is one-sided on both sides of the interface because each
 * side's front members are its own barrier members (elem_barrier_eval):
 * they separate freely and may touch again, each switch a root.
 *
 * Composite layout (all positions and velocities in the subject's
 * direction of travel, so a partner driving toward it moves at < 0):
 *   masses  subject's, then partner's, then the interface (plate or
 *           trolley), then the trolley body behind a face
 *   state   the masses' (x, v); then the subject's further states, then
 *           the partner's
 *   elems   subject's, then partner's (named "partner_...") and
 *           "partner_deformation" (its crush as a stroke, no force), or "face"
 *   roots   subject's, partner's, then the face's two (a vehicle
 *           partner: the slow-manifold interface's one)
 *   mode    subject s[0..32) h[0..32), partner s[32..64) h[32..64),
 *           the face s[64] (ELEM_PL_* mode), s[65] (its loading segment),
 *           h[64] (its largest crush); s[66] the interface on its slow
 *           manifold, s[67] the plate for good
 *
 * The face: a loading curve of points (d_m, F_n) with d strictly
 * increasing, F >= 0, taken from (0, 0) to the first point and extended
 * past the last with the last segment's slope; plastic unloading with
 * slope k_u >= the curve's steepest slope (energy stored F^2 / (2 k_u),
 * as elem_plastic_eval).
 *
 * Overlap (0 < w <= 1, a 1-D reading, no yaw): model_inst.overlap scales
 * the chain models' structure and add-ons (stiffness, damping, stops'
 * forces) by w on both vehicles; the face and the trolley are not
 * scaled.  The kamal models reject w < 1 (their members' lateral share
 * is not declared yet).
 */
#ifndef CRASHPULSE_COLLISION_H
#define CRASHPULSE_COLLISION_H

#include "model.h"
#include "solve.h"
#include "../common/err.h"

/* VTV contact plate, kg.  Its effect on the metrics is linear in its
 * mass (measured, eidv vs a 2400 kg bl at 56 km/h: halving 1 kg moves
 * ais3_risk 0.30 %, 0.3 kg 0.091 %, 0.1 kg 0.030 %); 0.1 kg keeps a
 * halving under 0.1 % with a margin.  A stiff plate: DP5 hands damped
 * fronts to CVODE BDF (trace.method says so). */
#define COLLISION_INTERFACE_KG 0.1
#define COLLISION_MAX_TROLLEY_KG 1e8 /* a trolley heavier is absurd */

enum collision_type {
	COLLISION_RIGID_BARRIER,
	COLLISION_MOVING_BARRIER,
	COLLISION_DEFORMABLE_BARRIER,
	COLLISION_VEHICLE
};

enum { FACE_MAX_POINTS = 32, COLLISION_MODE_SIDE = 32,
       COLLISION_MODE_FACE = 64, COLLISION_MODE_IFACE = 66 };

struct collision_face {
	int n;                         /* points; 0: no face (rigid front) */
	double d_m[FACE_MAX_POINTS];   /* deflection, strictly increasing, > 0 */
	double f_n[FACE_MAX_POINTS];   /* force, >= 0 */
	double unload_k;               /* N/m */
	double mass_kg;                /* the face's front plate */
};

/* A named face preset ("odb", "mpdb"): 0, or -1 for an unknown name.
 * The approximations and their sources are in docs/load_cases.md. */
int collision_face_preset(const char *name, struct collision_face *f);
/* Names of the presets, NULL-terminated, and a one-line doc of each. */
extern const char *const collision_face_presets[];
extern const char *const collision_face_preset_docs[];

/* Check a face: 0, or -1 with e set (400) naming field (the JSON path the
 * caller gives, e.g. "load_case.face") and the allowed range. */
int collision_face_check(const struct collision_face *f, const char *field,
			 struct err *e);

struct collision_spec {
	int type;                      /* enum collision_type */
	double trolley_mass_kg;        /* moving barrier (face included) */
	double partner_speed_kmh;      /* toward the vehicle (>= 0) */
	struct collision_face face;
	double interface_mass_kg;      /* vehicle partner: 0 = default */
};

/* One collision run: the sides are prepared instances (model_inst_prepare
 * with each side's speed, overlap and structure set), borrowed; the
 * composite instance is what solve_run integrates. */
struct collision {
	struct collision_spec spec;
	struct model_inst *side[2];    /* subject, partner (NULL: none) */
	int n_sides;
	int nm[2], nx[2], ne[2], nr[2], nfl[2];
	int mass0[2], x0[2], elem0[2], root0[2];
	int m_iface, m_body;           /* composite masses, -1: none */
	int e_face, r_face;            /* face elem / first root, -1: none */
	int r_iface;                   /* the massless interface's root, -1: none */
	int e_pdef;                    /* the partner's crush record, -1: none */
	double iface_kg, body_kg;
	int massless;                  /* the plate on its slow manifold (init) */
	int n_init;                    /* inits since collision_prepare */
	int face_n;                    /* points with the origin */
	double face_d[FACE_MAX_POINTS + 1], face_f[FACE_MAX_POINTS + 1];
	double face_sl[FACE_MAX_POINTS + 1];
	struct model comp;
	struct model_elem elems[MODEL_MAX_ELEMS];
	const char *mass_names[MODEL_MAX_MASSES];
	const char *flag_names[2 * MODEL_MAX_FLAGS];
	char names[MODEL_MAX_ELEMS + MODEL_MAX_MASSES + 2 * MODEL_MAX_FLAGS][48];
	int vehicle_masses[MODEL_MAX_MASSES + 1];
};

/* Build the composite model of spec over subject (and partner, for
 * COLLISION_VEHICLE; NULL otherwise) into c, and prepare mi to run it
 * (mi->m = &c->comp, mi->data = c).  Both sides' instances must outlive
 * the runs.  0, or -1 with e set (400: a spec field out of range, or a
 * model that does not fit the composite's limits; names the field). */
int collision_prepare(struct collision *c, const struct collision_spec *spec,
		      struct model_inst *subject, struct model_inst *partner,
		      struct model_inst *mi, struct err *e);

/* Total momentum of the composite at sample i (kg m/s). */
double collision_momentum(const struct collision *c, const struct trace *tr,
			  int i);

/* The collision figures of SPEC 12 at the end of a run (index 0 the
 * vehicle, 1 the partner; velocities along the vehicle's direction of
 * travel, so a partner still driving toward it is < 0):
 *   closing_speed_kmh   v0 + vp at first contact
 *   final_velocity_kmh  each side's centre-of-mass velocity at the end
 *                       (occupant included; the trolley with its face;
 *                       the fixed wall 0)
 *   delta_v_kmh         each side's speed change, |final - initial|
 *   energy_absorbed_j   each side's elements' stored + dissipated energy
 *                       at the end (the face counts to the partner)
 *   restitution         (v_partner - v_vehicle) / (v_vehicle,0 -
 *                       v_partner,0) of the end velocities
 *   ees_kmh             sqrt(2 E_absorbed / m) of each side (the moving
 *                       masses of the side; 0 for the fixed wall) */
struct collision_summary {
	double closing_speed_kmh;
	double final_velocity_kmh[2], delta_v_kmh[2];
	double energy_absorbed_j[2];
	double restitution;
	double ees_kmh[2];
};

/* The same figures for a rigid-wall run (partner entries 0). */
void collision_summary_wall(const struct model_inst *mi, const struct trace *tr,
			    struct collision_summary *s);
void collision_summarize(const struct collision *c, const struct trace *tr,
			 struct collision_summary *s);

/* One side's trace (0 subject, 1 partner) out of a composite trace, in
 * that side's own frame (the partner's positions and velocities turned to
 * its direction of travel), with that side's elements only, for
 * metrics_compute(side instance, ...).  Its ke0 is the side's own; its
 * energy balance is open by the work the interface did on it. */
void collision_side_trace(const struct collision *c, const struct trace *tr,
			  int side, struct trace *out);

/* As collision_side_trace, positions and velocities taken relative to
 * the interface (the side's own barrier frame): what the fixed-wall
 * checks of validity.c read. */
void collision_side_trace_local(const struct collision *c,
				const struct trace *tr, int side,
				struct trace *out);

#endif
