/*
 * This file contains measured tests named by reference (testref.h): the
 * store's test source, the reading of an upload, and what a target takes
 * from a test -- its vehicle channel, filtered and resampled.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testref.h"
#include "../models/model.h"
#include "../signal/archive.h"
#include "../signal/csvtest.h"
#include "../signal/j211.h"
#include "../signal/select.h"

int testref_is_id(const char *s)
{
	int n = 0;

	for (; s[n]; n++)
		if (!(s[n] >= '0' && s[n] <= '9') && !(s[n] >= 'a' && s[n] <= 'f'))
			return 0;
	return n == 64;
}

int test_read_upload(const char *data, size_t len, const char **format,
		     struct sig_test *t, struct err *e)
{
	if (archive_kind(data, len) != ARCHIVE_NONE) {
		*format = "isomme";
		return archive_read_test(data, len, t, e);
	}
	*format = "csv";
	if (!len)
		return err_field(e, ERR_BAD_INPUT, "body", "the body is empty (a CSV test, or a "
				 "tar or zip of an ISO-MME folder)");
	return csvtest_parse(data, len, "the CSV body", t, e);
}

/* The same words whatever ref is: whether a path exists, or what it
 * holds, is nobody's business but the server's. */
static int store_check(void *ud, const char *ref, struct err *e)
{
	(void)ud;
	if (testref_is_id(ref))
		return 0;
	return err_set(e, ERR_BAD_INPUT, "a test is named by a stored test's id (64 hex "
		       "digits: POST the test to /api/v1/tests first), not by a path");
}

static int store_load(void *ud, const char *ref, struct sig_test *t, struct err *e)
{
	const struct study_store *s = ud;
	struct store_test row = {0};
	const char *format;
	int rc;

	if (!s || !s->test_get)
		return err_set(e, ERR_BAD_INPUT, "test '%s': no store to look the id up in", ref);
	rc = s->test_get(s->ud, ref, &row, e);
	if (rc <= 0)
		return rc < 0 ? -1 : err_set(e, ERR_BAD_INPUT, "no stored test '%s'", ref);
	rc = test_read_upload(row.data, row.data_len, &format, t, e);
	store_test_release(&row);
	return rc;
}

struct test_source testref_store_source(const struct study_store *s)
{
	struct test_source src = {store_check, store_load, (void *)s};
	return src;
}

int testref_check(const struct test_source *src, const char *ref, struct err *e)
{
	if (!src || !src->load)
		return err_set(e, ERR_BAD_INPUT, "no test can be named here (give the target's "
			       "data itself)");
	return src->check ? src->check(src->ud, ref, e) : 0;
}

int testref_load(const struct test_source *src, const char *ref, struct sig_test *t,
		 struct err *e)
{
	if (testref_check(src, ref, e))
		return -1;
	return src->load(src->ud, ref, t, e);
}

int testref_vehicle_channel(const struct sig_test *t, const char *sel,
			    const char *field, struct err *e)
{
	int i = sel ? select_one(t, sel, field, e) : select_vehicle(t);

	if (i < 0 && !sel)
		return err_field(e, ERR_BAD_INPUT, field, "'%s': the test has no vehicle "
				 "acceleration channel (give its code)", field);
	if (i < 0 && !e->field[0])
		snprintf(e->field, sizeof e->field, "%.95s", field);
	return i;
}

double *testref_channel_filtered(const struct sig_channel *c, int cfc, struct err *e)
{
	double *y = xmalloc(sizeof(double) * (size_t)(c->n ? c->n : 1));

	if (!cfc) {
		memcpy(y, c->values, sizeof(double) * (size_t)c->n);
		return y;
	}
	if (j211_filter(cfc, c->dt_s, c->values, c->n, y, e) == 0)
		return y;
	free(y);
	return NULL;
}

/* The first sample at or after time zero. */
static int time_zero(const struct sig_channel *c)
{
	int i0 = 0;

	while (i0 < c->n && sig_time(c, i0) < 0)
		i0++;
	return i0;
}

int testref_pulse_points(const struct sig_test *t, const char *ref, const char *channel,
			 int cfc, int max, double *t_s, double *decel_g, int *n, char *name,
			 size_t name_len, struct err *e)
{
	double *y = NULL;
	int i;

	if ((i = testref_vehicle_channel(t, channel, "target.channel", e)) < 0)
		return -1;
	const struct sig_channel *c = &t->ch[i];
	if (!(y = testref_channel_filtered(c, cfc, e)))
		return -1;
	int i0 = time_zero(c);
	if (c->n - i0 < 2) {
		free(y);
		return err_set(e, ERR_BAD_INPUT, "test '%s': fewer than 2 samples after time "
			       "zero", ref);
	}
	for (int k = 0; k < max; k++) {
		double pos = i0 + (double)k * (c->n - 1 - i0) / (max - 1);
		int j = (int)pos;
		double w = pos - j;
		double a = j + 1 < c->n ? y[j] + w * (y[j + 1] - y[j]) : y[j];
		t_s[k] = sig_time(c, i0) + (pos - i0) * c->dt_s;
		decel_g[k] = -a / G_ACCEL;
	}
	*n = max;
	snprintf(name, name_len, "%s", t->name && *t->name ? t->name : ref);
	free(y);
	return 0;
}

int testref_pulse_rows(const struct sig_channel *c, int cfc, int max, double *t_s,
		       double *decel_g, int *n, struct err *e)
{
	double *y = testref_channel_filtered(c, cfc, e);
	int i0, step, k;

	if (!y)
		return -1;
	i0 = time_zero(c);
	step = (c->n - i0 + max - 1) / max;
	step = step < 1 ? 1 : step;
	*n = 0;
	for (k = i0; k < c->n && *n < max; k += step, (*n)++) {
		t_s[*n] = sig_time(c, k);
		decel_g[*n] = -y[k] / G_ACCEL;
	}
	free(y);
	return 0;
}
