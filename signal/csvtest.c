/*
 * This file contains the CSV test reader.  Rows are parsed into growing
 * per-column arrays, so memory follows the rows actually accepted (a
 * header announcing 512 columns over a few bytes costs nothing).
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "csvtest.h"
#include "text.h"

enum { CSV_MAX_COLS = SIG_MAX_CHANNELS + 1 };

struct csv_cell {
	const char *p;
	size_t len;
};

struct csv_state {
	const char *shown;
	int any_names;      /* a two-column signal: the value column any name */
	int pulse;          /* crashpulse's own pulse.csv (t_s, vehicle_decel_g, ...) */
	int chan_of[CSV_MAX_COLS];   /* column -> channel, -1: not read */
	double sign[CSV_MAX_COLS];   /* a deceleration column: -1 */
	int ncol;           /* columns of the header */
	long n, cap;        /* rows accepted, room */
	double *t;          /* times */
	int *line;          /* line of each row */
	struct csv_cell cells[CSV_MAX_COLS];
};

/* Split a line at commas (quotes group, "" is a quote inside quotes; the
 * cell views keep the quotes, trimmed later).  Returns the cell count, or
 * CSV_MAX_COLS + 1 when there are too many. */
static int split(const struct text_line *l, struct csv_cell *cells)
{
	int n = 0, quoted = 0;
	const char *start = l->p;

	for (const char *p = l->p; p <= l->p + l->len; p++) {
		if (p < l->p + l->len && *p == '"')
			quoted = !quoted;
		if (p == l->p + l->len || (*p == ',' && !quoted)) {
			if (n == CSV_MAX_COLS)
				return CSV_MAX_COLS + 1;
			cells[n].p = start;
			cells[n].len = (size_t)(p - start);
			text_trim(&cells[n].p, &cells[n].len);
			if (cells[n].len >= 2 && cells[n].p[0] == '"' &&
			    cells[n].p[cells[n].len - 1] == '"') {
				cells[n].p++;
				cells[n].len -= 2;
			}
			n++;
			start = p + 1;
		}
	}
	return n;
}

/* A header cell CODE or CODE[unit] into channel c. */
static int column_name(struct csv_state *s, const struct csv_cell *cell, int col,
		       int line, struct sig_channel *c, struct err *e)
{
	const char *br = memchr(cell->p, '[', cell->len);
	size_t clen = br ? (size_t)(br - cell->p) : cell->len;
	const char *code = cell->p;

	text_trim(&code, &clen);
	if (s->any_names) {
		/* a signal: the column's name is kept, the code is a placeholder */
		free(c->name);
		c->name = xmalloc(clen + 1);
		memcpy(c->name, code, clen);
		c->name[clen] = 0;
		memcpy(c->code, CSVTEST_SIGNAL_CODE, SIG_CODE_LEN);
	} else {
		for (size_t i = 0; i < clen; i++)
			if (!isalnum((unsigned char)code[i]))
				clen = 0;
		if (clen != SIG_CODE_LEN)
			return err_set(e, ERR_BAD_INPUT, "%s line %d: column %d '%.*s' is not a 16-character ISO-MME code (CODE or CODE[unit])",
				       s->shown, line, col + 1, (int)(cell->len > 40 ? 40 : cell->len),
				       cell->p);
		for (int i = 0; i < SIG_CODE_LEN; i++)
			c->code[i] = (char)toupper((unsigned char)code[i]);
	}
	if (br) {
		const char *end = cell->p + cell->len;
		if (end[-1] != ']')
			return err_set(e, ERR_BAD_INPUT, "%s line %d: column %d: unit not closed by ']'",
				       s->shown, line, col + 1);
		sig_channel_set_unit(c, br + 1, (size_t)(end - 1 - (br + 1)));
	}
	return 0;
}

/* The columns of crashpulse's own pulse.csv (`crashpulse run --csv`,
 * GET /api/v1/simulations/{id}/pulse.csv) read as channels, with the
 * codes `export --isomme` gives them; a deceleration column (positive in
 * a crash) becomes an ISO acceleration (negative). */
static const struct {
	const char *column, *code, *unit;
	double sign;
} pulse_columns[] = {
	{"vehicle_decel_g", "10VEHC000000ACXP", "g", -1},
	{"vehicle_v_ms", "10VEHC000000VEXP", "m/s", 1},
	{"vehicle_x_m", "10VEHC000000DSXP", "m", 1},
	{"occupant_decel_g", "11CHST0000H3ACXP", "g", -1},
};

static int is_cell(const struct csv_cell *c, const char *s)
{
	return c->len == strlen(s) && !memcmp(c->p, s, c->len);
}

static void pulse_header(struct csv_state *s, struct sig_test *t)
{
	for (int k = 1; k < s->ncol; k++) {
		s->chan_of[k] = -1;
		for (size_t j = 0; j < sizeof(pulse_columns) / sizeof(*pulse_columns); j++)
			if (is_cell(&s->cells[k], pulse_columns[j].column)) {
				struct sig_channel *c = sig_test_add(t);
				memcpy(c->code, pulse_columns[j].code, SIG_CODE_LEN);
				free(c->name);
				c->name = xstrdup(pulse_columns[j].column);
				sig_channel_set_unit(c, pulse_columns[j].unit, strlen(pulse_columns[j].unit));
				s->chan_of[k] = t->n_ch - 1;
				s->sign[k] = pulse_columns[j].sign;
			}
	}
}

static int header(struct csv_state *s, const struct text_line *l, struct sig_test *t,
		  struct err *e)
{
	s->ncol = split(l, s->cells);
	if (s->ncol > CSV_MAX_COLS)
		return err_set(e, ERR_TOO_LARGE, "%s line %d: more than %d channel columns",
			       s->shown, l->no, SIG_MAX_CHANNELS);
	if (s->ncol < 2)
		return err_set(e, ERR_BAD_INPUT, "%s line %d: header needs a time column and at least one channel",
			       s->shown, l->no);
	if (s->any_names && s->ncol != 2)
		return err_set(e, ERR_BAD_INPUT, "%s line %d: a signal has two columns (time_s,value), the header has %d",
			       s->shown, l->no, s->ncol);
	if (!s->any_names && is_cell(&s->cells[0], "t_s"))
		for (int k = 1; k < s->ncol; k++)
			s->pulse |= is_cell(&s->cells[k], "vehicle_decel_g");
	if (s->pulse) {
		pulse_header(s, t);
		return 0;
	}
	for (int k = 1; k < s->ncol; k++) {
		struct csv_cell cell = s->cells[k];
		s->chan_of[k] = k - 1;
		s->sign[k] = 1;
		if (column_name(s, &cell, k, l->no, sig_test_add(t), e))
			return -1;
	}
	return 0;
}

static void grow(struct csv_state *s, struct sig_test *t)
{
	if (s->n < s->cap)
		return;
	s->cap = s->cap ? 2 * s->cap : 1024;
	s->t = xrealloc(s->t, sizeof(double) * (size_t)s->cap);
	s->line = xrealloc(s->line, sizeof(int) * (size_t)s->cap);
	for (int k = 0; k < t->n_ch; k++)
		t->ch[k].values = xrealloc(t->ch[k].values, sizeof(double) * (size_t)s->cap);
}

static int row(struct csv_state *s, const struct text_line *l, struct sig_test *t,
	       struct err *e)
{
	int n = split(l, s->cells);
	double v;

	if (n != s->ncol)
		return err_set(e, ERR_BAD_INPUT, "%s line %d: %d cells, the header has %d",
			       s->shown, l->no, n > CSV_MAX_COLS ? CSV_MAX_COLS : n, s->ncol);
	if (s->n >= SIG_MAX_SAMPLES)
		return err_set(e, ERR_TOO_LARGE, "%s line %d: more than %d samples",
			       s->shown, l->no, SIG_MAX_SAMPLES);
	grow(s, t);
	for (int k = 0; k < n; k++) {
		struct csv_cell *c = &s->cells[k];
		if (text_double(c->p, c->len, &v))
			return err_set(e, ERR_BAD_INPUT, "%s line %d: column %d '%.*s' is not a number",
				       s->shown, l->no, k + 1, (int)(c->len > 24 ? 24 : c->len), c->p);
		if (k > 0 && s->chan_of[k] < 0)
			continue;  /* a pulse.csv column not read */
		if (k > 0)
			v *= s->sign[k] * t->ch[s->chan_of[k]].scale;
		if (!(fabs(v) <= SIG_MAX_ABS))
			return err_set(e, ERR_BAD_INPUT, "%s line %d: column %d '%.*s' is out of range (|value| > %g)",
				       s->shown, l->no, k + 1, (int)(c->len > 24 ? 24 : c->len), c->p, SIG_MAX_ABS);
		if (k == 0)
			s->t[s->n] = v;
		else
			t->ch[s->chan_of[k]].values[s->n] = v;
	}
	if (s->n > 0 && !(s->t[s->n] > s->t[s->n - 1]))
		return err_set(e, ERR_BAD_INPUT, "%s: time axis not increasing at line %d",
			       s->shown, l->no);
	s->line[s->n++] = l->no;
	return 0;
}

/* dt from the whole axis, then every time checked against it. */
static int time_axis(struct csv_state *s, struct sig_test *t, struct err *e)
{
	double dt;

	if (s->n < 2)
		return err_set(e, ERR_BAD_INPUT, "%s: %ld sample rows, at least 2 needed",
			       s->shown, s->n);
	dt = (s->t[s->n - 1] - s->t[0]) / (double)(s->n - 1);
	for (long i = 0; i < s->n; i++)
		if (fabs(s->t[i] - (s->t[0] + (double)i * dt)) > 0.05 * dt)
			return err_set(e, ERR_BAD_INPUT, "%s line %d: time %g is off the uniform axis (t0 %g s, interval %g s)",
				       s->shown, s->line[i], s->t[i], s->t[0], dt);
	for (int k = 0; k < t->n_ch; k++) {
		t->ch[k].dt_s = dt;
		t->ch[k].t0_s = s->t[0];
		t->ch[k].t0_given = 1;
		t->ch[k].n = (int)s->n;
	}
	return 0;
}

static int parse(const char *buf, size_t len, const char *shown, int any_names,
		 struct sig_test *t, struct err *e)
{
	struct csv_state *s = xcalloc(1, sizeof(*s));
	struct text_cursor cur;
	struct text_line l;
	int nul_line = 0, rc = 0, have_header = 0;
	size_t ulen;
	char *u = text_utf8(buf, len, &ulen, &nul_line);

	s->shown = shown;
	s->any_names = any_names;
	if (!u) {
		free(s);
		return err_set(e, ERR_BAD_INPUT, "%s line %d: binary data (a NUL byte), not text",
			       shown, nul_line);
	}
	text_cursor_init(&cur, u, ulen);
	while (!rc && text_next(&cur, &l)) {
		const char *p = l.p;
		size_t n = l.len;
		text_trim(&p, &n);
		if (!n)
			continue;
		rc = have_header ? row(s, &l, t, e) : header(s, &l, t, e);
		have_header = 1;
	}
	if (!rc && !have_header)
		rc = err_set(e, ERR_BAD_INPUT, "%s: empty, no header row", shown);
	if (!rc)
		rc = time_axis(s, t, e);
	if (!rc && s->pulse)
		for (int k = 0; k < t->n_ch; k++)
			if (!strcmp(t->ch[k].code, "10VEHC000000VEXP") && t->ch[k].n > 0) {
				/* the run's impact speed: its first vehicle velocity, to
				 * the digits the file keeps (15.55556 m/s: 56 km/h) */
				char v[40];
				snprintf(v, sizeof(v), "%.6g", 3.6 * t->ch[k].values[0]);
				sig_header_add(&t->hdr, "Impact velocity", v, strlen(v));
			}
	free(s->t);
	free(s->line);
	free(s);
	free(u);
	if (rc)
		sig_test_release(t);
	return rc;
}

int csvtest_parse(const char *buf, size_t len, const char *shown,
		  struct sig_test *t, struct err *e)
{
	return parse(buf, len, shown, 0, t, e);
}

int csvtest_parse_signal(const char *buf, size_t len, const char *shown,
			 struct sig_test *t, struct err *e)
{
	return parse(buf, len, shown, 1, t, e);
}

int csvtest_read(const char *path, struct sig_test *t, struct err *e)
{
	const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
	size_t len, blen = strlen(base);
	char *buf = sig_read_file(path, base, SIG_MAX_BYTES, &len, e);
	int rc;

	if (!buf)
		return -1;
	rc = csvtest_parse(buf, len, base, t, e);
	free(buf);
	if (!rc) {
		free(t->name);
		t->name = xmalloc(blen + 1);
		snprintf(t->name, blen + 1, "%.*s", (int)(blen > 4 ? blen - 4 : blen), base);
	}
	return rc;
}
