/*
 * kamal_vehicle.h - the kamal vehicle as data (format "kamal_vehicle"):
 * the one table of what a vehicle file holds -- its masses, the dynamic
 * load factor, the eight members with their curves -- each field naming
 * the row of the kamal models' parameter table it fills, so its unit and
 * allowed range are that row's (models/kamal.c, the owner of the rows).
 * Beside it, the plain-C work on vehicle values: folding scale factors
 * into the curves, checking a vehicle against the model, and the energy
 * account of a run per element.  No JSON here: api/kamal_data.c is the
 * file format's codec, driven by this table.
 *
 * Vehicle values are a double[n_params] of full-size values in the
 * model's parameter order.  A kamal model's data (its mi->data, the
 * data_size it declares: KAMAL_DATA_DOUBLES doubles) is those values
 * followed by each member's lateral share (KAMAL_NMEM doubles in [0, 1],
 * member order; kamal_lateral): the share of the member's force spread
 * across the front's width, which an offset impact engages in proportion
 * to its overlap; the rest (1 - share) engages whatever the overlap (a
 * member loaded through the masses, not by the barrier face).  With
 * overlap w a member's curve forces and unloading slope are multiplied
 * by 1 - share (1 - w).  Curves: 1 to KAMAL_NPT points after the
 * implied (0, 0), deflections increasing, measured after the clearance;
 * the force holds past the last point.
 */
#ifndef CRASHPULSE_KAMAL_VEHICLE_H
#define CRASHPULSE_KAMAL_VEHICLE_H

#include "model.h"
#include "solve.h"

enum { KAMAL_NPT = 6, KAMAL_NMEM = 8, KAMAL_NMASS = 3, KAMAL_NMEMBER_FIELDS = 3 };

/* A number of the file: its key, an older spelling still read (NULL:
 * none), the parameter row it fills (a member's fields: the offset from
 * the member's first row), whether a file must give it. */
struct kamal_field {
	const char *key;
	const char *old_key;
	int row;
	int required;
};

/* A curve of a member: its key and the row of its point count; point k
 * (1-based) has its deflection at row + k and its force at row +
 * KAMAL_NPT + k. */
struct kamal_curve {
	const char *key;
	int row;
};

struct kamal_member {
	const char *id;             /* its key under members: "F1" */
	const char *name;           /* "torque box" (informative in a file) */
	const char *between[2];     /* the fixed layout: what it joins */
	int row;                    /* first of its rows (member_fields) */
	struct kamal_curve load;    /* the loading curve */
	struct kamal_curve rearward; /* a mount's second curve; key NULL: none */
};

struct kamal_vehicle_format {
	const char *name;           /* "kamal_vehicle", as struct model.data_format */
	int n_rows;                 /* vehicle rows at the start of the table */
	const char *masses_key;     /* the object of the masses */
	struct kamal_field masses[KAMAL_NMASS];
	struct kamal_field dlf;     /* the dynamic load factor */
	const char *members_key;    /* the object of the members */
	struct kamal_field member_fields[KAMAL_NMEMBER_FIELDS];
	const char *member_name_key, *member_between_key; /* informative */
	const char *member_lateral_key; /* the lateral share (optional, default 1) */
	struct kamal_field curve_deflection, curve_force; /* rows: unused */
	struct kamal_member members[KAMAL_NMEM];
	const char *const *free_keys; /* free-form top-level keys, NULL-terminated */
	/* the member field that scales a member's curve forces
	 * (member_fields index) */
	int scale_field;
};

/* Doubles of a kamal model's data: the vehicle values, then the lateral
 * shares. */
#define KAMAL_DATA_DOUBLES(m) ((m)->n_params + KAMAL_NMEM)
#define KAMAL_LATERAL_DEFAULT 1.0

/* The lateral shares in a kamal model's data (data: KAMAL_DATA_DOUBLES
 * doubles). */
static inline double *kamal_lateral(const struct model *m, double *data)
{
	return data + m->n_params;
}

/* The engaged share of a member with lateral share s at overlap w. */
static inline double kamal_engaged(double s, double w)
{
	return 1 - s * (1 - w);
}

/* The table (models/kamal.c). */
extern const struct kamal_vehicle_format kamal_vehicle_format;

/* 1 if m carries a kamal vehicle (its data_format is the table's). */
int kamal_is_vehicle_model(const struct model *m);

/* Number of vehicle rows at the start of m's parameter table (what a
 * vehicle file holds), 0 for a model without a kamal vehicle. */
int kamal_vehicle_rows(const struct model *m);

/* Each member's scale folded into its curve forces (scale := 1) in
 * vals[m->n_params]. */
void kamal_fold_scales(const struct model *m, double *vals);

/* The vehicle's own mass (body + engine + cross-member) in vals, kg. */
double kamal_vehicle_mass(const double *vals);

/* Check vehicle values vals[m->n_params] against model m as its init
 * does (curves within the unloading slope, ...).  0 ok, -1 with the
 * reason in why (NUL-terminated, at most whylen bytes). */
int kamal_vehicle_check(const struct model *m, const double *vals, char *why,
			size_t whylen);

/* The energy account of element k over a run: what it took in (the
 * rises of its work), what it gave back (that minus its work at the
 * end), each also as a % of the initial kinetic energy. */
struct kamal_energy {
	double absorbed_j, recovered_j, absorbed_pct, recovered_pct;
};
void kamal_energy_account(const struct trace *tr, int k, struct kamal_energy *out);

#endif
