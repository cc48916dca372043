/*
 * Validation of the baseline model against the published results
 * (SPEC 8, Table A): deformation within 1 %, HIC15 within 4 %, peak
 * occupant deceleration within 2 % at all ten speeds.
 */
#include "test.h"
#include "../models/model.h"
#include "../models/solve.h"
#include "../models/metrics.h"

static const double table_a[10][4] = {
	/* km/h, deformation m, HIC15, occupant g */
	{35, 0.577, 94.66, 33.46},   {40, 0.622, 152.61, 40.55},
	{45, 0.664, 230.94, 47.91},  {50, 0.703, 332.58, 55.49},
	{55, 0.741, 460.58, 63.27},  {60, 0.776, 617.81, 71.21},
	{65, 0.810, 807.10, 79.31},  {70, 0.843, 1031.18, 87.55},
	{75, 0.874, 1292.59, 95.90}, {80, 0.904, 1594.16, 104.37},
};

int main(void)
{
	struct solver *s = solver_new();
	struct solve_opts o;
	struct trace tr;
	struct model_inst mi;
	struct metrics mx;
	struct target_pulse tp;
	struct err e;
	char what[64];

	solve_opts_default(&o);
	trace_init(&tr);
	for (int i = 0; i < 10; i++) {
		double v = table_a[i][0];
		model_inst_prepare(&mi, model_find("bl"), v, 0, NULL, NULL, NULL, NULL);
		int rc = solve_run(s, &mi, &o, &tr, &e);
		CHECK(rc == 0, "bl %g km/h: %s", v, e.msg);
		if (rc)
			continue;
		target_pulse_default(v, &tp);
		metrics_compute(&mi, &tr, &tp, &mx);
		printf("bl %2.0f km/h: def %.4f m (%.4f)  HIC15 %.2f (%.2f)  occ %.2f g (%.2f)\n",
		       v, mx.max_deformation_m, table_a[i][1], mx.hic15.value,
		       table_a[i][2], mx.peak_occupant_decel_g, table_a[i][3]);
		snprintf(what, sizeof(what), "bl %g km/h deformation", v);
		CHECK_NEAR(mx.max_deformation_m, table_a[i][1], 0.01, what);
		snprintf(what, sizeof(what), "bl %g km/h HIC15", v);
		CHECK_NEAR(mx.hic15.value, table_a[i][2], 0.04, what);
		snprintf(what, sizeof(what), "bl %g km/h occupant decel", v);
		CHECK_NEAR(mx.peak_occupant_decel_g, table_a[i][3], 0.02, what);
	}
	trace_release(&tr);
	solver_free(s);
	TEST_MAIN_END();
}
