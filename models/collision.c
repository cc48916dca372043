/*
 * This file contains the two-body collision of SPEC 12 (collision.h): the
 * composite model over a subject and its partner, the deformable face,
 * the face presets and the side traces.
 *
 *   side k's model, in the interface frame (barrier at 0):
 *     subject  x_loc = x - z,  v_loc = v - z'
 *     partner  x_loc = z - X,  v_loc = z' - V   (X, V: subject frame)
 *   force on the interface from side k: F_k = -sum m_i a_i(local)
 *   interface  m_I z'' = F_subject - F_other
 *     F_other: the partner's F, the face's, or 0 (a rigid trolley)
 *   trolley body behind a face: m_T x_T'' = F_face
 *   face compression  d = z - x_T (x_T = 0 for the fixed wall)
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "collision.h"

/* The massless interface's solve: the balance F_subject = F_partner
 * holds to IFACE_BALANCE_REL of the forces (+ IFACE_BALANCE_ABS_N);
 * the secant's first probe IFACE_PROBE_REL of the velocity (m/s, + 1);
 * the slope deciding the mode over IFACE_SLOPE_STEP (m/s, relative,
 * + 1); the interface's acceleration over IFACE_RATE_STEP_S. */
#define IFACE_BALANCE_REL 1e-13
#define IFACE_BALANCE_ABS_N 1e-8
#define IFACE_PROBE_REL 1e-7
#define IFACE_SLOPE_STEP 1e-4
#define IFACE_RATE_STEP_S 1e-6
#define IFACE_MAX_ITER 60
/* a switch that lowers the balance's slope by more than this share: a
 * damped member left contact */
#define IFACE_SLOPE_DROP 1e-6
/* the interface is massless while the fronts' damping (the balance's
 * slope) is above this, N s/m: below, the plate is not stiff */
#define IFACE_DAMPING_MIN 2e4
#define IFACE_DAMPING_LEAVE 1e4 /* the plate again below this (a root) */

/* ---- face presets (docs/load_cases.md gives the sources) ---- */

const char *const collision_face_presets[] = {"odb", "mpdb", NULL};
const char *const collision_face_preset_docs[] = {
	"EEVC/ECE R94 offset deformable barrier face, 1-D: the 0.342 MPa "
	"main block over 1.0 m x 0.65 m (222 kN plateau) crushing 0.45 m "
	"with its 0.09 m bumper element, then bottoming; 20 kg",
	"Euro NCAP MPDB progressive face, 1-D: blocks of 0.342 MPa (0.25 m), "
	"progressive 0.342-1.711 MPa (0.45 m) and 1.711 MPa (0.09 m) over "
	"0.568 m x 1.0 m, then bottoming; 30 kg",
	NULL,
};

int collision_face_preset(const char *name, struct collision_face *f)
{
	memset(f, 0, sizeof(*f));
	if (strcmp(name, "odb") == 0) {
		/* 222 kN = 0.342 MPa x 0.65 m^2, reached over 10 mm; plateau
		 * to 0.45 m (main block 0.36 m at 80 % of 0.45 m, plus the
		 * 0.09 m bumper element); bottoming at 10 MN/m */
		static const double d[] = {0.01, 0.45, 0.50};
		static const double F[] = {222e3, 222e3, 722e3};
		f->n = 3;
		memcpy(f->d_m, d, sizeof(d));
		memcpy(f->f_n, F, sizeof(F));
		f->unload_k = 5e7;
		f->mass_kg = 20;
		return 0;
	}
	if (strcmp(name, "mpdb") == 0) {
		/* area 0.568 m^2: 0.342 MPa -> 194 kN, 1.711 MPa -> 972 kN;
		 * the stack crushes block by block, the weakest first: the
		 * front block (0.25 m), the progressive block (0.45 m, taken
		 * linear), the rear block (0.09 m); bottoming at 10 MN/m */
		static const double d[] = {0.01, 0.25, 0.70, 0.79, 0.84};
		static const double F[] = {194e3, 194e3, 972e3, 972e3, 1472e3};
		f->n = 5;
		memcpy(f->d_m, d, sizeof(d));
		memcpy(f->f_n, F, sizeof(F));
		f->unload_k = 5e7;
		f->mass_kg = 30;
		return 0;
	}
	return -1;
}

int collision_face_check(const struct collision_face *f, const char *field,
			 struct err *e)
{
	double prev_d = 0, prev_f = 0, steep = 0;

	if (f->n < 1 || f->n > FACE_MAX_POINTS)
		return err_set(e, ERR_BAD_INPUT, "'%s.force_deflection_n' must have 1 to %d "
			       "points", field, FACE_MAX_POINTS);
	for (int i = 0; i < f->n; i++) {
		if (!isfinite(f->d_m[i]) || !(f->d_m[i] > prev_d) || f->d_m[i] > 10)
			return err_set(e, ERR_BAD_INPUT, "'%s.force_deflection_n[%d]': deflection "
				       "must increase strictly from 0 (m, at most 10)",
				       field, i);
		if (!isfinite(f->f_n[i]) || f->f_n[i] < 0 || f->f_n[i] > 1e9)
			return err_set(e, ERR_BAD_INPUT, "'%s.force_deflection_n[%d]': force must "
				       "be in [0, 1e9] N", field, i);
		steep = fmax(steep, (f->f_n[i] - prev_f) / (f->d_m[i] - prev_d));
		prev_d = f->d_m[i];
		prev_f = f->f_n[i];
	}
	if (!isfinite(f->unload_k) || f->unload_k < steep || f->unload_k > 1e11)
		return err_set(e, ERR_BAD_INPUT, "'%s.unloading_slope_n_per_m' must be in "
			       "[%.6g, 1e11] N/m (at least the curve's steepest "
			       "slope)", field, steep);
	if (!isfinite(f->mass_kg) || f->mass_kg < 0.1 || f->mass_kg > 1e4)
		return err_set(e, ERR_BAD_INPUT, "'%s.mass_kg' must be in [0.1, 1e4] kg", field);
	return 0;
}

/* ---- the face law ---- */

/* The loading curve at d on segment seg (from point seg on; the last
 * point's segment continues with the slope before it). */
static double face_curve(const struct collision *c, int seg, double d)
{
	return c->face_f[seg] + c->face_sl[seg] * (d - c->face_d[seg]);
}

/* The segment whose span holds d. */
static int face_segment(const struct collision *c, double d)
{
	int seg = 0;
	while (seg < c->face_n - 1 && d >= c->face_d[seg + 1])
		seg++;
	return seg;
}

struct face_eval {
	double d, dd, f, stored, pdiss;
};

static void face_eval(const struct collision *c, const struct model_mode *md,
		      double d, double dd, struct face_eval *r)
{
	int mode = md->s[COLLISION_MODE_FACE];
	int seg = md->s[COLLISION_MODE_FACE + 1];
	double h = md->h[COLLISION_MODE_FACE], ku = c->spec.face.unload_k;

	r->d = d;
	r->dd = dd;
	r->f = 0;
	r->pdiss = 0;
	if (mode == ELEM_PL_LOAD) {
		r->f = face_curve(c, seg, d);
		r->pdiss = r->f * dd * (1 - c->face_sl[seg] / ku);
	} else if (mode == ELEM_PL_UNLOAD) {
		r->f = face_curve(c, face_segment(c, h), h) - ku * (h - d);
	} else {
		r->d = h - face_curve(c, face_segment(c, h), h) / ku;
	}
	r->stored = r->f * r->f / (2 * ku);
}

/* ---- the sides in the interface frame ---- */

struct coll_eval {
	double ys[2][MODEL_MAX_STATE];
	double yd[2][MODEL_MAX_STATE];
	struct model_mode md[2];
	double F[2];            /* each side's force on the interface */
	double z, zd;
	double xb, vb;          /* trolley body (or the wall: 0, 0) */
	struct face_eval face;
	double a_iface, a_body;
	double gz;              /* massless interface: the balance's slope */
};

static const struct collision *coll_of(const struct model_inst *mi)
{
	return (const struct collision *)mi->data;
}

static void side_local(const struct collision *c, int k, const double *Y,
		       const struct model_mode *md, double z, double zd,
		       double *y, struct model_mode *lm)
{
	int nm = c->nm[k], m0 = c->mass0[k];

	for (int i = 0; i < nm; i++) {
		double x = Y[2 * (m0 + i)], v = Y[2 * (m0 + i) + 1];
		y[2 * i] = k == 0 ? x - z : z - x;
		y[2 * i + 1] = k == 0 ? v - zd : zd - v;
	}
	for (int j = 0; j < c->nx[k]; j++)
		y[2 * nm + j] = Y[c->x0[k] + j];
	int o = k * COLLISION_MODE_SIDE;
	memcpy(lm->s, md->s + o, sizeof(int) * COLLISION_MODE_SIDE);
	memcpy(lm->h, md->h + o, sizeof(double) * COLLISION_MODE_SIDE);
}

static void iface_state(const struct collision *c, const double *Y, double *z,
			double *zd, double *xb, double *vb)
{
	*z = *zd = *xb = *vb = 0;
	if (c->m_iface >= 0) {
		*z = Y[2 * c->m_iface];
		*zd = Y[2 * c->m_iface + 1];
	}
	if (c->m_body >= 0) {
		*xb = Y[2 * c->m_body];
		*vb = Y[2 * c->m_body + 1];
	}
}

/* Every side's rhs (with powers when pd != NULL) with the interface at
 * (z, zd): the local states and each side's force on the interface. */
static int coll_sides(const struct collision *c, const struct model_mode *md,
		      double t, const double *Y, double z, double zd,
		      struct coll_eval *ev, double *pd, double *pv)
{
	ev->z = z;
	ev->zd = zd;
	for (int k = 0; k < c->n_sides; k++) {
		const struct model_inst *si = c->side[k];
		const struct model *m = si->m;
		int rc;
		side_local(c, k, Y, md, z, zd, ev->ys[k], &ev->md[k]);
		if (pd && m->rhs_power) {
			rc = m->rhs_power(si, &ev->md[k], t, ev->ys[k], ev->yd[k],
					  pd + c->elem0[k], pv + c->elem0[k]);
		} else {
			rc = m->rhs(si, &ev->md[k], t, ev->ys[k], ev->yd[k]);
			if (!rc && pd) {
				struct model_out o;
				m->outputs(si, &ev->md[k], t, ev->ys[k], &o);
				memcpy(pd + c->elem0[k], o.pdiss, sizeof(double) * (size_t)c->ne[k]);
				memcpy(pv + c->elem0[k], o.pvisc, sizeof(double) * (size_t)c->ne[k]);
			}
		}
		if (rc)
			return rc;
		double F = 0;
		for (int i = 0; i < c->nm[k]; i++)
			F -= si->mass[i] * ev->yd[k][2 * i + 1];
		ev->F[k] = F;
	}
	return 0;
}

/* ---- the massless interface (vehicle partner, collision.h) ---- */

/* The balance residual F_subject - F_partner at interface velocity zd,
 * the sides evaluated into ev; nonincreasing in zd (each front's force
 * is monotone in its closing rate). */
static int balance_at(const struct collision *c, const struct model_mode *md,
		      double t, const double *Y, double z, double zd,
		      struct coll_eval *ev, double *g)
{
	int rc = coll_sides(c, md, t, Y, z, zd, ev, NULL, NULL);
	*g = ev->F[0] - ev->F[1];
	return rc;
}

static int balance_done(const struct coll_eval *ev, double g)
{
	return fabs(g) <= IFACE_BALANCE_REL * (fabs(ev->F[0]) + fabs(ev->F[1])) +
			  IFACE_BALANCE_ABS_N;
}

/* The interface velocity at which both fronts' forces balance, from the
 * guess v0 (the state's, which follows it): secant steps kept inside
 * the bracket [lo, hi] (g(lo) > 0 > g(hi)), bisection where a step
 * leaves it, the bracket widened by doubling until it holds the root.
 * ev holds the sides at the answer, *gz the slope dg/dzd (< 0). */
static int iface_solve(const struct collision *c, const struct model_mode *md,
		       double t, const double *Y, double z, double v0,
		       struct coll_eval *ev, double *gz)
{
	double x0 = v0, g0, x1, g1, lo = -INFINITY, hi = INFINITY;
	double step = IFACE_PROBE_REL * (1 + fabs(v0));
	int rc = balance_at(c, md, t, Y, z, x0, ev, &g0);

	*gz = 0;
	if (rc || g0 == 0)
		return rc;
	x1 = x0 + (g0 > 0 ? step : -step);
	for (int it = 0; it < IFACE_MAX_ITER; it++) {
		if ((rc = balance_at(c, md, t, Y, z, x1, ev, &g1)))
			return rc;
		if (g1 != g0)
			*gz = (g1 - g0) / (x1 - x0);
		if (g1 == 0 || balance_done(ev, g1) ||
		    fabs(x1 - x0) <= 4 * DBL_EPSILON * (1 + fabs(x1)))
			return 0;
		if (g1 > 0)
			lo = x1;
		else
			hi = x1;
		double xn = g1 != g0 ? x1 - g1 * (x1 - x0) / (g1 - g0) : NAN;
		if (isfinite(lo) && isfinite(hi)) {
			if (!(xn > lo && xn < hi))
				xn = 0.5 * (lo + hi);
			if (hi - lo <= 1e-15 * (1 + fabs(xn)))
				return 0;
		} else if (!isfinite(xn) || (g1 > 0 ? xn <= x1 : xn >= x1)) {
			xn = x1 + 2 * (x1 - x0); /* widen toward the root */
		}
		x0 = x1;
		g0 = g1;
		x1 = xn;
	}
	return 0;
}

/* The slope dg/dzd of the balance at the state (interface velocity zd)
 * under the modes md, over a finite step: what decides whether the
 * interface is massless (the fronts damped) until the next switch. */
static double balance_slope(const struct collision *c,
			    const struct model_mode *md, double t,
			    const double *Y, double z, double zd)
{
	struct coll_eval ev;
	double ga, gb, dz = IFACE_SLOPE_STEP * (1 + fabs(zd));

	if (balance_at(c, md, t, Y, z, zd, &ev, &ga) ||
	    balance_at(c, md, t, Y, z, zd + dz, &ev, &gb))
		return 0;
	return (gb - ga) / dz;
}

/* The interface's acceleration on the balance (implicit function):
 * zd' = -(dg/dY . Y') / (dg/dzd), the first term over a finite step
 * along the flow Yd at the interface velocity held. */
static double iface_rate(const struct collision *c, const struct model_mode *md,
			 double t, const double *Y, const double *Yd, double zd,
			 double g, double gz)
{
	double Yp[MODEL_MAX_STATE], gp, h = IFACE_RATE_STEP_S;
	struct coll_eval ev;
	int n = c->comp.n_state;

	for (int i = 0; i < n; i++)
		Yp[i] = Y[i] + h * Yd[i];
	if (balance_at(c, md, t + h, Yp, Yp[2 * c->m_iface], zd, &ev, &gp) || gz >= 0)
		return 0;
	return -(gp - g) / (h * gz);
}

static int coll_deriv(const struct collision *c, const struct coll_eval *ev,
		      const double *Y, double *Yd, int n_state);

/* The plate on its slow manifold (a vehicle partner, collision.h): its
 * velocity zd* where the fronts' forces balance, its acceleration a
 * along it (iface_rate), then the velocity at which the forces' excess
 * is the plate's inertia, F_subject - F_partner = m a (one Newton step
 * from zd*, dg/dzd = gz): the plate's fast mode (rate gz / m) is gone,
 * its momentum and energy stay in the accounts.  The sides are
 * evaluated into ev at that velocity (with powers when pd != NULL). */
static int iface_slow(const struct collision *c, const struct model_mode *md,
		      double t, const double *Y, struct coll_eval *ev,
		      double *pd, double *pv)
{
	double Yd[MODEL_MAX_STATE], z = ev->z;
	int rc = iface_solve(c, md, t, Y, z, ev->zd, ev, &ev->gz);

	if (rc)
		return rc;
	ev->a_iface = ev->a_body = 0;
	if ((rc = coll_deriv(c, ev, Y, Yd, c->comp.n_state)))
		return rc;
	double zs = ev->zd, g = ev->F[0] - ev->F[1];
	if (!(ev->gz < 0))
		ev->gz = balance_slope(c, md, t, Y, z, zs);
	double a = iface_rate(c, md, t, Y, Yd, zs, g, ev->gz);
	double dz = ev->gz < 0 ? c->iface_kg * a / ev->gz : 0;
	return coll_sides(c, md, t, Y, z, zs + dz, ev, pd, pv);
}

/* Every side's rhs (with powers when pd != NULL), the face and the
 * interface accelerations; a massless interface's velocity solved from
 * the balance first. */
static int coll_eval(const struct collision *c, const struct model_mode *md,
		     double t, const double *Y, struct coll_eval *ev,
		     double *pd, double *pv)
{
	int rc;

	iface_state(c, Y, &ev->z, &ev->zd, &ev->xb, &ev->vb);
	ev->gz = -1;
	if (md->s[COLLISION_MODE_IFACE]) {
		rc = iface_slow(c, md, t, Y, ev, pd, pv);
	} else {
		rc = coll_sides(c, md, t, Y, ev->z, ev->zd, ev, pd, pv);
	}
	if (rc)
		return rc;
	double f_other = c->n_sides > 1 ? ev->F[1] : 0;
	memset(&ev->face, 0, sizeof(ev->face));
	if (c->e_face >= 0) {
		face_eval(c, md, ev->z - ev->xb, ev->zd - ev->vb, &ev->face);
		f_other = ev->face.f;
		if (pd) {
			pd[c->e_face] = ev->face.pdiss;
			pv[c->e_face] = 0;
		}
	}
	if (pd && c->e_pdef >= 0)
		pd[c->e_pdef] = pv[c->e_pdef] = 0;
	ev->a_iface = c->m_iface >= 0 ? (ev->F[0] - f_other) / c->iface_kg : 0;
	ev->a_body = c->m_body >= 0 ? ev->face.f / c->body_kg : 0;
	return 0;
}

/* The interface's state at Y: a massless interface's velocity solved
 * from the balance (the state's v the guess). */
static void iface_now(const struct collision *c, const struct model_mode *md,
		      double t, const double *Y, double *z, double *zd,
		      double *xb, double *vb)
{
	iface_state(c, Y, z, zd, xb, vb);
	if (md->s[COLLISION_MODE_IFACE]) {
		struct coll_eval ev;
		if (coll_eval(c, md, t, Y, &ev, NULL, NULL) == 0)
			*zd = ev.zd;
	}
}

static int coll_deriv(const struct collision *c, const struct coll_eval *ev,
		      const double *Y, double *Yd, int n_state)
{
	for (int k = 0; k < c->n_sides; k++) {
		int nm = c->nm[k], m0 = c->mass0[k];
		double sg = k == 0 ? 1 : -1;
		for (int i = 0; i < nm; i++) {
			Yd[2 * (m0 + i)] = Y[2 * (m0 + i) + 1];
			Yd[2 * (m0 + i) + 1] = sg * ev->yd[k][2 * i + 1];
		}
		for (int j = 0; j < c->nx[k]; j++)
			Yd[c->x0[k] + j] = ev->yd[k][2 * nm + j];
	}
	if (c->m_iface >= 0) {
		Yd[2 * c->m_iface] = ev->zd;
		Yd[2 * c->m_iface + 1] = ev->a_iface;
	}
	if (c->m_body >= 0) {
		Yd[2 * c->m_body] = Y[2 * c->m_body + 1];
		Yd[2 * c->m_body + 1] = ev->a_body;
	}
	for (int i = 0; i < n_state; i++)
		if (!isfinite(Yd[i]))
			return 1;
	return 0;
}

static int coll_rhs(const struct model_inst *mi, const struct model_mode *md,
		    double t, const double *y, double *ydot)
{
	const struct collision *c = coll_of(mi);
	struct coll_eval ev;
	int rc = coll_eval(c, md, t, y, &ev, NULL, NULL);

	return rc ? rc : coll_deriv(c, &ev, y, ydot, mi->m->n_state);
}

static int coll_rhs_power(const struct model_inst *mi,
			  const struct model_mode *md, double t, const double *y,
			  double *ydot, double *pdiss, double *pvisc)
{
	const struct collision *c = coll_of(mi);
	struct coll_eval ev;
	int rc = coll_eval(c, md, t, y, &ev, pdiss, pvisc);

	return rc ? rc : coll_deriv(c, &ev, y, ydot, mi->m->n_state);
}

static void face_roots(const struct collision *c, const struct model_mode *md,
		       double d, double dd, double *g)
{
	int mode = md->s[COLLISION_MODE_FACE];
	int seg = md->s[COLLISION_MODE_FACE + 1];
	double h = md->h[COLLISION_MODE_FACE], ku = c->spec.face.unload_k;

	if (mode == ELEM_PL_LOAD) {
		g[0] = dd;
		g[1] = seg < c->face_n - 1 ? d - c->face_d[seg + 1] : 1;
	} else if (mode == ELEM_PL_UNLOAD) {
		double fh = face_curve(c, face_segment(c, h), h);
		g[0] = d - h;
		g[1] = fh - ku * (h - d);
	} else {
		double fh = face_curve(c, face_segment(c, h), h);
		g[0] = d - (h - fh / ku);
		g[1] = 1;
	}
}

static void roots_at(const struct collision *c, const struct model_mode *md,
		     double t, const double *y, double *g)
{
	double z, zd, xb, vb, ys[MODEL_MAX_STATE];
	struct model_mode lm;

	iface_now(c, md, t, y, &z, &zd, &xb, &vb);
	for (int k = 0; k < c->n_sides; k++) {
		side_local(c, k, y, md, z, zd, ys, &lm);
		c->side[k]->m->roots(c->side[k], &lm, t, ys, g + c->root0[k]);
	}
	if (c->r_face >= 0)
		face_roots(c, md, z - xb, zd - vb, g + c->r_face);
	/* a massless interface while the fronts' damping holds: it falls
	 * through 0 where the balance degenerates (a damper whose rate
	 * passes 0), and the plate takes over */
	if (c->r_iface >= 0)
		g[c->r_iface] = md->s[COLLISION_MODE_IFACE]
				? -balance_slope(c, md, t, y, z, zd) - IFACE_DAMPING_LEAVE
				: 1;
}

static void coll_roots(const struct model_inst *mi, const struct model_mode *md,
		       double t, const double *y, double *g)
{
	roots_at(coll_of(mi), md, t, y, g);
}

/* After a switch (and at the start): the interface is massless while the
 * balance has a slope (a damped front in contact), at the balance's
 * velocity; otherwise the plate moves on from the velocity zd it had. */
/* Onto the slow manifold at a switch: the plate's velocity jumps to the
 * balance's; the momentum it takes, J = m (zd_new - zd), comes from the
 * masses whose forces move with the interface's velocity (what the fast
 * transient would do), each in proportion to that dependence (share;
 * at the start the plate simply starts there: an initial condition). */
static void iface_jump(const struct collision *c, const struct model_mode *md,
		       double t, double *y, int share)
{
	struct coll_eval ea, eb;
	int iv = 2 * c->m_iface + 1;

	if (coll_eval(c, md, t, y, &ea, NULL, NULL))
		return;
	double zn = ea.zd, J = c->iface_kg * (zn - y[iv]);
	double dz = IFACE_SLOPE_STEP * (1 + fabs(zn)), S[2][MODEL_MAX_MASSES], St = 0;
	if (coll_sides(c, md, t, y, ea.z, zn, &ea, NULL, NULL) ||
	    coll_sides(c, md, t, y, ea.z, zn + dz, &eb, NULL, NULL))
		return;
	for (int k = 0; k < c->n_sides; k++)
		for (int i = 0; i < c->nm[k]; i++) {
			double sg = k == 0 ? 1 : -1, m = c->side[k]->mass[i];
			S[k][i] = sg * m * (eb.yd[k][2 * i + 1] - ea.yd[k][2 * i + 1]);
			St += S[k][i];
		}
	y[iv] = zn;
	if (!share || !(fabs(St) > 0))
		return;
	for (int k = 0; k < c->n_sides; k++)
		for (int i = 0; i < c->nm[k]; i++)
			y[2 * (c->mass0[k] + i) + 1] -= J * S[k][i] / St /
							c->side[k]->mass[i];
}

/* The interface made massless at a switch only where that contradicts
 * no switch: a switching function that changes sign between the plate
 * (at its velocity) and the slow manifold means a front whose balance
 * needs it to pull (a damper meeting a front that already carries the
 * load) - a complementarity the plate's inertia settles, so the plate
 * stays until the next switch.  md's interface mode is 0 on entry. */
static void iface_try(const struct collision *c, struct model_mode *md,
		      double t, double *y, int start)
{
	double ga[MODEL_MAX_ROOTS], gb[MODEL_MAX_ROOTS], yt[MODEL_MAX_STATE];
	int n = c->comp.n_state, nr = c->comp.n_roots;

	roots_at(c, md, t, y, ga);
	memcpy(yt, y, sizeof(double) * (size_t)n);
	md->s[COLLISION_MODE_IFACE] = 1;
	iface_jump(c, md, t, yt, !start);
	roots_at(c, md, t, yt, gb);
	/* at the start the plate already has the balance's velocity and the
	 * fronts' switching functions are 0 to rounding */
	for (int i = 0; i < nr && !start; i++)
		if ((ga[i] > 0 && gb[i] < 0) || (ga[i] < 0 && gb[i] > 0) ||
		    !isfinite(gb[i])) {
			md->s[COLLISION_MODE_IFACE] = 0;
			return;
		}
	memcpy(y, yt, sizeof(double) * (size_t)n);
}

static void iface_switch(const struct collision *c, const struct model_mode *old,
			 struct model_mode *md, double t, double *y, double zd)
{
	if (!c->massless || md->s[COLLISION_MODE_IFACE + 1])
		return;
	double z = y[2 * c->m_iface];
	double b = -balance_slope(c, md, t, y, z, zd);
	/* a damped member left contact while another stays: which others
	 * let go with it (they reach 0 together through the balance) is a
	 * complementarity the plate's inertia settles - the plate from here
	 * on */
	if (old && md->s[COLLISION_MODE_IFACE] && b > 0 &&
	    b < -balance_slope(c, old, t, y, z, zd) * (1 - IFACE_SLOPE_DROP)) {
		md->s[COLLISION_MODE_IFACE] = 0;
		md->s[COLLISION_MODE_IFACE + 1] = 1;
		return;
	}
	md->s[COLLISION_MODE_IFACE] = 0;
	if (b > IFACE_DAMPING_MIN)
		iface_try(c, md, t, y, old == NULL);
}

static void coll_on_root(const struct model_inst *mi, struct model_mode *md,
			 double t, double *y, const int *found)
{
	const struct collision *c = coll_of(mi);
	double z, zd, xb, vb, ys[MODEL_MAX_STATE];
	struct model_mode lm;

	struct model_mode old = *md;
	iface_now(c, md, t, y, &z, &zd, &xb, &vb);
	for (int k = 0; k < c->n_sides; k++) {
		int any = 0;
		for (int i = 0; i < c->nr[k]; i++)
			any |= found[c->root0[k] + i] != 0;
		if (!any)
			continue;
		side_local(c, k, y, md, z, zd, ys, &lm);
		c->side[k]->m->on_root(c->side[k], &lm, t, ys, found + c->root0[k]);
		int o = k * COLLISION_MODE_SIDE;
		memcpy(md->s + o, lm.s, sizeof(int) * COLLISION_MODE_SIDE);
		memcpy(md->h + o, lm.h, sizeof(double) * COLLISION_MODE_SIDE);
		/* a side re-initialises only its own further states */
		for (int j = 0; j < c->nx[k]; j++)
			y[c->x0[k] + j] = ys[2 * c->nm[k] + j];
	}
	iface_switch(c, &old, md, t, y, zd);
	if (c->r_face >= 0) {
		const int *f = found + c->r_face;
		int *mode = &md->s[COLLISION_MODE_FACE];
		int *seg = &md->s[COLLISION_MODE_FACE + 1];
		double *h = &md->h[COLLISION_MODE_FACE], d = z - xb;
		if (*mode == ELEM_PL_LOAD && f[0] < 0) {
			*mode = ELEM_PL_UNLOAD;
			*h = d;
		} else if (*mode == ELEM_PL_LOAD && f[1] > 0) {
			(*seg)++;
		} else if (*mode == ELEM_PL_UNLOAD && f[0] > 0) {
			*mode = ELEM_PL_LOAD;
			*seg = face_segment(c, *h);
		} else if (*mode == ELEM_PL_UNLOAD && f[1] < 0) {
			*mode = ELEM_PL_SLACK;
		} else if (*mode == ELEM_PL_SLACK && f[0] > 0) {
			*mode = ELEM_PL_UNLOAD;
		}
	}
}

static void coll_outputs(const struct model_inst *mi,
			 const struct model_mode *md, double t, const double *y,
			 struct model_out *o)
{
	const struct collision *c = coll_of(mi);
	struct coll_eval ev;

	memset(o, 0, sizeof(*o));
	iface_now(c, md, t, y, &ev.z, &ev.zd, &ev.xb, &ev.vb);
	for (int k = 0; k < c->n_sides; k++) {
		const struct model_inst *si = c->side[k];
		struct model_out so;
		side_local(c, k, y, md, ev.z, ev.zd, ev.ys[k], &ev.md[k]);
		si->m->outputs(si, &ev.md[k], t, ev.ys[k], &so);
		double sg = k == 0 ? 1 : -1, F = 0;
		for (int i = 0; i < c->nm[k]; i++) {
			o->acc[c->mass0[k] + i] = sg * so.acc[i];
			F -= si->mass[i] * so.acc[i];
		}
		ev.F[k] = F;
		int e0 = c->elem0[k];
		for (int i = 0; i < c->ne[k]; i++) {
			o->force[e0 + i] = so.force[i];
			o->stroke[e0 + i] = so.stroke[i];
			o->stored[e0 + i] = so.stored[i];
			o->pdiss[e0 + i] = so.pdiss[i];
			o->pvisc[e0 + i] = so.pvisc[i];
		}
		if (k == 0) {
			o->deformation = so.deformation;
			o->excursion = so.excursion;
			o->flags |= so.flags;
		} else {
			o->flags |= so.flags << c->nfl[0];
			o->stroke[c->e_pdef] = so.deformation;
		}
	}
	double f_other = c->n_sides > 1 ? ev.F[1] : 0;
	if (c->e_face >= 0) {
		face_eval(c, md, ev.z - ev.xb, ev.zd - ev.vb, &ev.face);
		f_other = ev.face.f;
		o->force[c->e_face] = ev.face.f;
		o->stroke[c->e_face] = ev.face.d;
		o->stored[c->e_face] = ev.face.stored;
		o->pdiss[c->e_face] = ev.face.pdiss;
	}
	if (c->m_iface >= 0)
		o->acc[c->m_iface] = (ev.F[0] - f_other) / c->iface_kg;
	if (c->m_body >= 0)
		o->acc[c->m_body] = ev.face.f / c->body_kg;
}

/* The force each side puts on the interface at the start, the interface
 * at (z, zd), each side's own initial state. */
static void probe_forces(const struct collision *c, const double *Y,
			 const struct model_mode *md, double z, double zd,
			 double *F)
{
	for (int k = 0; k < c->n_sides; k++) {
		double ys[MODEL_MAX_STATE], yd[MODEL_MAX_STATE];
		struct model_mode lm;
		const struct model_inst *si = c->side[k];
		side_local(c, k, Y, md, z, zd, ys, &lm);
		F[k] = 0;
		if (si->m->rhs(si, &lm, 0, ys, yd))
			continue;
		for (int i = 0; i < c->nm[k]; i++)
			F[k] -= si->mass[i] * yd[2 * i + 1];
	}
}

/* The initial velocity of a vehicle-to-vehicle contact plate: the one a
 * massless interface would have, so the plate starts without a jolt.
 * With damping on either front the forces at first contact balance at
 * one plate velocity (each side's force is monotone in it): bisection.
 * With no damping (both forces 0 at contact) the plate moves as two
 * springs in series divide the closure: the stiffness-weighted mean of
 * the fronts' velocities. */
static double plate_velocity(const struct collision *c, const double *Y,
			     const struct model_mode *md)
{
	double vs = Y[2 * c->mass0[0] + 1], vp = Y[2 * c->mass0[1] + 1];
	double F[2], lo = vp, hi = vs;

	probe_forces(c, Y, md, 0, lo, F);
	double glo = F[0] - F[1];
	probe_forces(c, Y, md, 0, hi, F);
	double ghi = F[0] - F[1];
	if (glo != 0 || ghi != 0) {
		for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + fabs(hi)); it++) {
			double mid = 0.5 * (lo + hi);
			probe_forces(c, Y, md, 0, mid, F);
			double g = F[0] - F[1];
			if (g == 0)
				return mid;
			if (g > 0)
				lo = mid;
			else
				hi = mid;
		}
		return 0.5 * (lo + hi);
	}
	const double eps = 1e-4;
	double ks, kp;
	probe_forces(c, Y, md, -eps, vs, F);
	ks = F[0] / eps;
	probe_forces(c, Y, md, eps, vp, F);
	kp = F[1] / eps;
	if (!(ks + kp > 0))
		return 0.5 * (vs + vp);
	return (ks * vs + kp * vp) / (ks + kp);
}

/* Both sides declare their front members (model_elem.barrier): the
 * slow manifold is for fronts whose contact is theirs (a kamal vehicle's
 * members declare none - its many switches cost the balance's probes
 * more than the plate, measured - and keeps the plate). */
static int fronts_declared(const struct collision *c)
{
	for (int k = 0; k < c->n_sides; k++) {
		int nb = 0;
		for (int e = 0; e < c->side[k]->m->n_elems; e++)
			nb += c->side[k]->m->elems[e].barrier;
		if (!nb)
			return 0;
	}
	return 1;
}

static int coll_init(struct model_inst *mi, double *y, struct model_mode *md)
{
	struct collision *c = (struct collision *)mi->data;

	memset(md, 0, sizeof(*md));
	for (int k = 0; k < c->n_sides; k++) {
		struct model_inst *si = c->side[k];
		double ys[MODEL_MAX_STATE + 2 * MODEL_MAX_ELEMS] = {0};
		struct model_mode lm;
		memset(&lm, 0, sizeof(lm));
		si->why[0] = 0;
		if (si->m->init(si, ys, &lm)) {
			snprintf(mi->why, sizeof(mi->why), "%s%.150s",
				 k ? "partner: " : "",
				 si->why[0] ? si->why : "parameters rejected by the model");
			return -1;
		}
		double sg = k == 0 ? 1 : -1;
		for (int i = 0; i < c->nm[k]; i++) {
			mi->mass[c->mass0[k] + i] = si->mass[i];
			y[2 * (c->mass0[k] + i)] = sg * ys[2 * i];
			y[2 * (c->mass0[k] + i) + 1] = sg * ys[2 * i + 1];
		}
		for (int j = 0; j < c->nx[k]; j++)
			y[c->x0[k] + j] = ys[2 * c->nm[k] + j];
		int o = k * COLLISION_MODE_SIDE;
		memcpy(md->s + o, lm.s, sizeof(int) * COLLISION_MODE_SIDE);
		memcpy(md->h + o, lm.h, sizeof(double) * COLLISION_MODE_SIDE);
	}
	double vp = -c->spec.partner_speed_kmh / 3.6;
	if (c->m_iface >= 0) {
		mi->mass[c->m_iface] = c->iface_kg;
		y[2 * c->m_iface] = 0;
		y[2 * c->m_iface + 1] = c->spec.type == COLLISION_VEHICLE
					? plate_velocity(c, y, md)
					: c->spec.type == COLLISION_MOVING_BARRIER ? vp : 0;
	}
	/* a vehicle partner: the interface massless (its velocity the
	 * balance's) from the start if a front is damped there and no plate
	 * mass was asked for; then it weighs nothing in the accounts */
	c->massless = c->spec.type == COLLISION_VEHICLE &&
		      !(c->spec.interface_mass_kg > 0) && fronts_declared(c) &&
		      c->n_init++ == 0;
	md->s[COLLISION_MODE_IFACE] = 0;
	if (c->massless)
		iface_switch(c, NULL, md, 0, y, y[2 * c->m_iface + 1]);
	if (c->m_body >= 0) {
		mi->mass[c->m_body] = c->body_kg;
		y[2 * c->m_body] = 0;
		y[2 * c->m_body + 1] = vp;
	}
	md->s[COLLISION_MODE_FACE] = ELEM_PL_LOAD;
	md->s[COLLISION_MODE_FACE + 1] = 0;
	md->h[COLLISION_MODE_FACE] = 0;
	return 0;
}

static int name_into(struct collision *c, int *slot, const char *pre,
		     const char *name)
{
	int i = (*slot)++;
	snprintf(c->names[i], sizeof(c->names[i]), "%s%s", pre, name);
	return i;
}

/* The spec's own checks (the sides are the models'): 0 / -1 with e set. */
static int prepare_check(const struct collision_spec *spec,
			 const struct model_inst *partner, struct err *e)
{
	int has_face = spec->face.n > 0;

	if (spec->type == COLLISION_VEHICLE) {
		if (!partner)
			return err_set(e, ERR_BAD_INPUT, "'load_case.partner' is required");
	} else if (spec->type == COLLISION_MOVING_BARRIER) {
		if (!(spec->trolley_mass_kg > 0) ||
		    spec->trolley_mass_kg > COLLISION_MAX_TROLLEY_KG)
			return err_set(e, ERR_BAD_INPUT, "'load_case.mass_kg' must be in "
				       "(0, 1e8] kg");
	} else if (spec->type != COLLISION_DEFORMABLE_BARRIER) {
		return err_set(e, ERR_BAD_INPUT, "'load_case.type' must be moving_barrier, "
			       "deformable_barrier or vehicle");
	}
	if (!isfinite(spec->partner_speed_kmh) || spec->partner_speed_kmh < 0 ||
	    spec->partner_speed_kmh > 300)
		return err_set(e, ERR_BAD_INPUT, "'load_case.speed_kmh' must be in [0, 300]");
	if (spec->type == COLLISION_DEFORMABLE_BARRIER && spec->partner_speed_kmh != 0)
		return err_set(e, ERR_BAD_INPUT, "'load_case.speed_kmh' must be 0 for a "
			       "fixed deformable barrier");
	if (spec->type == COLLISION_DEFORMABLE_BARRIER && !has_face)
		return err_set(e, ERR_BAD_INPUT, "'load_case.face' is required for a "
			       "deformable barrier");
	if (spec->type == COLLISION_VEHICLE && has_face)
		return err_set(e, ERR_BAD_INPUT, "'load_case.face' is not allowed for a "
			       "vehicle partner");
	if (has_face) {
		if (collision_face_check(&spec->face, "load_case.face", e))
			return -1;
		if (spec->type == COLLISION_MOVING_BARRIER &&
		    spec->face.mass_kg >= 0.5 * spec->trolley_mass_kg)
			return err_set(e, ERR_BAD_INPUT, "'load_case.face.mass_kg' must be "
				       "below half the trolley's mass");
	}
	if (spec->type == COLLISION_VEHICLE &&
	    (spec->interface_mass_kg < 0 || spec->interface_mass_kg > 100 ||
	     !isfinite(spec->interface_mass_kg)))
		return err_set(e, ERR_BAD_INPUT, "'load_case.interface_mass_kg' must be in "
			       "[0, 100] kg");
	return 0;
}

/* The composite's sizes, filled in as its layout is laid out. */
struct prep_sizes {
	int nmass, nel, nroot, nflag, nstate;
};

/* Each side's masses, elements, roots and flags, then the interface (and
 * the trolley body, the face) after them, then each side's extra states:
 * the offsets into c and the totals into z. */
static void prepare_layout(struct collision *c, struct prep_sizes *z)
{
	const struct collision_spec *spec = &c->spec;
	int has_face = spec->face.n > 0;

	memset(z, 0, sizeof(*z));
	for (int k = 0; k < c->n_sides; k++) {
		const struct model *m = c->side[k]->m;
		c->nm[k] = m->n_masses;
		c->nx[k] = m->n_state - 2 * m->n_masses;
		c->ne[k] = m->n_elems;
		c->nr[k] = m->n_roots;
		c->nfl[k] = m->n_flags;
		c->mass0[k] = z->nmass;
		z->nmass += m->n_masses;
		c->elem0[k] = z->nel;
		z->nel += m->n_elems;
		c->root0[k] = z->nroot;
		z->nroot += m->n_roots;
		z->nflag += m->n_flags;
	}
	if (spec->type == COLLISION_VEHICLE) {
		/* the partner's crush, carried as a stroke (no force, no
		 * energy) so its deformation reaches the trace */
		c->e_pdef = z->nel++;
		c->m_iface = z->nmass++;
		c->r_iface = z->nroot++;
		c->iface_kg = spec->interface_mass_kg > 0 ? spec->interface_mass_kg
				: COLLISION_INTERFACE_KG;
	} else if (spec->type == COLLISION_MOVING_BARRIER && !has_face) {
		c->m_iface = z->nmass++;
		c->iface_kg = spec->trolley_mass_kg;
	} else {
		c->m_iface = z->nmass++;
		c->iface_kg = spec->face.mass_kg;
		if (spec->type == COLLISION_MOVING_BARRIER) {
			c->m_body = z->nmass++;
			c->body_kg = spec->trolley_mass_kg - spec->face.mass_kg;
		}
		c->e_face = z->nel++;
		c->r_face = z->nroot;
		z->nroot += 2;
	}
	z->nstate = 2 * z->nmass;
	for (int k = 0; k < c->n_sides; k++) {
		c->x0[k] = z->nstate;
		z->nstate += c->nx[k];
	}
}

/* The face's curve from (0, 0), with each segment's slope (the last
 * continued past its end). */
static void prepare_face(struct collision *c)
{
	const struct collision_face *f = &c->spec.face;

	c->face_n = f->n + 1;
	c->face_d[0] = c->face_f[0] = 0;
	for (int i = 0; i < f->n; i++) {
		c->face_d[i + 1] = f->d_m[i];
		c->face_f[i + 1] = f->f_n[i];
	}
	for (int i = 0; i + 1 < c->face_n; i++)
		c->face_sl[i] = (c->face_f[i + 1] - c->face_f[i]) /
				(c->face_d[i + 1] - c->face_d[i]);
	c->face_sl[c->face_n - 1] = c->face_sl[c->face_n - 2];
}

/* The names (the partner's prefixed "partner_"), the elements' table, and
 * the subject's vehicle masses as the add-on ratio's base. */
static void prepare_names(struct collision *c)
{
	int slot = 0, nv = 0, has_face = c->spec.face.n > 0;

	for (int k = 0; k < c->n_sides; k++) {
		const struct model *m = c->side[k]->m;
		const char *pre = k ? "partner_" : "";
		for (int i = 0; i < m->n_elems; i++) {
			struct model_elem *el = &c->elems[c->elem0[k] + i];
			*el = m->elems[i];
			el->name = c->names[name_into(c, &slot, pre, m->elems[i].name)];
			/* the barrier is the moving interface: the fixed-wall
			 * checks of validity.c do not apply in this frame */
			el->barrier = 0;
			if (k)
				el->addon = 0;
		}
		for (int i = 0; i < m->n_masses; i++)
			c->mass_names[c->mass0[k] + i] =
				c->names[name_into(c, &slot, pre, m->mass_names[i])];
		for (int i = 0; i < m->n_flags; i++)
			c->flag_names[(k ? c->nfl[0] : 0) + i] =
				c->names[name_into(c, &slot, pre, m->flag_names[i])];
	}
	if (c->e_pdef >= 0)
		c->elems[c->e_pdef] = (struct model_elem){
			"partner_deformation", "the partner's structural crush "
			"(a record, no force)", 0, 0, NULL, NULL};
	if (c->e_face >= 0)
		c->elems[c->e_face] = (struct model_elem){
			"face", "deformable barrier face (plastic)", 0, 0, NULL, NULL};
	c->mass_names[c->m_iface] = c->spec.type == COLLISION_VEHICLE
				    ? "contact_plate"
				    : has_face ? "face_plate" : "trolley";
	if (c->m_body >= 0)
		c->mass_names[c->m_body] = "trolley";
	const struct model *sm = c->side[0]->m;
	if (sm->vehicle_masses)
		for (const int *k = sm->vehicle_masses; *k >= 0; k++)
			c->vehicle_masses[nv++] = *k;
	else
		c->vehicle_masses[nv++] = 0;
	c->vehicle_masses[nv] = -1;
}

/* The composite's model entry over the layout z. */
static void prepare_model(struct collision *c, const struct prep_sizes *z)
{
	struct model *cm = &c->comp;

	cm->id = "collision";
	cm->title = "Two-body collision (SPEC 12)";
	cm->doc = "subject and partner meeting at a contact interface";
	cm->version = "collision-1";
	cm->n_masses = z->nmass;
	cm->mass_names = c->mass_names;
	cm->n_state = z->nstate;
	cm->n_elems = z->nel;
	cm->elems = c->elems;
	cm->n_roots = z->nroot;
	cm->n_flags = z->nflag;
	cm->flag_names = c->flag_names;
	cm->vehicle_masses = c->vehicle_masses;
	cm->vehicle_mass_params = NULL;
	/* the finer DP5 settings of either side hold for the whole */
	for (int k = 0; k < c->n_sides; k++) {
		const struct model *m = c->side[k]->m;
		if (m->dopri_tol_factor > 0 &&
		    (cm->dopri_tol_factor == 0 || m->dopri_tol_factor < cm->dopri_tol_factor))
			cm->dopri_tol_factor = m->dopri_tol_factor;
		if (m->dopri_max_step_s > 0 &&
		    (cm->dopri_max_step_s == 0 || m->dopri_max_step_s < cm->dopri_max_step_s))
			cm->dopri_max_step_s = m->dopri_max_step_s;
	}
	cm->init = coll_init;
	cm->rhs = coll_rhs;
	cm->rhs_power = coll_rhs_power;
	cm->roots = coll_roots;
	cm->on_root = coll_on_root;
	cm->outputs = coll_outputs;
	cm->record = NULL;
}

int collision_prepare(struct collision *c, const struct collision_spec *spec,
		      struct model_inst *subject, struct model_inst *partner,
		      struct model_inst *mi, struct err *e)
{
	struct prep_sizes z;

	memset(c, 0, sizeof(*c));
	c->spec = *spec;
	c->side[0] = subject;
	c->n_sides = 1;
	c->m_iface = c->m_body = c->e_face = c->r_face = c->e_pdef = -1;
	c->r_iface = -1;
	if (prepare_check(spec, partner, e))
		return -1;
	if (spec->type == COLLISION_VEHICLE) {
		c->side[1] = partner;
		c->n_sides = 2;
	}
	prepare_layout(c, &z);
	if (z.nmass > MODEL_MAX_MASSES || z.nstate > MODEL_MAX_STATE ||
	    z.nel > MODEL_MAX_ELEMS || z.nroot > MODEL_MAX_ROOTS ||
	    z.nflag > 2 * MODEL_MAX_FLAGS || z.nflag > 32)
		return err_set(e, ERR_BAD_INPUT, "'load_case': %s against %s is larger than "
			       "a collision can hold (%d masses, %d states, %d "
			       "elements, %d roots)", subject->m->id,
			       partner ? partner->m->id : "this barrier", z.nmass,
			       z.nstate, z.nel, z.nroot);
	if (spec->face.n > 0)
		prepare_face(c);
	prepare_names(c);
	prepare_model(c, &z);

	memset(mi, 0, offsetof(struct model_inst, priv));
	mi->m = &c->comp;
	mi->v0 = subject->v0;
	mi->scale_b = 1;
	mi->data = c;
	return 0;
}

double collision_momentum(const struct collision *c, const struct trace *tr,
			  int i)
{
	double p = 0;
	int nm = tr->n_masses;

	for (int k = 0; k < c->n_sides; k++)
		for (int j = 0; j < c->nm[k]; j++)
			p += c->side[k]->mass[j] * tr->v[i * nm + c->mass0[k] + j];
	if (c->m_iface >= 0)
		p += c->iface_kg * tr->v[i * nm + c->m_iface];
	if (c->m_body >= 0)
		p += c->body_kg * tr->v[i * nm + c->m_body];
	return p;
}

void collision_side_trace(const struct collision *c, const struct trace *tr,
			  int side, struct trace *out)
{
	const struct model_inst *si = c->side[side];
	int n = tr->n, nm = tr->n_masses, ne = tr->n_elems;
	int snm = c->nm[side], sne = c->ne[side];
	int m0 = c->mass0[side], e0 = c->elem0[side];
	double sg = side == 0 ? 1 : -1;

	trace_release(out);
	trace_reserve(out, n, snm, sne);
	out->n = n;
	out->flags_any = 0;
	unsigned fmask = c->nfl[side] >= 32 ? ~0u : (1u << c->nfl[side]) - 1;
	int fsh = side ? c->nfl[0] : 0;
	for (int i = 0; i < n; i++) {
		out->t[i] = tr->t[i];
		for (int k = 0; k < snm; k++) {
			out->x[i * snm + k] = sg * tr->x[i * nm + m0 + k];
			out->v[i * snm + k] = sg * tr->v[i * nm + m0 + k];
			out->a[i * snm + k] = sg * tr->a[i * nm + m0 + k];
		}
		for (int k = 0; k < sne; k++) {
			out->force[i * sne + k] = tr->force[i * ne + e0 + k];
			out->stroke[i * sne + k] = tr->stroke[i * ne + e0 + k];
			out->stored[i * sne + k] = tr->stored[i * ne + e0 + k];
			out->diss[i * sne + k] = tr->diss[i * ne + e0 + k];
			out->visc[i * sne + k] = tr->visc[i * ne + e0 + k];
		}
		out->flags[i] = (tr->flags[i] >> fsh) & fmask;
		out->flags_any |= out->flags[i];
	}
	/* the partner's crush rides as the stroke of its record element;
	 * its excursion is x_o - x_v (mass 1 from mass 0) in its frame */
	for (int i = 0; i < n; i++) {
		if (side == 0) {
			out->deformation[i] = tr->deformation[i];
			out->excursion[i] = tr->excursion[i];
		} else {
			out->deformation[i] = tr->stroke[i * ne + c->e_pdef];
			out->excursion[i] = out->x[i * snm + 1] - out->x[i * snm + 0];
		}
	}
	out->ke0 = 0;
	for (int k = 0; k < snm; k++)
		out->ke0 += 0.5 * si->mass[k] * out->v[k] * out->v[k];
	out->steps = tr->steps;
	out->rhs_evals = tr->rhs_evals;
	out->switches = tr->switches;
	out->wall_s = tr->wall_s;
	out->rtol = tr->rtol;
	out->atol = tr->atol;
	out->method = tr->method;
	out->fallback = tr->fallback;
}

/* Centre-of-mass velocity and mass of composite masses [k0, k0 + n) at
 * sample i, weights w. */
static double cm_vel(const double *mass, const struct trace *tr, int k0, int n,
		     int i, double *mtot)
{
	double p = 0, m = 0;
	for (int k = 0; k < n; k++) {
		p += mass[k] * tr->v[i * tr->n_masses + k0 + k];
		m += mass[k];
	}
	*mtot = m;
	return m > 0 ? p / m : 0;
}

static double side_energy(const struct trace *tr, int e0, int ne)
{
	int last = tr->n - 1;
	double w = 0;
	for (int k = 0; k < ne; k++)
		w += tr->stored[last * tr->n_elems + e0 + k] +
		     tr->diss[last * tr->n_elems + e0 + k];
	return w;
}

void collision_summary_wall(const struct model_inst *mi, const struct trace *tr,
			    struct collision_summary *s)
{
	double m, v1, v0;

	memset(s, 0, sizeof(*s));
	v0 = cm_vel(mi->mass, tr, 0, mi->m->n_masses, 0, &m);
	v1 = cm_vel(mi->mass, tr, 0, mi->m->n_masses, tr->n - 1, &m);
	s->closing_speed_kmh = 3.6 * v0;
	s->final_velocity_kmh[0] = 3.6 * v1;
	s->delta_v_kmh[0] = 3.6 * fabs(v1 - v0);
	s->energy_absorbed_j[0] = side_energy(tr, 0, mi->m->n_elems);
	s->restitution = v0 != 0 ? -v1 / v0 : 0;
	s->ees_kmh[0] = 3.6 * sqrt(2 * fmax(s->energy_absorbed_j[0], 0) / m);
}

void collision_summarize(const struct collision *c, const struct trace *tr,
			 struct collision_summary *s)
{
	double m0, mp = 0, vs0, vs1, vp0 = 0, vp1 = 0;
	int last = tr->n - 1;

	memset(s, 0, sizeof(*s));
	vs0 = cm_vel(c->side[0]->mass, tr, c->mass0[0], c->nm[0], 0, &m0);
	vs1 = cm_vel(c->side[0]->mass, tr, c->mass0[0], c->nm[0], last, &m0);
	if (c->n_sides > 1) {
		vp0 = cm_vel(c->side[1]->mass, tr, c->mass0[1], c->nm[1], 0, &mp);
		vp1 = cm_vel(c->side[1]->mass, tr, c->mass0[1], c->nm[1], last, &mp);
	} else if (c->spec.type == COLLISION_MOVING_BARRIER) {
		double pm[2] = {c->iface_kg, c->body_kg};
		int n = c->m_body >= 0 ? 2 : 1;
		/* m_body follows m_iface in the layout */
		vp0 = cm_vel(pm, tr, c->m_iface, n, 0, &mp);
		vp1 = cm_vel(pm, tr, c->m_iface, n, last, &mp);
	}
	s->closing_speed_kmh = 3.6 * (vs0 - vp0);
	s->final_velocity_kmh[0] = 3.6 * vs1;
	s->final_velocity_kmh[1] = 3.6 * vp1;
	s->delta_v_kmh[0] = 3.6 * fabs(vs1 - vs0);
	s->delta_v_kmh[1] = 3.6 * fabs(vp1 - vp0);
	s->energy_absorbed_j[0] = side_energy(tr, c->elem0[0], c->ne[0]);
	if (c->n_sides > 1)
		s->energy_absorbed_j[1] = side_energy(tr, c->elem0[1], c->ne[1]);
	if (c->e_face >= 0)
		s->energy_absorbed_j[1] += side_energy(tr, c->e_face, 1);
	s->restitution = vs0 != vp0 ? (vp1 - vs1) / (vs0 - vp0) : 0;
	s->ees_kmh[0] = 3.6 * sqrt(2 * fmax(s->energy_absorbed_j[0], 0) / m0);
	if (mp > 0)
		s->ees_kmh[1] = 3.6 * sqrt(2 * fmax(s->energy_absorbed_j[1], 0) / mp);
}

void collision_side_trace_local(const struct collision *c,
				const struct trace *tr, int side,
				struct trace *out)
{
	int nm = tr->n_masses, snm = c->nm[side];

	collision_side_trace(c, tr, side, out);
	if (c->m_iface < 0)
		return;
	for (int i = 0; i < tr->n; i++) {
		double z = tr->x[i * nm + c->m_iface], zd = tr->v[i * nm + c->m_iface];
		double za = tr->a[i * nm + c->m_iface];
		for (int k = 0; k < snm; k++) {
			/* the side's frame: the partner's already turned */
			double sg = side == 0 ? 1 : -1;
			out->x[i * snm + k] -= sg * z;
			out->v[i * snm + k] -= sg * zd;
			out->a[i * snm + k] -= sg * za;
		}
	}
	/* what the checks compare with: the energy the collision can absorb,
	 * 1/2 mu v_close^2 (mu the reduced mass; the side's own mass against
	 * the fixed wall) */
	double m[2] = {0, 0}, v0[2] = {0, 0};
	for (int k = 0; k < c->n_sides; k++)
		for (int j = 0; j < c->nm[k]; j++) {
			m[k] += c->side[k]->mass[j];
			v0[k] += c->side[k]->mass[j] * tr->v[c->mass0[k] + j];
		}
	if (c->n_sides == 1 && c->spec.type == COLLISION_MOVING_BARRIER) {
		m[1] = c->iface_kg + (c->m_body >= 0 ? c->body_kg : 0);
		v0[1] = m[1] * tr->v[c->m_iface];
	}
	double vc = v0[0] / m[0] - (m[1] > 0 ? v0[1] / m[1] : 0);
	double mu = m[1] > 0 ? m[0] * m[1] / (m[0] + m[1]) : m[0];
	out->ke0 = 0.5 * mu * vc * vc;
}
