/*
 * The CSV writer (common/csv.c) against RFC 4180 and spreadsheet formula
 * injection: a text cell that starts with = + - @ or holds the separator,
 * a quote, CR or LF is quoted with its quotes doubled; any other text cell
 * is written bare; numbers (the one number format, csv_num, and a number's
 * text, csv_raw) stay as they are, a negative one included; a non-finite
 * number is an empty cell; csv_quoted always quotes.
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../common/csv.h"

/* One row of text cells in, the CSV line out (static buffer). */
static const char *row_str(const char *const *cells, int n)
{
	static char out[512];
	struct strbuf sb = STRBUF_INIT;
	struct csv w;

	csv_init(&w, &sb);
	for (int i = 0; i < n; i++)
		csv_str(&w, cells[i]);
	csv_end_row(&w);
	snprintf(out, sizeof out, "%s", sb.buf ? sb.buf : "");
	strbuf_release(&sb);
	return out;
}

static void one(const char *cell, const char *want)
{
	const char *got = row_str(&cell, 1);
	char w[256];

	snprintf(w, sizeof w, "%s\n", want);
	CHECK(!strcmp(got, w), "csv_str(%s): got [%s], want [%s]", cell, got, want);
}

int main(void)
{
	/* formulas: quoted (RFC 4180 style), never left bare */
	one("=1+2", "\"=1+2\"");
	one("=HYPERLINK(\"http://x\",\"y\")", "\"=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\"");
	one("+cmd|' /C calc'!A0", "\"+cmd|' /C calc'!A0\"");
	one("-2+3", "\"-2+3\"");
	one("@SUM(A1:A2)", "\"@SUM(A1:A2)\"");
	/* the separator, quotes, CR, LF */
	one("a,b", "\"a,b\"");
	one("say \"hi\"", "\"say \"\"hi\"\"\"");
	one("a\rb", "\"a\rb\"");
	one("a\nb", "\"a\nb\"");
	one("\"", "\"\"\"\"");
	/* plain text bare; the characters later in a cell are no formula */
	one("hic15", "hic15");
	one("value_-5", "value_-5");
	one("a=b", "a=b");
	one("x@y", "x@y");
	one("", "");
	one(" =1", " =1");

	/* numbers stay as the number format writes them */
	struct strbuf sb = STRBUF_INIT;
	struct csv w;
	csv_init(&w, &sb);
	csv_num(&w, -1.5);
	csv_num(&w, 0.1);
	csv_num(&w, -0.0);
	csv_num(&w, NAN);
	csv_num(&w, -INFINITY);
	csv_raw(&w, "-3.25e-7");
	csv_raw(&w, "+1");
	csv_str(&w, "-x");
	csv_quoted(&w, "id");
	csv_end_row(&w);
	CHECK(!strcmp(sb.buf, "-1.5,0.1,-0,,,-3.25e-7,+1,\"-x\",\"id\"\n"),
	      "numbers bare, a negative one too: got [%s]", sb.buf);
	strbuf_release(&sb);

	/* a row of mixed cells */
	const char *r[] = {"name", "=cmd", "a,b", "ok"};
	CHECK(!strcmp(row_str(r, 4), "name,\"=cmd\",\"a,b\",ok\n"), "a row: [%s]", row_str(r, 4));
	TEST_MAIN_END();
}
