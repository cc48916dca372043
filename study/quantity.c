/*
 * This file contains the response quantities of one run (quantity.h):
 * the metrics by name, the times of their peaks, peaks and energy shares
 * of one mass or element ("NAME.MASS", "NAME.ELEM"), and the point where
 * the restraint slack is taken up.  Each family is a table row.
 */
#include <math.h>
#include <string.h>
#include "quantity.h"

static int find_name(const char *const *names, int n, const char *s)
{
	for (int i = 0; i < n; i++)
		if (names[i] && strcmp(names[i], s) == 0)
			return i;
	return -1;
}

static int elem_index(const struct model *m, const char *s)
{
	for (int i = 0; i < m->n_elems; i++)
		if (strcmp(m->elems[i].name, s) == 0)
			return i;
	return -1;
}

/* Where the restraint slack is taken up: linear interpolation between
 * the samples around the first crossing. */
static void slack_point(const struct sim *r, double *t_s, double *relv)
{
	const struct trace *tr = &r->tr;
	int io = model_param_index(r->mi.m, "delta_oc"), nm = tr->n_masses;
	double s = io >= 0 ? r->mi.p[io] : 0;

	*t_s = *relv = 0;
	for (int i = 1; i < tr->n; i++) {
		double a = tr->excursion[i - 1], b = tr->excursion[i];
		if (a < s && b >= s) {
			double w = (s - a) / (b - a);
			*t_s = tr->t[i - 1] + w * (tr->t[i] - tr->t[i - 1]);
			double v0 = tr->v[(i - 1) * nm + 1] - tr->v[(i - 1) * nm];
			double v1 = tr->v[i * nm + 1] - tr->v[i * nm];
			*relv = 3.6 * (v0 + w * (v1 - v0));
			return;
		}
	}
}

static double q_vehicle_decel_t(const struct sim *r) { return r->mx.peak_vehicle_decel_t_s; }
static double q_occupant_decel_t(const struct sim *r) { return r->mx.peak_occupant_decel_t_s; }
static double q_deformation_t(const struct sim *r) { return r->mx.max_deformation_t_s; }
static double q_travel_t(const struct sim *r) { return r->mx.max_vehicle_travel_t_s; }
static double q_excursion_t(const struct sim *r) { return r->mx.max_occupant_excursion_t_s; }

static double q_slack_t(const struct sim *r)
{
	double t, relv;
	slack_point(r, &t, &relv);
	return t;
}

static double q_slack_relv(const struct sim *r)
{
	double t, relv;
	slack_point(r, &t, &relv);
	return relv;
}

/* Plain names beyond metric_get's. */
static const struct timed {
	const char *name;
	double (*get)(const struct sim *r);
} timed[] = {
	{"peak_vehicle_decel_t_s", q_vehicle_decel_t},
	{"peak_occupant_decel_t_s", q_occupant_decel_t},
	{"max_deformation_t_s", q_deformation_t},
	{"max_vehicle_travel_t_s", q_travel_t},
	{"max_occupant_excursion_t_s", q_excursion_t},
	{"slack_t_s", q_slack_t},
	{"slack_relv_kmh", q_slack_relv},
};
enum { N_TIMED = sizeof(timed) / sizeof(timed[0]) };

/* Largest sample of mass k's deceleration (g) or element k's force and
 * the time of its first occurrence. */
static void peak_of(const struct trace *tr, int k, int on_mass, double *best,
		    double *at)
{
	int nm = tr->n_masses, ne = tr->n_elems;

	*best = -INFINITY;
	*at = 0;
	for (int i = 0; i < tr->n; i++) {
		double v = on_mass ? -tr->a[i * nm + k] / G_ACCEL : tr->force[i * ne + k];
		if (v > *best) {
			*best = v;
			*at = tr->t[i];
		}
	}
}

static double q_peak_decel(const struct sim *r, int k)
{
	double best, at;
	peak_of(&r->tr, k, 1, &best, &at);
	return best;
}

static double q_peak_decel_t(const struct sim *r, int k)
{
	double best, at;
	peak_of(&r->tr, k, 1, &best, &at);
	return at;
}

static double q_peak_force(const struct sim *r, int k)
{
	double best, at;
	peak_of(&r->tr, k, 0, &best, &at);
	return best;
}

static double q_peak_force_t(const struct sim *r, int k)
{
	double best, at;
	peak_of(&r->tr, k, 0, &best, &at);
	return at;
}

/* Element k's energy in % of the initial kinetic energy: the work done on
 * it (in) and what it holds at the end (stored + dissipated). */
static double energy_pct(const struct sim *r, int k, double *in, double *end)
{
	const struct trace *tr = &r->tr;
	int ne = tr->n_elems;

	*in = metrics_absorbed_j(tr, k);
	*end = tr->n ? tr->stored[(tr->n - 1) * ne + k] +
		       tr->diss[(tr->n - 1) * ne + k] : 0;
	return tr->ke0 > 0 ? 100 / tr->ke0 : 0;
}

static double q_absorbed(const struct sim *r, int k)
{
	double in, end, pct = energy_pct(r, k, &in, &end);
	return pct * in;
}

static double q_recovered(const struct sim *r, int k)
{
	double in, end, pct = energy_pct(r, k, &in, &end);
	return pct * (in - end);
}

static double q_end(const struct sim *r, int k)
{
	double in, end, pct = energy_pct(r, k, &in, &end);
	return pct * end;
}

/* "PREFIX.NAME" quantities: NAME a mass (on_mass) or an element. */
static const struct indexed {
	const char *prefix;
	int on_mass;
	double (*get)(const struct sim *r, int k);
} indexed[] = {
	{"peak_decel_g", 1, q_peak_decel},
	{"peak_decel_t_s", 1, q_peak_decel_t},
	{"peak_force_n", 0, q_peak_force},
	{"peak_force_N", 0, q_peak_force},   /* the old spelling, still read */
	{"peak_force_t_s", 0, q_peak_force_t},
	{"energy_absorbed_pct", 0, q_absorbed},
	{"energy_recovered_pct", 0, q_recovered},
	{"energy_end_pct", 0, q_end},
};
enum { N_INDEXED = sizeof(indexed) / sizeof(indexed[0]) };

static const struct timed *find_timed(const char *name)
{
	for (int i = 0; i < N_TIMED; i++)
		if (strcmp(timed[i].name, name) == 0)
			return &timed[i];
	return NULL;
}

/* The row of a dotted name and the index of its mass or element in m;
 * NULL if either is unknown. */
static const struct indexed *find_indexed(const struct model *m,
					  const char *name, int *k)
{
	const char *dot = strchr(name, '.');
	size_t n = (size_t)(dot - name);

	for (int i = 0; i < N_INDEXED; i++) {
		const struct indexed *q = &indexed[i];
		if (strlen(q->prefix) != n || strncmp(q->prefix, name, n) != 0)
			continue;
		*k = q->on_mass ? find_name(m->mass_names, m->n_masses, dot + 1)
				: elem_index(m, dot + 1);
		return *k >= 0 ? q : NULL;
	}
	return NULL;
}

int quantity_known(const struct model *m, const char *name)
{
	struct metrics mx = {0};
	double x;
	int k;

	if (!strchr(name, '.'))
		return metric_get(&mx, name, &x) == 0 || find_timed(name) != NULL;
	return find_indexed(m, name, &k) != NULL;
}

int quantity_get(const struct sim *r, const char *name, double *out)
{
	int k;

	if (!strchr(name, '.')) {
		if (metric_get(&r->mx, name, out) == 0)
			return 0;
		const struct timed *t = find_timed(name);
		if (!t)
			return -1;
		*out = t->get(r);
		return 0;
	}
	const struct indexed *q = find_indexed(r->mi.m, name, &k);
	if (!q)
		return -1;
	*out = q->get(r, k);
	return 0;
}
