/*
 * The SRSM region rule (optim/srsm.c) against hand-computed moves
 * (gamma_pan 1, gamma_osc 0.6, eta 0.6; to 1e-12, rounding):
 *  - a still optimum zooms by eta: width 0.6 r;
 *  - an optimum at the region's edge: first move (no previous)
 *    gamma = 0.8, lambda = 0.8; the same way again c = 1, gamma = 1,
 *    lambda = 1 (pure pan); back again c = -1, lambda = 0.6
 *    (oscillation);
 *  - a half move after a full one the same way: c = sqrt(0.5),
 *    gamma = 0.8 + 0.2 sqrt(0.5), lambda = 0.6 + 0.5 (gamma - 0.6);
 *  - the region is moved, not shrunk, into the box; never wider than it;
 *  - the design change is the norm of the move over the box's diagonal.
 */
#include <math.h>
#include "test.h"
#include "../optim/srsm.h"

int main(void)
{
	struct srsm_opts o;
	double lo[2] = {0, 0}, hi[2] = {10, 10}, w[2] = {4, 4}, rlo[2], rhi[2];
	double d[2], wn[2], z[2] = {0, 0};

	srsm_opts_init(&o);
	{
		double x0[2] = {5, 5};
		srsm_next(2, x0, x0, w, z, lo, hi, &o, rlo, rhi, d, wn);
		CHECK(fabs(wn[0] - 2.4) < 1e-12 && rlo[0] == 5 - 1.2 && rhi[0] == 5 + 1.2,
		      "still: width %g [%g, %g]", wn[0], rlo[0], rhi[0]);
	}
	{
		double x0[2] = {5, 5}, x1[2] = {7, 5}, dp[2];
		srsm_next(2, x0, x1, w, z, lo, hi, &o, rlo, rhi, d, wn);
		CHECK(d[0] == 1 && fabs(wn[0] - 3.2) < 1e-12 && fabs(wn[1] - 2.4) < 1e-12,
		      "first edge move: d %g width %g %g", d[0], wn[0], wn[1]);
		dp[0] = d[0];
		dp[1] = d[1];
		double w2[2] = {wn[0], wn[1]}, x2[2] = {7 + 1.6, 5};
		srsm_next(2, x1, x2, w2, dp, lo, hi, &o, rlo, rhi, d, wn);
		CHECK(fabs(d[0] - 1) < 1e-12 && fabs(wn[0] - 3.2) < 1e-12, "pan: d %g width %g", d[0], wn[0]);
		CHECK(fabs(rhi[0] - 10) < 1e-12 && fabs(rlo[0] - 6.8) < 1e-12,
		      "moved inside the box: [%g, %g]", rlo[0], rhi[0]);
		dp[0] = d[0];
		double w3[2] = {wn[0], wn[1]}, x3[2] = {8.6 - 1.6, 5};
		srsm_next(2, x2, x3, w3, dp, lo, hi, &o, rlo, rhi, d, wn);
		CHECK(fabs(d[0] + 1) < 1e-12 && fabs(wn[0] - 0.6 * 3.2) < 1e-12, "oscillation: d %g width %g",
		      d[0], wn[0]);
	}
	{
		double x0[2] = {5, 5}, x1[2] = {6, 5}, dp[2] = {1, 0};
		srsm_next(2, x0, x1, w, dp, lo, hi, &o, rlo, rhi, d, wn);
		double g = 0.8 + 0.2 * sqrt(0.5), lam = 0.6 + 0.5 * (g - 0.6);
		CHECK(fabs(d[0] - 0.5) < 1e-12 && fabs(wn[0] - lam * 4) < 1e-12,
		      "half move: width %.17g want %.17g", wn[0], lam * 4);
	}
	{
		double c[2] = {0.5, 9.9}, wide[2] = {3, 30};
		srsm_place(2, c, wide, lo, hi, rlo, rhi);
		CHECK(rlo[0] == 0 && rhi[0] == 3 && rlo[1] == 0 && rhi[1] == 10,
		      "placed: [%g, %g] [%g, %g]", rlo[0], rhi[0], rlo[1], rhi[1]);
	}
	{
		double a[2] = {0, 0}, b[2] = {3, 4};
		CHECK(fabs(srsm_design_change(2, a, b, lo, hi) - 5 / sqrt(200)) < 1e-12,
		      "design change %g", srsm_design_change(2, a, b, lo, hi));
	}
	TEST_MAIN_END();
}
