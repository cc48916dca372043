/*
 * This file contains the pan-and-zoom rule of srsm.h.
 */
#include <math.h>
#include "srsm.h"

void srsm_opts_init(struct srsm_opts *o)
{
	o->gamma_pan = 1.0;
	o->gamma_osc = 0.6;
	o->eta = 0.6;
}

void srsm_place(int n, const double *c, const double *width, const double *lo,
		const double *hi, double *rlo, double *rhi)
{
	for (int i = 0; i < n; i++) {
		double w = fmin(width[i], hi[i] - lo[i]);
		rlo[i] = c[i] - w / 2;
		rhi[i] = c[i] + w / 2;
		if (rlo[i] < lo[i]) {
			rlo[i] = lo[i];
			rhi[i] = lo[i] + w;
		}
		if (rhi[i] > hi[i]) {
			rhi[i] = hi[i];
			rlo[i] = hi[i] - w;
		}
	}
}

void srsm_next(int n, const double *x_prev, const double *x, const double *width,
	       const double *d_prev, const double *lo, const double *hi,
	       const struct srsm_opts *o, double *rlo, double *rhi, double *d,
	       double *width_next)
{
	for (int i = 0; i < n; i++) {
		double di = width[i] > 0 ? 2 * (x[i] - x_prev[i]) / width[i] : 0;
		double prod, c, gamma, lambda;
		di = fmax(-1, fmin(1, di));
		prod = di * d_prev[i];
		c = prod == 0 ? 0 : copysign(sqrt(fabs(prod)), prod);
		gamma = (o->gamma_pan * (1 + c) + o->gamma_osc * (1 - c)) / 2;
		lambda = o->eta + fabs(di) * (gamma - o->eta);
		d[i] = di;
		width_next[i] = lambda * width[i];
	}
	srsm_place(n, x, width_next, lo, hi, rlo, rhi);
}

double srsm_design_change(int n, const double *x_prev, const double *x,
			  const double *lo, const double *hi)
{
	double num = 0, den = 0;

	for (int i = 0; i < n; i++) {
		num += (x[i] - x_prev[i]) * (x[i] - x_prev[i]);
		den += (hi[i] - lo[i]) * (hi[i] - lo[i]);
	}
	return den > 0 ? sqrt(num / den) : 0;
}
