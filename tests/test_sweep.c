/*
 * The sweep engine (study/sweep.c): points numbered in grid order (first
 * axis slowest), emitted strictly in order whatever the worker count, a
 * run from a start index, progress up to the total, and the two ways to
 * stop (the sink's emit, the runner's cancellation), each leaving a
 * prefix of the grid and ERR_CANCELLED.
 */
#include <string.h>
#include "test.h"
#include "../api/sweep.h"

#define MAX_SEEN 256

struct seen {
	long idx[MAX_SEEN];
	char *line[MAX_SEEN];
	int n;
	long stop_at;        /* emit returns 1 at this index (-1: never) */
	int cancel_after;    /* cancelled() is 1 once this many are emitted */
	long last_done, last_planned;
};

static int seen_emit(void *ud, long idx, void *item)
{
	struct seen *s = ud;
	if (s->n < MAX_SEEN) {
		s->idx[s->n] = idx;
		s->line[s->n] = xstrdup(item);
		s->n++;
	}
	return idx == s->stop_at;
}

static void seen_progress(void *ud, const struct study_progress *p)
{
	struct seen *s = ud;
	s->last_done = p->done;
	s->last_planned = p->planned;
}

static int seen_cancelled(void *ud)
{
	struct seen *s = ud;
	return s->cancel_after >= 0 && s->n >= s->cancel_after;
}

static void seen_init(struct seen *s)
{
	memset(s, 0, sizeof(*s));
	s->stop_at = -1;
	s->cancel_after = -1;
}

static void seen_release(struct seen *s)
{
	for (int i = 0; i < s->n; i++)
		free(s->line[i]);
}

static int run(const struct sweep *sw, long start, int workers, struct seen *s,
	       long *emitted, struct err *e)
{
	struct sweep_sink sink = {.encode = sweep_line_text, .emit = seen_emit, .ud = s};
	struct study_ctx ctx = {.progress = seen_progress, .cancelled = seen_cancelled,
				.workers = workers, .ud = s};
	err_clear(e);
	return sweep_run(sw, start, &sink, &ctx, emitted, e);
}

static int parse(const char *text, struct sweep *sw)
{
	struct err e;
	json_t *j = json_loads(text, 0, NULL);
	int rc = sweep_from_json(j, 1000, sw, &e);
	json_decref(j);
	CHECK(rc == 0, "spec parses: %s", rc ? e.msg : "");
	return rc;
}

/* In order, the same text for 1 and 3 workers, indices in every line. */
static void test_order(const struct sweep *sw)
{
	struct seen a, b;
	struct err e;
	long n1, n3;

	seen_init(&a);
	seen_init(&b);
	CHECK(run(sw, 0, 1, &a, &n1, &e) == 0 && n1 == sw->total, "1 worker: %ld", n1);
	CHECK(run(sw, 0, 3, &b, &n3, &e) == 0 && n3 == sw->total, "3 workers: %ld", n3);
	for (int i = 0; i < a.n && i < b.n; i++) {
		char want[32];
		snprintf(want, sizeof want, "\"index\":%d,", i);
		CHECK(a.idx[i] == i && b.idx[i] == i, "emitted in order at %d", i);
		CHECK(strcmp(a.line[i], b.line[i]) == 0, "line %d independent of workers", i);
		CHECK(strstr(a.line[i], want) != NULL, "line %d names its index", i);
	}
	CHECK(a.last_done == sw->total && a.last_planned == sw->total,
	      "progress ends at %ld of %ld", a.last_done, a.last_planned);
	seen_release(&a);
	seen_release(&b);
}

/* Point 4 of speed [30, 50] x mu2 [1, 2, 3] is speed 50, mu2 2. */
static void test_point(const struct sweep *sw)
{
	struct scenario sc;
	double mu2 = 0;

	sweep_point(sw, 4, &sc);
	scenario_get(&sc, "mu2", &mu2);
	CHECK(sc.speed_kmh == 50 && mu2 == 2, "point 4: speed %g, mu2 %g", sc.speed_kmh, mu2);
}

static void test_start(const struct sweep *sw)
{
	struct seen s;
	struct err e;
	long n;

	seen_init(&s);
	CHECK(run(sw, 2, 2, &s, &n, &e) == 0 && n == sw->total - 2, "from 2: %ld", n);
	CHECK(s.n > 0 && s.idx[0] == 2 && s.idx[s.n - 1] == sw->total - 1,
	      "from 2: indices 2..%ld", sw->total - 1);
	CHECK(s.last_done == sw->total, "progress counts the skipped points");
	seen_release(&s);
}

static void test_stops(const struct sweep *sw)
{
	struct seen s;
	struct err e;
	long n;

	seen_init(&s);
	s.stop_at = 1;
	CHECK(run(sw, 0, 2, &s, &n, &e) == -1 && e.status == ERR_CANCELLED && n == 2,
	      "emit stops after index 1: rc, status %d, %ld emitted", e.status, n);
	seen_release(&s);
	seen_init(&s);
	s.cancel_after = 1;
	CHECK(run(sw, 0, 2, &s, &n, &e) == -1 && e.status == ERR_CANCELLED &&
	      n < sw->total, "cancelled: status %d, %ld of %ld emitted", e.status, n,
	      sw->total);
	int prefix = 1;
	for (int i = 0; i < s.n; i++)
		prefix = prefix && s.idx[i] == i;
	CHECK(prefix && s.n == n, "a cancelled run emits a prefix of the grid");
	seen_release(&s);
	/* one worker runs the points on the calling thread: the same stops */
	seen_init(&s);
	s.stop_at = 1;
	CHECK(run(sw, 0, 1, &s, &n, &e) == -1 && e.status == ERR_CANCELLED && n == 2,
	      "1 worker: emit stops after index 1: status %d, %ld emitted", e.status, n);
	seen_release(&s);
	seen_init(&s);
	s.cancel_after = 3;
	CHECK(run(sw, 0, 1, &s, &n, &e) == -1 && e.status == ERR_CANCELLED && n == 3 &&
	      s.idx[2] == 2, "1 worker: cancelled after 3 points: status %d, %ld emitted",
	      e.status, n);
	seen_release(&s);
}

int main(void)
{
	struct sweep sw, big;

	if (parse("{\"model\": \"eidv\", \"speed_kmh\": 40, \"end_time_s\": 0.05,"
		  " \"sample_rate_hz\": 2000, \"grid\": {\"speed_kmh\": [30, 50],"
		  " \"mu2\": [1, 2, 3]}}", &sw) == 0) {
		test_order(&sw);
		test_point(&sw);
		test_start(&sw);
	}
	sweep_release(&sw);
	if (parse("{\"model\": \"eidv\", \"speed_kmh\": 40, \"end_time_s\": 0.05,"
		  " \"sample_rate_hz\": 2000, \"grid\": {\"mu2\": {\"from\": 0.5,"
		  " \"to\": 5, \"step\": 0.05}}}", &big) == 0)
		test_stops(&big);
	sweep_release(&big);
	TEST_MAIN_END();
}
