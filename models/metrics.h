/*
 * metrics.h - injury and design metrics of a sampled crash pulse (SPEC 4).
 */
#ifndef CRASHPULSE_METRICS_H
#define CRASHPULSE_METRICS_H

#include <stddef.h>
#include "model.h"
#include "solve.h"
#include "../common/err.h"

enum { TARGET_MAX_POINTS = 64, TARGET_MAX_PHASES = 8 };

/* A piecewise-linear target pulse (t_s, decel_g) with phase boundaries:
 * phase k covers [phase_s[k], phase_s[k + 1]). */
struct target_pulse {
	char name[64];
	int n;
	double t_s[TARGET_MAX_POINTS];
	double decel_g[TARGET_MAX_POINTS];
	int n_phases;
	double phase_s[TARGET_MAX_PHASES + 1];
};

/* The shipped default target for an impact speed (bands < 48, 48-56,
 * 56-64, >= 64 km/h); see metrics.c for the values and their source. */
void target_pulse_default(double speed_kmh, struct target_pulse *tp);
/* Target deceleration at t (0 outside the pulse), g. */
double target_pulse_at(const struct target_pulse *tp, double t);

struct hic {
	double value, t1_s, t2_s;
};

/* HIC over windows of at most max_window_s on samples t[] (increasing),
 * a_g[] in g: max (t2 - t1) [mean a over the window]^2.5 over all sample
 * pairs, with the exact trapezoid integral; windows with a non-positive
 * mean are excluded.  Returns the value 0 with t1 = t2 = 0 for a pulse
 * that never decelerates. */
void hic_compute(const double *t, const double *a_g, int n,
		 double max_window_s, struct hic *r);
/* HIC15 and HIC36 of one pulse (as hic_compute with 0.015 and 0.036 s),
 * sharing the integral and starting HIC36 from HIC15's window. */
void hic_compute_pair(const double *t, const double *a_g, int n,
		      struct hic *hic15, struct hic *hic36);

/* AIS3+ head injury probability from HIC15 (NHTSA lognormal). */
double ais3_risk(double hic15);

/* Pulse-severity criteria (SPEC 13; definitions and sources in
 * severity.c).  Arrays: t[0..n) increasing (s, stride 1); a, v, x with
 * the given stride (a trace's vehicle column: stride n_masses).  Signs:
 * v and x forward (toward the barrier) positive, a deceleration
 * positive for clip_compute, any sign for en1317_compute (ASI and PHD
 * take magnitudes of the window means). */
#define CLIP_DURATION_S 0.003
#define OLC_FREE_M 0.065
#define OLC_TOTAL_M 0.300   /* 65 mm free + 235 mm restrained */
#define ASI_WINDOW_S 0.050
#define ASI_LIMIT_X_G 12.0
#define THIV_DX_M 0.6
#define PHD_WINDOW_S 0.010

/* The dur_s clip of a[] (in its own unit): the highest level the samples,
 * joined by straight lines, are at or above for a cumulative dur_s; *t_s
 * the first time that level is reached.  The smallest sample when the
 * data span no more than dur_s. */
double clip_compute(const double *t, const double *a, int n, int stride,
		    double dur_s, double *t_s);

/* Occupant load criterion from the vehicle's velocity v (m/s; v[0] the
 * impact speed at t[0], the time of impact) and its travel x (m, from
 * any origin; NULL: the trapezoid integral of v).  value_g 0 and
 * t1 = t2 = 0 when the relative travel never reaches 65 mm (or 300 mm)
 * within the data. */
struct olc {
	double value_g, t1_s, t2_s;
};
void olc_compute(const double *t, const double *v, const double *x, int n, int stride,
		 struct olc *r);

/* ASI, THIV (with the time of the head's contact) and PHD from the
 * vehicle's acceleration a (m/s^2), velocity v and travel x (NULL as for
 * olc_compute), longitudinal reading.  THIV and PHD are 0 when the head
 * never travels Dx within the data. */
struct en1317 {
	double asi, thiv_kmh, thiv_t_s, phd_g;
};
void en1317_compute(const double *t, const double *a, const double *v, const double *x,
		    int n, int stride, struct en1317 *r);

struct elem_energy {
	double stored_j, dissipated_j;
};

struct metrics {
	struct hic hic15, hic36;
	double peak_vehicle_decel_g, peak_vehicle_decel_t_s;
	double peak_occupant_decel_g, peak_occupant_decel_t_s;
	double max_deformation_m, max_deformation_t_s;
	double max_vehicle_travel_m, max_vehicle_travel_t_s; /* x_v */
	double max_occupant_excursion_m, max_occupant_excursion_t_s;
	double rebound_velocity_kmh;   /* max rearward vehicle speed */
	double energy_initial_j;       /* kinetic energy of all masses */
	double energy_kinetic_end_j;
	double olc_g, olc_t1_s, olc_t2_s;          /* SPEC 13 */
	double occupant_a3ms_g, vehicle_a3ms_g;
	double asi, thiv_kmh, thiv_t_s, phd_g;
	struct elem_energy elem[MODEL_MAX_ELEMS];
	double energy_balance_error;   /* (E_end - E_in) / E_in */
	double addon_energy_ratio;     /* %, up to peak deformation */
	double addon_energy_ratio_total; /* %, whole run */
	double delta_err_g;
	double ais3_risk;
	unsigned stops_reached;        /* bit per model flag */
};

/* Compute every metric of a run.  tp: the target for delta_err_g. */
void metrics_compute(const struct model_inst *mi, const struct trace *tr,
		     const struct target_pulse *tp, struct metrics *mx);

/* The parts of metrics_compute a caller may leave out (issue 24: a run
 * computes only what its requested metrics need).  The peaks and the
 * energy account are always computed (they are one cheap pass, and the
 * validity checks read the balance); every other part is a pass of its
 * own over the samples.  A part left out leaves its fields 0. */
enum metrics_part {
	METRICS_HIC = 1u << 0,        /* hic15, hic36 (and windows), ais3_risk */
	METRICS_CLIP = 1u << 1,       /* occupant_a3ms_g, vehicle_a3ms_g */
	METRICS_OLC = 1u << 2,        /* olc_g and its times */
	METRICS_EN1317 = 1u << 3,     /* asi, thiv_kmh, thiv_t_s, phd_g */
	METRICS_DELTA_ERR = 1u << 4,  /* delta_err_g */
	METRICS_ALL = (1u << 5) - 1
};

/* As metrics_compute for the parts in parts only (METRICS_ALL: the
 * same).  A field of a part computed has the same bits as
 * metrics_compute gives it (tests/test_metric_parts.c, every model). */
void metrics_compute_parts(const struct model_inst *mi, const struct trace *tr,
			   const struct target_pulse *tp, unsigned parts,
			   struct metrics *mx);

/* One scalar metric of a result, from the one table in metrics.c: its
 * name (SPEC 4: the result's JSON key, a CSV column, an objective), its
 * unit ("1": a plain number or ratio), a short label and a one-line doc
 * (for `crashpulse models`, GET /api/v1/models and the web page), and
 * where its value lives in struct metrics. */
struct metric_def {
	const char *name;
	const char *unit;
	const char *label;
	const char *doc;
	size_t offset;      /* of a double in struct metrics */
	int named;          /* 1: listed in metric_names; 0: a time or window
			     * bound reported beside one */
	int smooth;         /* 1: smooth in the design factors (a gradient
			     * method may follow it); 0: kinks or jumps */
	double range_lo, range_hi; /* where a value can physically lie
				    * (-INF / INF: unbounded) */
};

/* Every scalar metric, terminated by a NULL name, in the order a result's
 * metrics are built. */
extern const struct metric_def metric_table[];
/* The value of metric d in mx. */
double metric_value(const struct metrics *mx, const struct metric_def *d);

/* The named scalar metrics (what an optimiser may minimise, constrain or
 * report as raw outputs).  NULL-terminated. */
extern const char *const metric_names[];
/* Look up a named scalar metric; 0 ok, -1 unknown name. */
int metric_get(const struct metrics *mx, const char *name, double *out);

/* The physical range of metric name into [*lo, *hi] (unbounded for an
 * unknown name): a response surface predicting outside it is flagged. */
void metric_range(const char *name, double *lo, double *hi);
/* The metric of metric_table named name (a named metric or a time
 * beside one), or NULL. */
const struct metric_def *metric_find(const char *name);
/* The part (enum metrics_part) metric d needs computed; 0 for one of
 * the peaks or the energy account (always computed). */
unsigned metric_part(const struct metric_def *d);

/* A list of metrics asked for (a sweep's or an optimisation's
 * "metrics"): indices into metric_table, in the table's order, each
 * once; n 0 means every metric (the default). */
enum { METRIC_LIST_MAX = 64 };
struct metric_list {
	int n;
	short idx[METRIC_LIST_MAX];
};
/* Add metric_table entry i (kept in table order, once).  0, or -1 when
 * it is already in l. */
int metric_list_add(struct metric_list *l, int i);
/* The metric parts (enum metrics_part) none of l's metrics needs: what
 * a run for l may leave out (0 for the empty list: every part). */
unsigned metric_list_skip(const struct metric_list *l);

/* The smooth column of metric name (0 for an unknown name). */
int metric_smooth(const char *name);

/* Energy put into element k over a run (J): the sum of the rises of its
 * work W = stored + dissipated, sample to sample.  What it gives back is
 * this minus W at the end. */
double metrics_absorbed_j(const struct trace *tr, int k);

#endif
