/*
 * csv.h - the one CSV writer (RFC 4180): comma-separated, "\n" line ends,
 * a string cell quoted when it holds a comma, a quote or a line break, or
 * starts with = + - @ (a spreadsheet's formula; quotes doubled), numbers in the project's one format (the shortest
 * decimal that reads back exactly, strbuf.h), an empty cell for a missing
 * or non-finite number.  Every CSV the project writes (pulses, sweeps,
 * optimisation tables, sensitivity tables, job results) goes through it.
 */
#ifndef CRASHPULSE_CSV_H
#define CRASHPULSE_CSV_H

#include "strbuf.h"

struct csv {
	struct strbuf *out;  /* borrowed */
	int col;             /* cells written in the current row */
};

void csv_init(struct csv *c, struct strbuf *out);
void csv_str(struct csv *c, const char *s);
/* A string cell always quoted (for text columns a reader must not take
 * for numbers). */
void csv_quoted(struct csv *c, const char *s);
void csv_num(struct csv *c, double v);
/* A cell already formatted (a number's text: e.g. a JSON number, where a
 * leading '-' is a sign, not a formula), written as is. */
void csv_raw(struct csv *c, const char *s);
void csv_empty(struct csv *c);
void csv_end_row(struct csv *c);

#endif
