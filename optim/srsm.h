/*
 * srsm.h - the region of the sequential response-surface method with
 * domain reduction (Stander and Craig 2002, Engineering Computations 19;
 * LS-OPT's SRSM): after each iteration the subregion pans to the new
 * optimum and zooms by a factor per variable that depends on how far and
 * in which direction the optimum moved.
 *
 * With x_k the optimum of iteration k, r_k the region's width (per
 * variable), the move d = 2 (x_k - x_{k-1}) / r_k in [-1, 1] and the
 * previous move d' (0 at the first):
 *   oscillation   c = sqrt(|d d'|) sign(d d')
 *   contraction   gamma = (gamma_pan (1 + c) + gamma_osc (1 - c)) / 2
 *   rate          lambda = eta + |d| (gamma - eta)
 *   next width    r_{k+1} = lambda r_k, centred on x_k, moved (not
 *                 shrunk) to lie inside the box, at most the box.
 * A still optimum (d 0) zooms by eta; one at the region's edge moving the
 * same way again pans (lambda gamma_pan = 1); one that oscillates
 * (d d' = -1) contracts by gamma_osc.
 */
#ifndef CRASHPULSE_SRSM_H
#define CRASHPULSE_SRSM_H

struct srsm_opts {
	double gamma_pan;   /* 1 */
	double gamma_osc;   /* 0.6 */
	double eta;         /* 0.6 */
};

void srsm_opts_init(struct srsm_opts *o);

/* The next region of n variables: x_prev, x the optima of the previous
 * and this iteration, width[n] this region's widths, d_prev[n] the
 * previous move (zeros at the first), [lo, hi] the box.  Into rlo, rhi
 * the next region, d[n] this move, width_next[n] its widths. */
void srsm_next(int n, const double *x_prev, const double *x, const double *width,
	       const double *d_prev, const double *lo, const double *hi,
	       const struct srsm_opts *o, double *rlo, double *rhi, double *d,
	       double *width_next);

/* The region of the given widths centred on c, moved inside the box. */
void srsm_place(int n, const double *c, const double *width, const double *lo,
		const double *hi, double *rlo, double *rhi);

/* The design change ||x - x_prev|| / ||hi - lo|| (each in the box's
 * units). */
double srsm_design_change(int n, const double *x_prev, const double *x,
			  const double *lo, const double *hi);

#endif
