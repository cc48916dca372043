/*
 * This file contains the JSON edge's part of the report (report.h): the
 * id, the version and the canonical scenario's documents, compact, in the
 * order of their names; the page itself is report/report.c's.
 */
#include <stdlib.h>
#include <string.h>
#include "report.h"

enum { MAX_TEXTS = 16 };

static int cmp_text(const void *a, const void *b)
{
	return strcmp(((const struct report_text *)a)->name,
		      ((const struct report_text *)b)->name);
}

char *report_page(const struct scenario *sc, const struct sim *r, size_t *len)
{
	return report_page_corr(sc, r, NULL, len);
}

char *report_page_corr(const struct scenario *sc, const struct sim *r,
		       const struct report_correlation *corr, size_t *len)
{
	struct report_text texts[MAX_TEXTS];
	json_t *canon = scenario_canonical(sc);
	char id[65];
	const char *k;
	json_t *v;
	int n = 0;

	scenario_id(sc, id);
	/* the members that are neither numbers nor the design or parameter
	 * tables, as sent */
	json_object_foreach(canon, k, v) {
		if ((!json_is_object(v) && !json_is_array(v)) || !strcmp(k, "design") ||
		    !strcmp(k, "params") || n == MAX_TEXTS)
			continue;
		texts[n].name = k;
		texts[n].text = json_dump_exact(v, JSON_COMPACT);
		n++;
	}
	qsort(texts, (size_t)n, sizeof(texts[0]), cmp_text);
	struct report_in in = {.sc = sc, .r = r, .id = id, .version = CRASHPULSE_VERSION,
			       .texts = texts, .n_texts = n, .corr = corr};
	char *html = report_html(&in, len);
	for (int i = 0; i < n; i++)
		free((char *)texts[i].text);
	json_decref(canon);
	return html;
}
