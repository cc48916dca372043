/*
 * quantity.h - the response quantities a calibration target or a
 * sensitivity table reads off one run, by name.  Pure C over a struct sim
 * (study/sim.h): no JSON.
 *
 * Names:
 *   every metric_get name, and peak_vehicle_decel_t_s,
 *   peak_occupant_decel_t_s, max_deformation_t_s, max_vehicle_travel_t_s,
 *   max_occupant_excursion_t_s;
 *   peak_decel_g.MASS, peak_decel_t_s.MASS (MASS a mass name of the
 *   model, e.g. engine, cross_member);
 *   peak_force_N.ELEM, peak_force_t_s.ELEM, energy_absorbed_pct.ELEM,
 *   energy_recovered_pct.ELEM, energy_end_pct.ELEM (ELEM an element name,
 *   e.g. F2, restraint; % of the initial kinetic energy);
 *   slack_t_s, slack_relv_kmh (restraint slack taken up: time and
 *   occupant-to-body speed then; 0 if never).
 */
#ifndef CRASHPULSE_QUANTITY_H
#define CRASHPULSE_QUANTITY_H

#include "sim.h"

/* The quantity `name` of run r into *out.  0 ok, -1 unknown name (or
 * unknown mass/element of r's model). */
int quantity_get(const struct sim *r, const char *name, double *out);

/* 1 if quantity_get knows `name` for model m, else 0. */
int quantity_known(const struct model *m, const char *name);

#endif
