/*
 * stats.h - request counters and latency histograms for /metrics
 * (Prometheus text format).  Thread-safe; the server calls stats_observe
 * once per answered request.
 */
#ifndef CRASHPULSE_STATS_H
#define CRASHPULSE_STATS_H

#include "../common/strbuf.h"

/* route: the matched route pattern (static string) or NULL (static files
 * and unmatched paths); cache: -1 n/a, 0 miss, 1 hit. */
void stats_observe(const char *route, const char *method, int status,
		   double seconds, int cache);
/* Append the request families to sb (Prometheus text format). */
void stats_render(struct strbuf *sb);
long stats_cache_hits(void);

#endif
