/*
 * This file contains one test's channel rated against a reference
 * test's by ISO/TS 18571 (rate.h): the channels chosen, one unit, the
 * filter and the common grid.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "rate.h"
#include "csvtest.h"
#include "j211.h"
#include "select.h"

static int pick_reference(const struct sig_test *t, const char *sel, const char *field,
			  struct err *e)
{
	int i;

	if (sel)
		return select_one(t, sel, field, e);
	if (t->n_ch == 1)
		return 0;
	if ((i = select_vehicle(t)) >= 0)
		return i;
	return err_set(e, ERR_BAD_INPUT, "the reference has %d channels and no vehicle "
		       "acceleration: give %s", t->n_ch, field);
}

static int is_vehicle_accel(const char *code)
{
	static const char *const loc[] = {"VEHC", "SEAT", "SILL", "BPIL", "TUNL", "FLOR", NULL};
	for (int k = 0; loc[k]; k++)
		if (!strncmp(code + 2, loc[k], 4) && !strncmp(code + 12, "AC", 2) && code[14] == 'X')
			return 1;
	return 0;
}

static int pick_evaluated(const struct sig_test *t, const struct sig_channel *ref,
			  const char *sel, const char *field, struct err *e)
{
	int i;

	if (sel)
		return select_one(t, sel, field, e);
	if (t->n_ch == 1)
		return 0;
	for (i = 0; i < t->n_ch; i++)
		if (!strcmp(t->ch[i].code, ref->code))
			return i;
	if ((is_vehicle_accel(ref->code) || !strcmp(ref->code, CSVTEST_SIGNAL_CODE)) &&
	    (i = select_vehicle(t)) >= 0)
		return i;
	return err_set(e, ERR_BAD_INPUT, "the evaluated side has no channel %s (and %d others)",
		       ref->code, t->n_ch);
}

/* The channel's values in SI, filtered by cfc (0: none), malloc'd. */
static double *prepared(const struct sig_channel *c, int cfc, struct err *e)
{
	double *y = xmalloc(sizeof(double) * (size_t)c->n);

	memcpy(y, c->values, sizeof(double) * (size_t)c->n);
	if (cfc && j211_filter(cfc, c->dt_s, y, c->n, y, e)) {
		free(y);
		return NULL;
	}
	return y;
}

/* A signal without its unit is in the other side's unit; then both must
 * be the same quantity.  0, or -1 with e. */
static int same_unit(struct sig_channel *c[2], const int signal[2], struct err *e)
{
	for (int k = 0; k < 2; k++)
		if (signal[k] && !c[k]->raw_unit[0]) {
			const struct sig_channel *o = c[1 - k];
			for (int i = 0; i < c[k]->n; i++)
				c[k]->values[i] *= o->scale;
			snprintf(c[k]->unit, sizeof(c[k]->unit), "%s", o->unit);
		}
	if (strcmp(c[0]->unit, c[1]->unit))
		return err_set(e, ERR_BAD_INPUT, "%s is in '%s', %s in '%s': not the same quantity",
			       c[0]->code, c[0]->raw_unit, c[1]->code, c[1]->raw_unit);
	return 0;
}

/* The two channels filtered and put on the common grid, and rated. */
static int rate_channels(const struct sig_channel *const c[2], int cfc, struct sig_rating *out,
			 struct err *e)
{
	double *y[2] = {NULL, NULL};
	int rc = -1;

	for (int k = 0; k < 2; k++)
		if (!(y[k] = prepared(c[k], cfc, e)))
			goto out;
	struct iso18571_signal s0 = {y[0], c[0]->n, c[0]->t0_s, c[0]->dt_s};
	struct iso18571_signal s1 = {y[1], c[1]->n, c[1]->t0_s, c[1]->dt_s};
	if (!(out->grid = iso18571_common(&s0, &s1, &out->t0_s, &out->n, e)))
		goto out;
	rc = iso18571_rate_grid(out->grid, out->grid + out->n, out->n, &out->r, e);
	out->r.shift_s *= ISO18571_DT_S;
out:
	free(y[0]);
	free(y[1]);
	return rc;
}

int sig_rate_tests(struct sig_test t[2], const int signal[2], const char *sel,
		   const char *field, int cfc, struct sig_rating *out, struct err *e)
{
	int idx[2];

	memset(out, 0, sizeof(*out));
	if ((idx[0] = pick_reference(&t[0], signal[0] ? NULL : sel, field, e)) < 0 ||
	    (idx[1] = pick_evaluated(&t[1], &t[0].ch[idx[0]],
				      signal[0] && !signal[1] ? sel : NULL, field, e)) < 0) {
		snprintf(e->field, sizeof e->field, "%s", field);
		return -1;
	}
	struct sig_channel *c[2] = {&t[0].ch[idx[0]], &t[1].ch[idx[1]]};
	if (same_unit(c, signal, e))
		return -1;
	snprintf(out->ref_code, sizeof out->ref_code, "%s", c[0]->code);
	snprintf(out->eval_code, sizeof out->eval_code, "%s", c[1]->code);
	snprintf(out->unit, sizeof out->unit, "%s", c[0]->unit);
	if (rate_channels((const struct sig_channel *const *)c, cfc, out, e)) {
		free(out->grid);
		out->grid = NULL;
		return -1;
	}
	return 0;
}
