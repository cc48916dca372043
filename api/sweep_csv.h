/*
 * sweep_csv.h - a sweep's JSON Lines as CSV (GET .../result.csv).
 *
 * A row's columns are the dotted names of its leaves ("metrics.hic15",
 * "scenario.design.mu2"); arrays are left out; strings are quoted cells,
 * numbers and booleans their JSON text, null an empty cell.
 * sweep_csv_row_tree is the row as a jansson tree gives it (the reference);
 * sweep_csv_row_line writes the same bytes from the line's text without a tree
 * (issue 24: the streaming writer), tests/test_sweep_csv.c checks the two
 * over a sweep of every model.
 */
#ifndef CRASHPULSE_SWEEP_CSV_H
#define CRASHPULSE_SWEEP_CSV_H

#include <jansson.h>
#include "../common/strbuf.h"

/* Add the leaves of row v not yet in seen to cols (a JSON array of
 * names), in the row's order. */
void sweep_csv_columns_add(json_t *v, json_t *cols, json_t *seen);
/* One CSV row of row v under cols. */
void sweep_csv_row_tree(struct strbuf *sb, json_t *cols, json_t *v);
/* The header row of cols. */
void sweep_csv_header(struct strbuf *sb, json_t *cols);
/* One CSV row of the JSON text line[0..len) under cols, the bytes
 * sweep_csv_row_tree gives for the line parsed (a line the scanner does not
 * take -- non-ASCII text, \u escapes past U+007F, a top level that is
 * not an object, anything malformed -- goes through the tree). */
void sweep_csv_row_line(struct strbuf *sb, json_t *cols, const char *line, size_t len);

#endif
