/*
 * occupant.h - the occupants of a measured test and their injury figures
 * (SPEC 13), found from the ISO-MME codes: test object (character 1),
 * seat position (2: 1 driver, 2 front centre, 3 passenger, 4-6 the second
 * row left, centre, right, 7-9 the third), main location (3-6: HEAD,
 * CHST, NECK, FEMR), fine locations (7-12: NECK UP.., FEMR LE../RI..,
 * the dummy in 11-12: H3 Hybrid III 50th male, HF 5th female), dimension
 * (13-14: AC, DS, FO, MO) and direction (15: X Y Z or 1 2 3).
 *
 * Per occupant, each figure from that occupant's channels only:
 *   head   HIC15/HIC36 with windows, peak and 3 ms clip of the CFC 1000
 *          resultant (figures_head)
 *   chest  3 ms clip and peak of the CFC 180 resultant of CHST AC X/Y/Z;
 *          deflection: the largest |CHST DS X| (CFC 180), mm
 *   neck   upper neck (NECK UP.., else any NECK) FO Z, MO Y and FO X
 *          (CFC 600): tension, compression, Nij (signal/injury.h) with
 *          the dummy's FMVSS 208 intercepts
 *   femur  FEMR LE / RI FO Z (CFC 600): the largest compression, kN
 *   ncap   US NCAP frontal joint probability, relative risk and stars
 *          (ncap_frontal) when head, neck, chest deflection and a femur
 *          are there and the dummy is known
 * A figure whose channels are missing or unusable is not computed: its
 * status holds the reason (and never another occupant's channel).
 */
#ifndef CRASHPULSE_OCCUPANT_H
#define CRASHPULSE_OCCUPANT_H

#include "sig.h"
#include "figures.h"
#include "injury.h"

#define OCC_MAX 18               /* two test objects, nine seats */
#define OCC_REASON_LEN 256
/* A chest deflection channel beyond this is not one (a Hybrid III chest
 * bottoms out near 0.1 m); the occupant displacement crashpulse export
 * writes as 11CHST0000H3DSXP is refused by it. */
#define OCC_MAX_DEFLECTION_M 0.2

struct occ_status {
	int ok;                      /* 1: computed; 0: reason says why not */
	int error;                   /* 1: the channels are there but unusable */
	char reason[OCC_REASON_LEN];
};

struct occupant {
	char object, seat;           /* characters 1 and 2 of the codes */
	const char *position;        /* "driver", "passenger", "rear_left" ... */
	char dummy[3];               /* characters 11-12 of its first channel */
	const struct nij_intercepts *intercepts;  /* NULL: none published */

	struct occ_status head_st;
	int head_idx[3];
	struct figures_head head;

	struct occ_status chest_st, deflection_st;
	int chest_idx[3], deflection_idx;
	struct figures_triax chest;
	double deflection_mm, deflection_t_s;

	struct occ_status neck_st;
	int neck_idx[3];             /* FO Z, MO Y, FO X (-1: absent) */
	struct nij neck;

	struct occ_status femur_st[2];   /* left, right */
	int femur_idx[2];
	double femur_kn[2], femur_t_s[2];

	struct occ_status ncap_st;
	struct ncap ncap;

	char warnings[4][FIGURES_WARN_LEN + 32];
	int n_warnings;
};

/* The occupants of t in order (test object, then seat) into o[0..max):
 * their number.  Positions only; occupant_figures fills the rest. */
int occupants_find(const struct sig_test *t, struct occupant *o, int max);

/* Every figure of occupant o (from occupants_find); never fails: what
 * cannot be computed has its reason. */
void occupant_figures(const struct sig_test *t, struct occupant *o);

/* The position name of seat character c. */
const char *occupant_position(char c);

#endif
