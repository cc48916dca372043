/*
 * injury.h - occupant injury criteria of a measured test (SPEC 13) over
 * plain arrays: Nij with the dummies' published critical intercepts, the
 * peak of a channel with its time, and the US NCAP frontal joint injury
 * probability, relative risk and stars.
 *
 * Sign conventions are SAE J211-1's: upper neck Fz positive in tension,
 * My positive in flexion; chest deflection and femur axial force negative
 * in compression.
 */
#ifndef CRASHPULSE_INJURY_H
#define CRASHPULSE_INJURY_H

/* Critical intercepts of Nij, 49 CFR 571.208 (FMVSS 208) S6.6(a) for
 * the Hybrid III 50th percentile male ("H3" in an ISO-MME code) and
 * S15.3.6 for the Hybrid III 5th percentile female ("HF"); oc_offset_m is
 * D of the occipital condyle moment M_oc = My - D Fx (S6.6(a)). */
struct nij_intercepts {
	const char *dummy;       /* "H3", "HF" */
	const char *title;
	double tension_n, compression_n, flexion_nm, extension_nm, oc_offset_m;
	int female;              /* 1: NCAP's 5th female risk curves */
};

/* The intercepts of the dummy named by an ISO-MME code's characters
 * 11-12 (fine location 3), or NULL when none are published here. */
const struct nij_intercepts *nij_intercepts_find(const char dummy[2]);

/* Nij(t) = Fz / Fzc + M_oc / Myc, each intercept picked by the sign of
 * its load, over n samples (fx may be NULL: M_oc = My); the largest of
 * each of the four modes and overall, with the time (t0_s + i dt_s). */
struct nij {
	double value, t_s;
	const char *mode;            /* "NTE", "NTF", "NCE", "NCF" */
	double nte, ntf, nce, ncf;
	double tension_n, tension_t_s;         /* largest Fz > 0 */
	double compression_n, compression_t_s; /* largest -Fz > 0 */
};
void nij_compute(const double *fz, const double *my, const double *fx, int n, double t0_s,
		 double dt_s, const struct nij_intercepts *c, struct nij *r);

/* The largest of sign * y[i] (sign 1 or -1) and its time; 0 and time
 * t0_s when no sample exceeds 0. */
double injury_peak(const double *y, int n, double t0_s, double dt_s, int sign, double *t_s);

/* US NCAP frontal (model year 2011 on) injury risk curves, from NHTSA,
 * "Consumer Information; New Car Assessment Program", 73 FR 40016 (July
 * 11, 2008), docket NHTSA-2006-26555 (the risk functions of its
 * appendix for the 50th male driver and the 5th female passenger):
 *   head  (AIS3+)  P = Phi((ln HIC15 - 7.45231) / 0.73998)
 *   neck  (AIS3+)  P = max(P_Nij, P_tension, P_compression),
 *                  P_Nij = 1 / (1 + e^(3.2269 - 1.9688 Nij)),
 *                  50th: 1 / (1 + e^(10.9745 - 2.375 F)), F in kN
 *                  5th:  1 / (1 + e^(10.958 - 3.770 F))
 *   chest (AIS3+)  50th: 1 / (1 + e^(10.5456 - 1.568 D^0.4612)), D in mm
 *                  5th:  1 / (1 + e^(10.5456 - 1.7212 D^0.4612))
 *   femur (KTH AIS2+) 1 / (1 + e^(5.7949 - 0.5196 F)), F the larger
 *                  femur compression, kN
 *   joint  P = 1 - (1 - P_head)(1 - P_neck)(1 - P_chest)(1 - P_femur),
 *   relative risk = P / 0.15,  stars: RR < 0.67 five, < 1.00 four,
 *   < 1.33 three, < 2.67 two, else one. */
struct ncap_inputs {
	int female;
	double hic15, nij, neck_tension_kn, neck_compression_kn;
	double chest_deflection_mm, femur_kn;
};
struct ncap {
	double p_head, p_neck, p_chest, p_femur, p_joint, relative_risk;
	int stars;
};
void ncap_frontal(const struct ncap_inputs *in, struct ncap *r);

#endif
