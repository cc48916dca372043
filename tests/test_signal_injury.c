/*
 * The occupant criteria of signal/injury.c against their definitions:
 * Nij on constructed neck loads (each of the four modes reached by a
 * load whose value is known by hand from the FMVSS 208 intercepts), and
 * the US NCAP frontal joint probability on inputs whose curves were
 * evaluated independently (Python 3 math, the formulas of injury.h).
 */
#include <string.h>
#include "test.h"
#include "../signal/injury.h"

static void test_intercepts(void)
{
	const struct nij_intercepts *m = nij_intercepts_find("H3"), *f = nij_intercepts_find("HF");

	CHECK(m && m->tension_n == 6806 && m->compression_n == 6160 && m->flexion_nm == 310 &&
	      m->extension_nm == 135, "Hybrid III 50th: FMVSS 208 S6.6 intercepts");
	CHECK(f && f->tension_n == 4287 && f->compression_n == 3880 && f->flexion_nm == 155 &&
	      f->extension_nm == 67 && f->female, "Hybrid III 5th female: S15.3.6 intercepts");
	CHECK(!nij_intercepts_find("TH"), "no intercepts for a dummy not in the table");
}

/* Four plateaus, one per mode, of known Nij; a fifth sample of larger
 * Fx shows the occipital condyle correction. */
static void test_nij(void)
{
	const struct nij_intercepts *c = nij_intercepts_find("H3");
	/* NTF 0.5 + 0.25 = 0.75; NTE 0.25 + 0.8 = 1.05;
	 * NCF 0.5 + 0.5 = 1.0;   NCE 0.1 + 0.2 = 0.3 */
	double fz[] = {0.5 * 6806, 0.25 * 6806, -0.5 * 6160, -0.1 * 6160, 3403};
	double my[] = {0.25 * 310, -0.8 * 135, 0.5 * 310, -0.2 * 135, 100};
	double fx[] = {0, 0, 0, 0, 1000};
	struct nij r;

	nij_compute(fz, my, fx, 4, -0.01, 0.001, c, &r);
	CHECK_NEAR(r.ntf, 0.75, 1e-12, "NTF");
	CHECK_NEAR(r.nte, 1.05, 1e-12, "NTE");
	CHECK_NEAR(r.ncf, 1.0, 1e-12, "NCF");
	CHECK_NEAR(r.nce, 0.3, 1e-12, "NCE");
	CHECK_NEAR(r.value, 1.05, 1e-12, "Nij is the largest mode");
	CHECK(!strcmp(r.mode, "NTE") && fabs(r.t_s - -0.009) < 1e-15, "at sample 1: %s %g",
	      r.mode, r.t_s);
	CHECK_NEAR(r.tension_n, 3403, 1e-12, "peak tension");
	CHECK_NEAR(r.compression_n, 3080, 1e-12, "peak compression");
	CHECK(fabs(r.compression_t_s - -0.008) < 1e-15, "compression time %g", r.compression_t_s);

	/* M_oc = 100 - 0.01778 * 1000 = 82.22 N m, flexion */
	nij_compute(fz + 4, my + 4, fx + 4, 1, 0, 0.001, c, &r);
	CHECK_NEAR(r.ntf, 0.5 + 82.22 / 310, 1e-12, "NTF with the condyle moment");
	nij_compute(fz + 4, my + 4, NULL, 1, 0, 0.001, c, &r);
	CHECK_NEAR(r.ntf, 0.5 + 100.0 / 310, 1e-12, "NTF without Fx: My as given");
}

static void test_peak(void)
{
	double y[] = {1, -3, 2, -1};
	double t;

	CHECK(injury_peak(y, 4, 0, 0.1, -1, &t) == 3 && fabs(t - 0.1) < 1e-15, "compression");
	CHECK(injury_peak(y, 4, 0, 0.1, 1, &t) == 2 && fabs(t - 0.2) < 1e-15, "tension");
}

static void test_ncap(void)
{
	struct ncap_inputs in = {0, 700, 0.5, 1.5, 0.2, 30, 3.0};
	struct ncap r;

	/* Python: Phi((ln 700 - 7.45231)/0.73998) = 0.11162892780798153,
	 * neck max(P_Nij(0.5), P_T(1.5), P_C(0.2)) = 0.09599836577636275,
	 * chest 30 mm = 0.04657143161144035, femur 3 kN = 0.014257669779676085,
	 * joint 0.2452290240249272, RR 1.6348601601661814 (two stars) */
	ncap_frontal(&in, &r);
	CHECK_NEAR(r.p_head, 0.11162892780798153, 1e-12, "NCAP head");
	CHECK_NEAR(r.p_neck, 0.09599836577636275, 1e-12, "NCAP neck");
	CHECK_NEAR(r.p_chest, 0.04657143161144035, 1e-12, "NCAP chest 50th");
	CHECK_NEAR(r.p_femur, 0.014257669779676085, 1e-12, "NCAP femur");
	CHECK_NEAR(r.p_joint, 0.2452290240249272, 1e-12, "NCAP joint");
	CHECK_NEAR(r.relative_risk, 1.6348601601661814, 1e-12, "NCAP relative risk");
	CHECK(r.stars == 2, "two stars (got %d)", r.stars);

	/* 5th female: neck 0.09599836577636275 (Nij dominates), chest
	 * 0.09248150963045208, joint 0.2815732196389391, RR 1.8771547975929275 */
	in.female = 1;
	ncap_frontal(&in, &r);
	CHECK_NEAR(r.p_chest, 0.09248150963045208, 1e-12, "NCAP chest 5th");
	CHECK_NEAR(r.p_joint, 0.2815732196389391, 1e-12, "NCAP joint 5th");
	CHECK(r.stars == 2, "two stars");

	/* the star bands at their edges */
	struct ncap_inputs zero = {0, 0, 0, 0, 0, 0, 0};
	ncap_frontal(&zero, &r);
	CHECK(r.stars == 5 && r.p_joint < 0.1, "no load: five stars (P %g)", r.p_joint);
	in.hic15 = 3000;
	ncap_frontal(&in, &r);
	CHECK(r.stars == 1 && r.relative_risk >= 2.67, "HIC 3000: one star (RR %g)",
	      r.relative_risk);
}

int main(void)
{
	test_intercepts();
	test_nij();
	test_peak();
	test_ncap();
	TEST_MAIN_END();
}
