/*
 * This file contains the metrics of SPEC 4: HIC15/HIC36, peaks, deformation,
 * occupant excursion, the energy account, the add-on energy ratio, the
 * error against a target pulse and the AIS3+ risk.
 *
 * Default target pulses (delta_err_g).  The source defines its target as a
 * three-phase pulse and gives only some of its levels: 9 g and 23 g for the
 * later phases at 64 km/h and a 57 g initial peak above 64 km/h over an
 * 85 ms pulse.  We ship one documented shape for every band -- an initial
 * triangular peak (0-15 ms, apex at 7.5 ms), a low ride-down plateau
 * (15-35 ms), a main plateau (40-80 ms, ramps of 5 ms) ending at 85 ms --
 * with these levels (initial peak, plateau 2, plateau 3, g):
 *   < 48 km/h: 35, 6, 15      48-56: 45, 7, 18
 *   56-64:     50, 9, 23      >= 64: 57, 9, 23
 * The >= 64 and 56-64 later levels are the source's; the lower bands are
 * our scaling (peak levels roughly with speed).  Phases for the error sum:
 * [0, 15), [15, 35), [35, 85] ms.  A scenario can supply its own target.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "metrics.h"

void target_pulse_default(double speed_kmh, struct target_pulse *tp)
{
	static const struct { double lo, peak, p2, p3; const char *name; } band[] = {
		{0, 35, 6, 15, "default <48 km/h"},
		{48, 45, 7, 18, "default 48-56 km/h"},
		{56, 50, 9, 23, "default 56-64 km/h"},
		{64, 57, 9, 23, "default >=64 km/h"},
	};
	int b = 0;

	for (int i = 0; i < 4; i++)
		if (speed_kmh >= band[i].lo)
			b = i;
	const double t[] = {0, 7.5, 15, 35, 40, 80, 85};
	const double g[] = {0, band[b].peak, band[b].p2, band[b].p2,
			    band[b].p3, band[b].p3, 0};
	memset(tp, 0, sizeof(*tp));
	snprintf(tp->name, sizeof(tp->name), "%s", band[b].name);
	tp->n = 7;
	for (int i = 0; i < 7; i++) {
		tp->t_s[i] = t[i] * 1e-3;
		tp->decel_g[i] = g[i];
	}
	tp->n_phases = 3;
	tp->phase_s[0] = 0;
	tp->phase_s[1] = 0.015;
	tp->phase_s[2] = 0.035;
	tp->phase_s[3] = 0.085;
}


double ais3_risk(double hic15)
{
	if (!(hic15 > 0))
		return 0;
	double z = (log(hic15) - 7.45231) / 0.73998;
	return 0.5 * erfc(-z / sqrt(2.0));
}

/* The energy account at the end of the run (kinetic, per element stored
 * and dissipated, the balance error) and the add-on energy ratios: the
 * add-on elements' viscous work at peak deformation (sample ipk) and at
 * the end, against the vehicle's initial kinetic energy. */
static void energy_account(const struct model_inst *mi, const struct trace *tr,
			   int ipk, struct metrics *mx)
{
	const struct model *m = mi->m;
	int nm = tr->n_masses, ne = tr->n_elems, last = tr->n - 1;
	double e_end = 0;

	for (int k = 0; k < nm; k++) {
		double v = tr->v[last * nm + k];
		mx->energy_kinetic_end_j += 0.5 * mi->mass[k] * v * v;
	}
	e_end = mx->energy_kinetic_end_j;
	double visc_pk = 0, visc_end = 0;
	for (int k = 0; k < ne; k++) {
		mx->elem[k].stored_j = tr->stored[last * ne + k];
		mx->elem[k].dissipated_j = tr->diss[last * ne + k];
		e_end += mx->elem[k].stored_j + mx->elem[k].dissipated_j;
		if (m->elems[k].addon) {
			visc_pk += tr->visc[ipk * ne + k];
			visc_end += tr->visc[last * ne + k];
		}
	}
	mx->energy_initial_j = tr->ke0;
	mx->energy_balance_error = tr->ke0 > 0 ? (e_end - tr->ke0) / tr->ke0 : 0;
	double mv = 0;
	if (m->vehicle_masses)
		for (const int *k = m->vehicle_masses; *k >= 0; k++)
			mv += mi->mass[*k];
	else
		mv = mi->mass[0];
	double ke_v = 0.5 * mv * mi->v0 * mi->v0;
	if (ke_v > 0) {
		mx->addon_energy_ratio = 100 * visc_pk / ke_v;
		mx->addon_energy_ratio_total = 100 * visc_end / ke_v;
	}
}

/* The target at t, its segment searched from *k on (t non-decreasing
 * between calls: delta_err walks the samples with one cursor). */
static double target_at_cursor(const struct target_pulse *tp, double t, int *k)
{
	if (tp->n == 0 || t < tp->t_s[0] || t > tp->t_s[tp->n - 1])
		return 0;
	if (tp->n == 1)
		return tp->decel_g[0];
	if (*k < 1)
		*k = 1;
	while (*k < tp->n - 1 && t > tp->t_s[*k])
		(*k)++;
	int i = *k;
	double dt = tp->t_s[i] - tp->t_s[i - 1];
	double w = dt > 0 ? (t - tp->t_s[i - 1]) / dt : 1;
	return tp->decel_g[i - 1] + w * (tp->decel_g[i] - tp->decel_g[i - 1]);
}

double target_pulse_at(const struct target_pulse *tp, double t)
{
	int k = 1;      /* a search from the first segment */

	return target_at_cursor(tp, t, &k);
}

/* delta_err_g: the sum over the target's phases of the RMS error of the
 * vehicle pulse (a phase's end sample belongs to the next phase, except
 * for the last).  Samples and phases are both in time order, so one
 * cursor walks each. */
static double delta_err(const struct trace *tr, const struct target_pulse *tp)
{
	int n = tr->n, nm = tr->n_masses, i = 0, k = 1;
	double sum = 0;

	for (int p = 0; p < tp->n_phases; p++) {
		double lo = tp->phase_s[p], hi = tp->phase_s[p + 1], s2 = 0;
		int cnt = 0, last_phase = p == tp->n_phases - 1;
		if (p > 0 && lo < tp->phase_s[p - 1]) {
			i = 0;  /* phases out of order: start over */
			k = 1;
		}
		while (i > 0 && tr->t[i - 1] >= lo)
			i--;
		while (i < n && tr->t[i] < lo)
			i++;
		if (k > 1 && i < n && tr->t[i] < tp->t_s[k - 1])
			k = 1;
		for (; i < n; i++) {
			double t = tr->t[i];
			if (t > hi || (t == hi && !last_phase))
				break;
			double d = -tr->a[i * nm] / G_ACCEL - target_at_cursor(tp, t, &k);
			s2 += d * d;
			cnt++;
		}
		if (cnt)
			sum += sqrt(s2 / cnt);
	}
	return sum;
}

/* Deceleration in g per m/s^2 of acceleration (the factor the peaks
 * have always been scaled with, so their bits stay). */
#define G_TO (-1 / G_ACCEL)

/* The peaks of one pass: both decelerations, crush, excursion, the
 * vehicle's travel and lowest velocity (rebound); *ipk the sample of
 * peak crush.
 * The first sample of a maximum wins, as in a scan with >. */
static void peaks(const struct trace *tr, struct metrics *mx, double *vmin,
		  int *ipk)
{
	int n = tr->n, nm = tr->n_masses;
	double pv = -INFINITY, po = -INFINITY, pd = -INFINITY, pe = -INFINITY;
	double vm = -INFINITY, px = -INFINITY;
	int iv = 0, io = 0, id = 0, ie = 0, ix = 0;

	for (int i = 0; i < n; i++) {
		double av = G_TO * tr->a[i * nm], ao = G_TO * tr->a[i * nm + 1];
		double d = tr->deformation[i], x = tr->excursion[i], v = -tr->v[i * nm];
		iv = av > pv ? i : iv;
		pv = av > pv ? av : pv;
		io = ao > po ? i : io;
		po = ao > po ? ao : po;
		id = d > pd ? i : id;
		pd = d > pd ? d : pd;
		ie = x > pe ? i : ie;
		pe = x > pe ? x : pe;
		double xv = tr->x[i * nm];
		ix = xv > px ? i : ix;
		px = xv > px ? xv : px;
		vm = v > vm ? v : vm;
	}
	mx->peak_vehicle_decel_g = pv;
	mx->peak_vehicle_decel_t_s = n ? tr->t[iv] : 0;
	mx->peak_occupant_decel_g = po;
	mx->peak_occupant_decel_t_s = n ? tr->t[io] : 0;
	mx->max_deformation_m = pd;
	mx->max_deformation_t_s = n ? tr->t[id] : 0;
	mx->max_occupant_excursion_m = pe;
	mx->max_occupant_excursion_t_s = n ? tr->t[ie] : 0;
	mx->max_vehicle_travel_m = px;
	mx->max_vehicle_travel_t_s = n ? tr->t[ix] : 0;
	*vmin = vm;
	*ipk = id;
}

/* The vehicle's deceleration (g) at each sample into av[0..n). */
static void vehicle_decel(const struct trace *tr, double *av)
{
	int n = tr->n, nm = tr->n_masses;

	for (int i = 0; i < n; i++)
		av[i] = -tr->a[i * nm] / G_ACCEL;
}

/* SPEC 13 on the run, the parts asked for: the clips of both
 * decelerations (ao: the occupant's, g), OLC, ASI, THIV and PHD of the
 * vehicle (mass 0). */
static void severity(const struct trace *tr, const double *ao, unsigned parts,
		     struct metrics *mx)
{
	int n = tr->n, nm = tr->n_masses;
	double t_s;
	struct olc o;
	struct en1317 en;

	if (parts & METRICS_CLIP) {
		double *av = xmalloc(sizeof(double) * (size_t)(n ? n : 1));
		vehicle_decel(tr, av);
		mx->vehicle_a3ms_g = clip_compute(tr->t, av, n, 1, CLIP_DURATION_S, &t_s);
		mx->occupant_a3ms_g = clip_compute(tr->t, ao, n, 1, CLIP_DURATION_S, &t_s);
		free(av);
	}
	if (parts & METRICS_OLC) {
		olc_compute(tr->t, tr->v, tr->x, n, nm, &o);
		mx->olc_g = o.value_g;
		mx->olc_t1_s = o.t1_s;
		mx->olc_t2_s = o.t2_s;
	}
	if (parts & METRICS_EN1317) {
		en1317_compute(tr->t, tr->a, tr->v, tr->x, n, nm, &en);
		mx->asi = en.asi;
		mx->thiv_kmh = en.thiv_kmh;
		mx->thiv_t_s = en.thiv_t_s;
		mx->phd_g = en.phd_g;
	}
}

void metrics_compute_parts(const struct model_inst *mi, const struct trace *tr,
			   const struct target_pulse *tp, unsigned parts,
			   struct metrics *mx)
{
	int n = tr->n, nm = tr->n_masses, ipk = 0;
	double abuf[4096], *ao = abuf;

	memset(mx, 0, sizeof(*mx));
	if (parts & (METRICS_HIC | METRICS_CLIP)) {
		/* the occupant's deceleration, g: HIC's and the clip's input */
		if (n > 4096)
			ao = xmalloc(sizeof(double) * (size_t)n);
		for (int i = 0; i < n; i++)
			ao[i] = -tr->a[i * nm + 1] / G_ACCEL;
	}
	if (parts & METRICS_HIC) {
		hic_compute_pair(tr->t, ao, n, &mx->hic15, &mx->hic36);
		mx->ais3_risk = ais3_risk(mx->hic15.value);
	}

	double vmin;
	peaks(tr, mx, &vmin, &ipk);
	mx->rebound_velocity_kmh = vmin > 0 ? vmin * 3.6 : 0;

	severity(tr, ao, parts, mx);
	energy_account(mi, tr, ipk, mx);
	mx->stops_reached = tr->flags_any;
	if (tp && (parts & METRICS_DELTA_ERR))
		mx->delta_err_g = delta_err(tr, tp);
	if (ao != abuf)
		free(ao);
}

void metrics_compute(const struct model_inst *mi, const struct trace *tr,
		     const struct target_pulse *tp, struct metrics *mx)
{
	metrics_compute_parts(mi, tr, tp, METRICS_ALL, mx);
}

/*
 * The one list of scalar metrics: adding a metric is a field in struct
 * metrics, its computation above and one line here.  N(pos, ...) is a
 * named metric at position pos of metric_names (optimisation problems
 * index their raw outputs and order their CSV columns by it: positions
 * never change, a new one takes the next free number); T() a time or
 * window bound reported beside one.  The order of the lines is the order
 * a result's metrics are built in (tables that walk a result's metrics,
 * like a sensitivity table, have their columns in it).
 * R() is an N() that is not smooth in the design (the smooth column of
 * metric_def: a local search on it goes derivative-free, optim/sqp.h):
 * the add-on energy ratios, counted up to the time of peak crush or over
 * the rises of each element's work, have kinks where that time or a
 * stroke limit switches; a time (T) is never smooth.
 * Columns: [pos,] name, field of struct metrics, unit, [range,] label,
 * doc.  The range (N and R) is where a value can physically lie:
 * NONNEG [0, inf), UNIT [0, 1], PCT [0, 100], ANY; a response surface
 * predicting outside it is flagged (study/surrogate.c, robustness.c).
 */
#define METRIC_TABLE(N, R, T)                                               \
	N(0, hic15, hic15.value, "1", NONNEG, "HIC15",                      \
	  "head injury criterion of the occupant over windows up to 15 ms") \
	T(hic15_t1_s, hic15.t1_s, "s", "HIC15 window start",                \
	  "start of the HIC15 window")                                      \
	T(hic15_t2_s, hic15.t2_s, "s", "HIC15 window end",                  \
	  "end of the HIC15 window")                                        \
	N(1, hic36, hic36.value, "1", NONNEG, "HIC36",                      \
	  "head injury criterion of the occupant over windows up to 36 ms") \
	T(hic36_t1_s, hic36.t1_s, "s", "HIC36 window start",                \
	  "start of the HIC36 window")                                      \
	T(hic36_t2_s, hic36.t2_s, "s", "HIC36 window end",                  \
	  "end of the HIC36 window")                                        \
	N(10, ais3_risk, ais3_risk, "1", UNIT, "AIS3+ risk",                \
	  "probability of an AIS3+ head injury from HIC15 (NHTSA lognormal)") \
	N(2, peak_vehicle_decel_g, peak_vehicle_decel_g, "g", NONNEG,       \
	  "peak vehicle decel.", "largest deceleration of the vehicle body") \
	T(peak_vehicle_decel_t_s, peak_vehicle_decel_t_s, "s",              \
	  "peak vehicle decel. time", "time of the peak vehicle deceleration") \
	N(3, peak_occupant_decel_g, peak_occupant_decel_g, "g", NONNEG,     \
	  "peak occupant decel.", "largest deceleration of the occupant")   \
	T(peak_occupant_decel_t_s, peak_occupant_decel_t_s, "s",            \
	  "peak occupant decel. time",                                      \
	  "time of the peak occupant deceleration")                         \
	N(4, max_deformation_m, max_deformation_m, "m", NONNEG, "max deformation", \
	  "largest crush of the vehicle front")                             \
	T(max_deformation_t_s, max_deformation_t_s, "s",                    \
	  "max deformation time", "time of the largest crush")              \
	N(5, max_occupant_excursion_m, max_occupant_excursion_m, "m", NONNEG, \
	  "occupant excursion",                                             \
	  "largest forward travel of the occupant relative to the vehicle") \
	T(max_occupant_excursion_t_s, max_occupant_excursion_t_s, "s",      \
	  "occupant excursion time", "time of the largest occupant travel") \
	N(6, rebound_velocity_kmh, rebound_velocity_kmh, "km/h", NONNEG,    \
	  "rebound velocity", "largest rearward speed of the vehicle")      \
	R(7, addon_energy_ratio, addon_energy_ratio, "%", PCT,              \
	  "add-on energy ratio \u03bcE",                                    \
	  "energy dissipated by the add-on absorbers up to peak crush, of " \
	  "the vehicle's initial kinetic energy")                           \
	R(8, addon_energy_ratio_total, addon_energy_ratio_total, "%", PCT,  \
	  "add-on energy (whole run)",                                      \
	  "energy dissipated by the add-on absorbers over the whole run, "  \
	  "of the vehicle's initial kinetic energy")                        \
	N(9, delta_err_g, delta_err_g, "g", NONNEG, "\u0394Err vs target",  \
	  "sum over the target's phases of the RMS error of the vehicle "   \
	  "pulse against the target pulse")                                 \
	N(11, energy_balance_error, energy_balance_error, "1", ANY,         \
	  "energy balance error",                                           \
	  "(energy accounted for at the end - initial kinetic energy) / "   \
	  "initial kinetic energy")                                         \
	N(12, max_vehicle_travel_m, max_vehicle_travel_m, "m", NONNEG,      \
	  "max vehicle travel",                                             \
	  "largest travel of the vehicle body toward the barrier, x_v: "    \
	  "the whole front's crush, the extended stroke included")          \
	T(max_vehicle_travel_t_s, max_vehicle_travel_t_s, "s",              \
	  "max vehicle travel time", "time of the largest vehicle travel")  \
	N(13, olc_g, olc_g, "g", ANY, "OLC",                                \
	  "occupant load criterion of the vehicle pulse (Euro NCAP): free " \
	  "flight for 65 mm, then constant deceleration over 235 mm to the " \
	  "vehicle's velocity")                                             \
	T(olc_t1_s, olc_t1_s, "s", "OLC free flight end",                   \
	  "end of the OLC occupant's 65 mm free flight")                    \
	T(olc_t2_s, olc_t2_s, "s", "OLC restraint end",                     \
	  "time the OLC occupant reaches the vehicle's velocity")           \
	N(14, occupant_a3ms_g, occupant_a3ms_g, "g", ANY, "occupant 3 ms clip", \
	  "highest occupant deceleration exceeded for a cumulative 3 ms")   \
	N(15, vehicle_a3ms_g, vehicle_a3ms_g, "g", ANY, "vehicle 3 ms clip", \
	  "highest vehicle deceleration exceeded for a cumulative 3 ms")    \
	N(16, asi, asi, "1", ANY, "ASI",                                    \
	  "acceleration severity index (EN 1317-1), longitudinal reading: " \
	  "largest 50 ms mean vehicle deceleration / 12 g")                 \
	N(17, thiv_kmh, thiv_kmh, "km/h", ANY, "THIV",                      \
	  "theoretical head impact velocity (EN 1317-1), longitudinal "     \
	  "reading: relative speed after 0.6 m of free flight")             \
	T(thiv_t_s, thiv_t_s, "s", "THIV time",                             \
	  "time the theoretical head travels 0.6 m")                        \
	R(18, phd_g, phd_g, "g", ANY, "PHD",                                \
	  "post-impact head deceleration (EN 1317-1), longitudinal "        \
	  "reading: largest 10 ms mean vehicle deceleration after THIV")

#define METRIC_RANGE_NONNEG 0, INFINITY
#define METRIC_RANGE_UNIT 0, 1
#define METRIC_RANGE_PCT 0, 100
#define METRIC_RANGE_ANY -INFINITY, INFINITY
/* rng is pasted (##), so it reaches here unexpanded, one argument */
#define METRIC_DEF(name, field, unit, rng, label, doc, named, smooth)      \
	{#name, unit, label, doc, offsetof(struct metrics, field), named, smooth, \
	 METRIC_RANGE_##rng},
#define METRIC_DEF_N(pos, name, field, unit, rng, label, doc)              \
	METRIC_DEF(name, field, unit, rng, label, doc, 1, 1)
#define METRIC_DEF_R(pos, name, field, unit, rng, label, doc)              \
	METRIC_DEF(name, field, unit, rng, label, doc, 1, 0)
#define METRIC_DEF_T(name, field, unit, label, doc)                        \
	METRIC_DEF(name, field, unit, ANY, label, doc, 0, 0)
#define METRIC_NAME_N(pos, name, field, unit, rng, label, doc) [pos] = #name,
#define METRIC_NAME_T(name, field, unit, label, doc)
#define METRIC_COUNT_N(pos, name, field, unit, rng, label, doc) + 1
#define METRIC_COUNT_T(name, field, unit, label, doc)

enum { METRIC_N_NAMED = 0 METRIC_TABLE(METRIC_COUNT_N, METRIC_COUNT_N, METRIC_COUNT_T) };

const struct metric_def metric_table[] = {
	METRIC_TABLE(METRIC_DEF_N, METRIC_DEF_R, METRIC_DEF_T)
	{NULL, NULL, NULL, NULL, 0, 0, 0, 0, 0},
};

/* A position given twice is a compiler warning (-Woverride-init); one
 * left out ends the list early, which tests/test_metrics.c catches. */
const char *const metric_names[METRIC_N_NAMED + 1] = {
	METRIC_TABLE(METRIC_NAME_N, METRIC_NAME_N, METRIC_NAME_T)
	[METRIC_N_NAMED] = NULL,
};

double metric_value(const struct metrics *mx, const struct metric_def *d)
{
	double v;
	/* memcpy: the offset names a double inside *mx, possibly nested */
	memcpy(&v, (const char *)mx + d->offset, sizeof v);
	return v;
}

int metric_get(const struct metrics *mx, const char *name, double *out)
{
	for (const struct metric_def *d = metric_table; d->name; d++) {
		if (d->named && strcmp(d->name, name) == 0) {
			*out = metric_value(mx, d);
			return 0;
		}
	}
	return -1;
}

void metric_range(const char *name, double *lo, double *hi)
{
	const struct metric_def *d = metric_find(name);

	*lo = d ? d->range_lo : -INFINITY;
	*hi = d ? d->range_hi : INFINITY;
}

const struct metric_def *metric_find(const char *name)
{
	for (const struct metric_def *d = metric_table; d->name; d++)
		if (strcmp(d->name, name) == 0)
			return d;
	return NULL;
}

/* Which part a field belongs to, by where it lies in struct metrics. */
#define IN_FIELD(off, f) ((size_t)((off) - offsetof(struct metrics, f)) < \
			  sizeof(((struct metrics *)0)->f))

unsigned metric_part(const struct metric_def *d)
{
	size_t o = d->offset;

	if (IN_FIELD(o, hic15) || IN_FIELD(o, hic36) || IN_FIELD(o, ais3_risk))
		return METRICS_HIC;
	if (IN_FIELD(o, occupant_a3ms_g) || IN_FIELD(o, vehicle_a3ms_g))
		return METRICS_CLIP;
	if (IN_FIELD(o, olc_g) || IN_FIELD(o, olc_t1_s) || IN_FIELD(o, olc_t2_s))
		return METRICS_OLC;
	if (IN_FIELD(o, asi) || IN_FIELD(o, thiv_kmh) || IN_FIELD(o, thiv_t_s) ||
	    IN_FIELD(o, phd_g))
		return METRICS_EN1317;
	if (IN_FIELD(o, delta_err_g))
		return METRICS_DELTA_ERR;
	return 0;
}

int metric_list_add(struct metric_list *l, int i)
{
	int k = 0;

	while (k < l->n && l->idx[k] < i)
		k++;
	if ((k < l->n && l->idx[k] == i) || l->n == METRIC_LIST_MAX)
		return -1;
	memmove(l->idx + k + 1, l->idx + k, sizeof(l->idx[0]) * (size_t)(l->n - k));
	l->idx[k] = (short)i;
	l->n++;
	return 0;
}

unsigned metric_list_skip(const struct metric_list *l)
{
	unsigned need = 0;

	if (l->n == 0)
		return 0;
	for (int k = 0; k < l->n; k++)
		need |= metric_part(&metric_table[l->idx[k]]);
	return METRICS_ALL & ~need;
}

int metric_smooth(const char *name)
{
	for (const struct metric_def *d = metric_table; d->name; d++)
		if (strcmp(d->name, name) == 0)
			return d->smooth;
	return 0;
}

double metrics_absorbed_j(const struct trace *tr, int k)
{
	int ne = tr->n_elems;
	double prev = 0, in = 0;

	for (int i = 0; i < tr->n; i++) {
		double w = tr->stored[i * ne + k] + tr->diss[i * ne + k];
		if (w > prev)
			in += w - prev;
		prev = w;
	}
	return in;
}
