/*
 * This file contains the counters behind /metrics.  The label sets are
 * small (routes x methods x statuses), so a short array searched under
 * one mutex is enough and keeps the hot path allocation-free.
 */
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include "stats.h"
#include "../common/err.h"

#define N_BUCKETS 14
static const double bucket_le[N_BUCKETS] = {
	0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
	0.1, 0.25, 0.5, 1, 5,
};

struct counter {
	const char *route, *method;
	int status;
	long n;
};

struct histo {
	const char *route;
	long bucket[N_BUCKETS];
	long count;
	double sum;
};

#define MAX_COUNTERS 256
#define MAX_HISTOS 48
static struct counter counters[MAX_COUNTERS];
static struct histo histos[MAX_HISTOS];
static int n_counters, n_histos;
static long cache_hits, cache_misses;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

static int same(const char *a, const char *b)
{
	return a == b || (a && b && strcmp(a, b) == 0);
}

void stats_observe(const char *route, const char *method, int status,
		   double seconds, int cache)
{
	const char *r = route ? route : "other";
	int i;

	pthread_mutex_lock(&lock);
	for (i = 0; i < n_counters; i++)
		if (counters[i].status == status && same(counters[i].route, r) &&
		    same(counters[i].method, method))
			break;
	if (i == n_counters && n_counters < MAX_COUNTERS) {
		/* method strings come from the server's request state, which
		 * is freed: keep a known constant or "other". */
		static const char *const known[] = {"GET", "HEAD", "POST", "PUT",
			"DELETE", "PATCH", "OPTIONS"};
		const char *m = "other";
		for (size_t k = 0; k < sizeof known / sizeof known[0]; k++)
			if (strcmp(method, known[k]) == 0)
				m = known[k];
		for (i = 0; i < n_counters; i++)
			if (counters[i].status == status && same(counters[i].route, r) &&
			    counters[i].method == m)
				break;
		if (i == n_counters) {
			counters[i] = (struct counter){r, m, status, 0};
			n_counters++;
		}
	}
	if (i < n_counters)
		counters[i].n++;
	for (i = 0; i < n_histos; i++)
		if (same(histos[i].route, r))
			break;
	if (i == n_histos && n_histos < MAX_HISTOS)
		histos[n_histos++].route = r;
	if (i < n_histos) {
		for (int b = 0; b < N_BUCKETS; b++)
			if (seconds <= bucket_le[b])
				histos[i].bucket[b]++;
		histos[i].count++;
		histos[i].sum += seconds;
	}
	if (cache == 1)
		cache_hits++;
	else if (cache == 0)
		cache_misses++;
	pthread_mutex_unlock(&lock);
}

long stats_cache_hits(void)
{
	pthread_mutex_lock(&lock);
	long n = cache_hits;
	pthread_mutex_unlock(&lock);
	return n;
}

void stats_render(struct strbuf *sb)
{
	pthread_mutex_lock(&lock);
	strbuf_addstr(sb,
		      "# HELP crashpulse_http_requests_total HTTP requests answered.\n"
		      "# TYPE crashpulse_http_requests_total counter\n");
	for (int i = 0; i < n_counters; i++)
		strbuf_addf(sb,
			    "crashpulse_http_requests_total{route=\"%s\",method=\"%s\","
			    "status=\"%d\"} %ld\n", counters[i].route,
			    counters[i].method, counters[i].status, counters[i].n);
	strbuf_addstr(sb,
		      "# HELP crashpulse_http_request_duration_seconds Time to answer.\n"
		      "# TYPE crashpulse_http_request_duration_seconds histogram\n");
	for (int i = 0; i < n_histos; i++) {
		for (int b = 0; b < N_BUCKETS; b++)
			strbuf_addf(sb,
				    "crashpulse_http_request_duration_seconds_bucket"
				    "{route=\"%s\",le=\"%g\"} %ld\n", histos[i].route,
				    bucket_le[b], histos[i].bucket[b]);
		strbuf_addf(sb,
			    "crashpulse_http_request_duration_seconds_bucket"
			    "{route=\"%s\",le=\"+Inf\"} %ld\n"
			    "crashpulse_http_request_duration_seconds_sum"
			    "{route=\"%s\"} %.6f\n"
			    "crashpulse_http_request_duration_seconds_count"
			    "{route=\"%s\"} %ld\n", histos[i].route, histos[i].count,
			    histos[i].route, histos[i].sum, histos[i].route,
			    histos[i].count);
	}
	strbuf_addf(sb,
		    "# HELP crashpulse_cache_hits_total Results served from the store.\n"
		    "# TYPE crashpulse_cache_hits_total counter\n"
		    "crashpulse_cache_hits_total %ld\n"
		    "# HELP crashpulse_cache_misses_total Results that had to be computed.\n"
		    "# TYPE crashpulse_cache_misses_total counter\n"
		    "crashpulse_cache_misses_total %ld\n", cache_hits, cache_misses);
	pthread_mutex_unlock(&lock);
}
