/*
 * pulse.h - a run's sampled histories as named columns: the one column
 * table (names with their units, where each lives in the trace, its
 * scale) and the one rounding (7 significant digits) that the pulse's
 * JSON arrays, its CSV and the report's plots all read, so the three can
 * never disagree.
 */
#ifndef CRASHPULSE_REPORT_PULSE_H
#define CRASHPULSE_REPORT_PULSE_H

#include "../study/sim.h"

/* One column: sample i is v[i * stride + off] * scale, rounded. */
struct pulse_column {
	char name[80];
	const double *v;
	int stride, off;
	double scale;
};

enum { PULSE_MAX_COLS = 6 + 3 * MODEL_MAX_MASSES + 4 * MODEL_MAX_ELEMS };

/* The columns of r (borrowed from r->tr) into c[max]: t_s, vehicle and
 * occupant deceleration, deformation, occupant excursion, per mass its
 * travel, speed (and from the third on its deceleration), per element
 * its force, stroke, stored and dissipated energy.  Returns the count. */
int pulse_columns(const struct sim *r, struct pulse_column *c, int max);

/* Sample i of column c, rounded as the pulse is published. */
double pulse_value(const struct pulse_column *c, int i);

/* The columns a collision adds (SPEC 12; r->coll != NULL), along the
 * vehicle's direction of travel: vehicle_velocity_kmh,
 * occupant_velocity_kmh, partner_decel_g (the partner vehicle's body or
 * the trolley, along its own direction of travel; 0 for the fixed wall),
 * partner_velocity_kmh.  Sample i of r->coll->ctr (as the JSON and CSV
 * publish it, not rounded). */
enum { PULSE_COLLISION_COLS = 4 };
extern const char *const pulse_collision_names[PULSE_COLLISION_COLS];
double pulse_collision_value(const struct sim *r, int k, int i);

/* x to 7 significant digits: far below any physical uncertainty, and
 * short to print (the double nearest the decimal). */
double pulse_round7(double x);

#endif
