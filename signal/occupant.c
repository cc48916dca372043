/*
 * This file contains the discovery of a test's occupants and their
 * injury figures (SPEC 13); the rules are in occupant.h.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "occupant.h"
#include "j211.h"
#include "select.h"
#include "units.h"

static const char *const occupant_locations[] = {"HEAD", "CHST", "NECK", "FEMR", NULL};

const char *occupant_position(char c)
{
	static const char *const names[] = {
		"driver", "front_center", "passenger", "rear_left", "rear_center", "rear_right",
		"third_row_left", "third_row_center", "third_row_right",
	};
	return c >= '1' && c <= '9' ? names[c - '1'] : "other";
}

static int is_occupant_channel(const char *code)
{
	for (int k = 0; occupant_locations[k]; k++)
		if (!strncmp(code + 2, occupant_locations[k], 4))
			return code[1] >= '1' && code[1] <= '9';
	return 0;
}

int occupants_find(const struct sig_test *t, struct occupant *o, int max)
{
	int n = 0;

	for (char obj = '0'; obj <= 'Z'; obj++)
		for (char seat = '1'; seat <= '9'; seat++) {
			int first = -1;
			for (int i = 0; i < t->n_ch && first < 0; i++)
				if (t->ch[i].code[0] == obj && t->ch[i].code[1] == seat &&
				    is_occupant_channel(t->ch[i].code))
					first = i;
			if (first < 0 || n == max)
				continue;
			memset(&o[n], 0, sizeof(o[n]));
			o[n].object = obj;
			o[n].seat = seat;
			o[n].position = occupant_position(seat);
			memcpy(o[n].dummy, t->ch[first].code + 10, 2);
			o[n].intercepts = nij_intercepts_find(o[n].dummy);
			n++;
		}
	return n;
}

/* The first channel of o's at location loc (fine locations starting with
 * fine when not NULL), dimension dim, direction dir; -1 when none. */
static int find(const struct sig_test *t, const struct occupant *o, const char *loc,
		const char *fine, const char *dim, char dir)
{
	for (int i = 0; i < t->n_ch; i++) {
		const char *c = t->ch[i].code;
		if (c[0] == o->object && c[1] == o->seat && !strncmp(c + 2, loc, 4) &&
		    (!fine || !strncmp(c + 6, fine, strlen(fine))) && !strncmp(c + 12, dim, 2) &&
		    select_direction(c) == dir)
			return i;
	}
	return -1;
}

/* The channel with the code of channel i but for the direction. */
static int sibling(const struct sig_test *t, int i, char dir)
{
	const char *code = t->ch[i].code;
	for (int j = 0; j < t->n_ch; j++)
		if (!strncmp(t->ch[j].code, code, 14) && !strcmp(t->ch[j].code + 15, code + 15) &&
		    select_direction(t->ch[j].code) == dir)
			return j;
	return -1;
}

static int missing(struct occ_status *st, const struct occupant *o, const char *loc,
		   const char *fine, const char *dim, char dir)
{
	st->ok = 0;
	snprintf(st->reason, sizeof(st->reason), "no channel %c%c%s%s%.*s%s%c? for the %s",
		 o->object, o->seat, loc, fine ? fine : "", fine ? 6 - (int)strlen(fine) : 6,
		 "??????", dim, dir, o->position);
	return -1;
}

static void failed(struct occ_status *st, const struct err *e)
{
	st->ok = 0;
	st->error = 1;
	snprintf(st->reason, sizeof(st->reason), "%.*s", (int)sizeof(st->reason) - 1, e->msg);
}

static void warn(struct occupant *o, const char *w)
{
	if (w[0] && o->n_warnings < 4)
		snprintf(o->warnings[o->n_warnings++], sizeof(o->warnings[0]), "%.24s: %s", o->position, w);
}

/* A triaxial set at loc (AC X and its Y, Z siblings) into idx. */
static int triax(const struct sig_test *t, struct occupant *o, const char *loc,
		 struct occ_status *st, int idx[3])
{
	idx[0] = find(t, o, loc, NULL, "AC", 'X');
	if (idx[0] < 0)
		return missing(st, o, loc, NULL, "AC", 'X');
	idx[1] = sibling(t, idx[0], 'Y');
	idx[2] = sibling(t, idx[0], 'Z');
	for (int k = 1; k < 3; k++)
		if (idx[k] < 0) {
			st->ok = 0;
			snprintf(st->reason, sizeof(st->reason), "no %c channel beside %s (the resultant needs X, Y and Z)",
				 "XYZ"[k], t->ch[idx[0]].code);
			return -1;
		}
	return 0;
}

static void head(const struct sig_test *t, struct occupant *o)
{
	const struct sig_channel *ch[3];
	struct err e;

	if (triax(t, o, "HEAD", &o->head_st, o->head_idx))
		return;
	for (int k = 0; k < 3; k++)
		ch[k] = &t->ch[o->head_idx[k]];
	if (figures_head(ch, &o->head, &e)) {
		failed(&o->head_st, &e);
		return;
	}
	o->head_st.ok = 1;
	warn(o, o->head.warning);
}

/* Channel c filtered cfc in SI, checked to be in unit si: malloc'd, or
 * NULL with e. */
static double *filtered(const struct sig_channel *c, int cfc, const char *si,
			const char *quantity, struct err *e)
{
	double *y;

	if (strcmp(c->unit, si)) {
		err_set(e, ERR_BAD_INPUT, "%s is in '%s', not a %s", c->code,
			c->raw_unit[0] ? c->raw_unit : "(no unit)", quantity);
		return NULL;
	}
	y = xmalloc(sizeof(double) * (size_t)c->n);
	if (j211_filter(cfc, c->dt_s, c->values, c->n, y, e)) {
		free(y);
		return NULL;
	}
	return y;
}

static void chest(const struct sig_test *t, struct occupant *o)
{
	const struct sig_channel *ch[3];
	struct err e;
	double *y;

	if (!triax(t, o, "CHST", &o->chest_st, o->chest_idx)) {
		for (int k = 0; k < 3; k++)
			ch[k] = &t->ch[o->chest_idx[k]];
		if (figures_triax(ch, 180, &o->chest, &e)) {
			failed(&o->chest_st, &e);
		} else {
			o->chest_st.ok = 1;
			warn(o, o->chest.warning);
		}
	}
	o->deflection_idx = find(t, o, "CHST", NULL, "DS", 'X');
	if (o->deflection_idx < 0) {
		missing(&o->deflection_st, o, "CHST", NULL, "DS", 'X');
		return;
	}
	const struct sig_channel *c = &t->ch[o->deflection_idx];
	if (!(y = filtered(c, 180, "m", "length", &e))) {
		failed(&o->deflection_st, &e);
		return;
	}
	/* compression is negative (SAE J211); the largest excursion either way */
	double neg = injury_peak(y, c->n, c->t0_s, c->dt_s, -1, &o->deflection_t_s), tp;
	double pos = injury_peak(y, c->n, c->t0_s, c->dt_s, 1, &tp);
	if (pos > neg) {
		neg = pos;
		o->deflection_t_s = tp;
	}
	free(y);
	if (neg > OCC_MAX_DEFLECTION_M) {
		o->deflection_st.ok = 0;
		o->deflection_st.error = 0;
		snprintf(o->deflection_st.reason, sizeof(o->deflection_st.reason),
			 "%s reaches %.0f mm: not a chest deflection (more than %.0f mm; a displacement "
			 "against the ground, as crashpulse export writes the occupant's?)", c->code,
			 neg * 1e3, OCC_MAX_DEFLECTION_M * 1e3);
		return;
	}
	o->deflection_mm = neg * 1e3;
	o->deflection_st.ok = 1;
}

static void neck(const struct sig_test *t, struct occupant *o)
{
	static const struct { const char *dim; char dir; } want[3] = {{"FO", 'Z'}, {"MO", 'Y'}, {"FO", 'X'}};
	const char *fine = "UP";
	double *y[3] = {NULL, NULL, NULL};
	struct err e;
	int n;

	if (find(t, o, "NECK", "UP", "FO", 'Z') < 0)
		fine = NULL;  /* a neck without fine locations */
	for (int k = 0; k < 3; k++)
		o->neck_idx[k] = find(t, o, "NECK", fine, want[k].dim, want[k].dir);
	for (int k = 0; k < 2; k++)
		if (o->neck_idx[k] < 0) {
			missing(&o->neck_st, o, "NECK", fine, want[k].dim, want[k].dir);
			return;
		}
	if (!o->intercepts) {
		o->neck_st.ok = 0;
		snprintf(o->neck_st.reason, sizeof(o->neck_st.reason),
			 "dummy '%s' (characters 11-12 of the codes) has no published Nij intercepts here (H3, HF)",
			 o->dummy);
		return;
	}
	const struct sig_channel *c[3] = {&t->ch[o->neck_idx[0]], &t->ch[o->neck_idx[1]],
					  o->neck_idx[2] >= 0 ? &t->ch[o->neck_idx[2]] : NULL};
	int off[3], k3 = c[2] ? 3 : 2;
	char w[FIGURES_WARN_LEN];
	if (figures_common_span(c, k3, off, &n, w, sizeof(w), &e)) {
		failed(&o->neck_st, &e);
		return;
	}
	for (int k = 0; k < k3; k++)
		if (!(y[k] = filtered(c[k], 600, k == 1 ? "N*m" : "N", k == 1 ? "moment" : "force",
				      &e))) {
			failed(&o->neck_st, &e);
			goto out;
		}
	nij_compute(y[0] + off[0], y[1] + off[1], y[2] ? y[2] + off[2] : NULL, n,
		    sig_time(c[0], off[0]), c[0]->dt_s, o->intercepts, &o->neck);
	o->neck_st.ok = 1;
	warn(o, w);
out:
	for (int k = 0; k < 3; k++)
		free(y[k]);
}

static void femur(const struct sig_test *t, struct occupant *o)
{
	static const char *const side[2] = {"LE", "RI"};
	struct err e;

	for (int k = 0; k < 2; k++) {
		double *y;
		o->femur_idx[k] = find(t, o, "FEMR", side[k], "FO", 'Z');
		if (o->femur_idx[k] < 0) {
			missing(&o->femur_st[k], o, "FEMR", side[k], "FO", 'Z');
			continue;
		}
		const struct sig_channel *c = &t->ch[o->femur_idx[k]];
		if (!(y = filtered(c, 600, "N", "force", &e))) {
			failed(&o->femur_st[k], &e);
			continue;
		}
		/* compression is negative (SAE J211) */
		o->femur_kn[k] = injury_peak(y, c->n, c->t0_s, c->dt_s, -1, &o->femur_t_s[k]) / 1e3;
		o->femur_st[k].ok = 1;
		free(y);
	}
}

static void ncap(struct occupant *o)
{
	const char *lack = !o->head_st.ok ? "head" : !o->neck_st.ok ? "neck" :
			   !o->deflection_st.ok ? "chest deflection" :
			   !o->femur_st[0].ok && !o->femur_st[1].ok ? "femur" : NULL;

	if (lack) {
		o->ncap_st.ok = 0;
		snprintf(o->ncap_st.reason, sizeof(o->ncap_st.reason),
			 "needs head, neck, chest deflection and a femur: no %s figure", lack);
		return;
	}
	struct ncap_inputs in = {
		o->intercepts->female, o->head.hic15.value, o->neck.value, o->neck.tension_n / 1e3,
		o->neck.compression_n / 1e3, o->deflection_mm,
		fmax(o->femur_st[0].ok ? o->femur_kn[0] : 0, o->femur_st[1].ok ? o->femur_kn[1] : 0),
	};
	ncap_frontal(&in, &o->ncap);
	o->ncap_st.ok = 1;
}

void occupant_figures(const struct sig_test *t, struct occupant *o)
{
	head(t, o);
	chest(t, o);
	neck(t, o);
	femur(t, o);
	ncap(o);
}
