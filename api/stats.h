/*
 * stats.h - request counters and latency histograms for /metrics
 * (Prometheus text format).  Thread-safe; the server calls stats_observe
 * once per answered request.
 */
#ifndef CRASHPULSE_STATS_H
#define CRASHPULSE_STATS_H

#include <stddef.h>

/* route: the matched route pattern (static string) or NULL (static files
 * and unmatched paths); cache: -1 n/a, 0 miss, 1 hit. */
void stats_observe(const char *route, const char *method, int status,
		   double seconds, int cache);
/* Append the request families to a malloc'd buffer (*buf, *len, *cap). */
void stats_render(char **buf, size_t *len, size_t *cap);
long stats_cache_hits(void);

/* printf into a growing malloc'd buffer. */
void stats_appendf(char **buf, size_t *len, size_t *cap, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

#endif
