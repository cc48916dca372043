/*
 * This file contains the CSV writer (csv.h).
 */
#include <math.h>
#include <string.h>
#include "csv.h"

void csv_init(struct csv *c, struct strbuf *out)
{
	c->out = out;
	c->col = 0;
}

static void sep(struct csv *c)
{
	if (c->col++)
		strbuf_addch(c->out, ',');
}

void csv_quoted(struct csv *c, const char *s)
{
	sep(c);
	strbuf_addch(c->out, '"');
	for (; *s; s++) {
		if (*s == '"')
			strbuf_addch(c->out, '"');
		strbuf_addch(c->out, *s);
	}
	strbuf_addch(c->out, '"');
}

/* A text cell a spreadsheet could take for a formula (= + - @ first), or
 * one that holds the separator, a quote or a line break. */
static int needs_quotes(const char *s)
{
	return (s[0] && strchr("=+-@", s[0])) || strpbrk(s, ",\"\r\n");
}

void csv_str(struct csv *c, const char *s)
{
	if (needs_quotes(s)) {
		csv_quoted(c, s);
		return;
	}
	sep(c);
	strbuf_addstr(c->out, s);
}

void csv_num(struct csv *c, double v)
{
	sep(c);
	if (isfinite(v))
		strbuf_add_double(c->out, v);
}

void csv_raw(struct csv *c, const char *s)
{
	sep(c);
	strbuf_addstr(c->out, s);
}

void csv_empty(struct csv *c)
{
	sep(c);
}

void csv_end_row(struct csv *c)
{
	strbuf_addch(c->out, '\n');
	c->col = 0;
}
