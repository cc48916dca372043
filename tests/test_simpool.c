/*
 * The simulation pool (study/simpool.c) over a stand-in store: identical
 * submissions in flight simulate once (single flight: the followers get
 * the leader's text, marked shared), the statistics count what ran and
 * what was shared, a full queue is 429 at once, a stopped pool 503, and
 * the result stored is api/'s encoding with its scenario and metrics
 * members and the model's version.
 */
#include <pthread.h>
#include <string.h>
#include "test.h"
#include "../api/scenario.h"
#include "../api/simpool_codec.h"

/* The store: sim_put waits at a gate so a leader stays in flight. */
struct fake_store {
	pthread_mutex_t mu;
	pthread_cond_t cv;
	int open, entered, puts;
	char scenario[4096], metrics[4096], version[64];
};

static int fake_put(void *ud, const struct store_sim *s, int *inserted, struct err *e)
{
	struct fake_store *f = ud;
	(void)e;
	pthread_mutex_lock(&f->mu);
	f->entered++;
	pthread_cond_broadcast(&f->cv);
	while (!f->open)
		pthread_cond_wait(&f->cv, &f->mu);
	f->puts++;
	snprintf(f->scenario, sizeof f->scenario, "%s", s->scenario);
	snprintf(f->metrics, sizeof f->metrics, "%s", s->metrics);
	snprintf(f->version, sizeof f->version, "%s", s->version ? s->version : "(null)");
	pthread_mutex_unlock(&f->mu);
	*inserted = 1;
	return 0;
}

static int fake_result(void *ud, const char *id, char **text, size_t *len, struct err *e)
{
	(void)ud, (void)id, (void)text, (void)len, (void)e;
	return 0;
}

struct waiter {
	pthread_mutex_t mu;
	pthread_cond_t cv;
	int done;
};
static struct waiter w = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, 0};

static void on_done(void *ud)
{
	(void)ud;
	pthread_mutex_lock(&w.mu);
	w.done++;
	pthread_cond_broadcast(&w.cv);
	pthread_mutex_unlock(&w.mu);
}

static void parse(const char *text, struct scenario *sc, char id[65])
{
	struct err e;
	int rc = scenario_parse(text, strlen(text), sc, &e);
	CHECK(rc == 0, "scenario parses: %s", rc ? e.msg : "");
	scenario_id(sc, id);
}

int main(void)
{
	struct fake_store f = {.mu = PTHREAD_MUTEX_INITIALIZER, .cv = PTHREAD_COND_INITIALIZER};
	struct study_store st = {.sim_put = fake_put, .sim_result = fake_result, .ud = &f};
	struct scenario a, b, c, d;
	char ia[65], ib[65], ic[65], idd[65];
	struct simpool_task *t[6];
	struct simpool_out out[6];
	struct err e;

	err_clear(&e);
	parse("{\"model\":\"bl\",\"speed_kmh\":50}", &a, ia);
	parse("{\"model\":\"bl\",\"speed_kmh\":40}", &b, ib);
	parse("{\"model\":\"bl\",\"speed_kmh\":30}", &c, ic);
	parse("{\"model\":\"bl\",\"speed_kmh\":20}", &d, idd);
	struct simpool *p = simpool_start(1, 2, &api_simpool_codec, &st, &e);
	CHECK(p && simpool_workers(p) == 1, "one worker started");

	/* the leader, held in the store by the gate */
	t[0] = simpool_submit(p, &a, SIMPOOL_RESULT, "api", ia, on_done, NULL, &e);
	pthread_mutex_lock(&f.mu);
	while (!f.entered)
		pthread_cond_wait(&f.cv, &f.mu);
	pthread_mutex_unlock(&f.mu);
	/* two identical: followers, queued nowhere */
	t[1] = simpool_submit(p, &a, SIMPOOL_RESULT, "web", ia, on_done, NULL, &e);
	t[2] = simpool_submit(p, &a, SIMPOOL_RESULT, "cli", ia, on_done, NULL, &e);
	CHECK(t[1] && t[2] && simpool_shared(p) == 2, "identical tasks follow: %ld shared",
	      simpool_shared(p));
	/* two others fill the queue of two; a third is 429 at once */
	t[3] = simpool_submit(p, &b, SIMPOOL_RESULT, "api", ib, on_done, NULL, &e);
	t[4] = simpool_submit(p, &c, SIMPOOL_RESULT, "api", ic, on_done, NULL, &e);
	CHECK(t[3] && t[4] && simpool_depth(p) == 3, "depth %d: two queued, one running",
	      simpool_depth(p));
	err_clear(&e);
	t[5] = simpool_submit(p, &d, SIMPOOL_RESULT, "api", idd, on_done, NULL, &e);
	CHECK(!t[5] && e.status == ERR_BUSY, "a full queue is 429 (got %d)", e.status);

	pthread_mutex_lock(&f.mu);
	f.open = 1;
	pthread_cond_broadcast(&f.cv);
	pthread_mutex_unlock(&f.mu);
	pthread_mutex_lock(&w.mu);
	while (w.done < 5)
		pthread_cond_wait(&w.cv, &w.mu);
	pthread_mutex_unlock(&w.mu);

	for (int i = 0; i < 5; i++)
		CHECK(simpool_task_result(t[i], &out[i]) == 0 && out[i].text,
		      "task %d has a result", i);
	CHECK(strcmp(out[0].text, out[1].text) == 0 && strcmp(out[0].text, out[2].text) == 0,
	      "followers get the leader's text");
	CHECK(!out[0].shared && out[1].shared && out[2].shared && !out[3].shared,
	      "followers are marked shared, the others not");
	CHECK(out[0].inserted == 1, "the leader stored the row");
	CHECK(strstr(out[0].text, ia) != NULL, "the result names its id");
	CHECK(simpool_computed(p) == 3 && f.puts == 3, "3 simulations ran (%ld), 3 stored (%d)",
	      simpool_computed(p), f.puts);
	CHECK(f.scenario[0] == '{' && strstr(out[4].text, f.scenario) != NULL,
	      "the stored scenario is the result's member");
	CHECK(f.metrics[0] == '{' && strstr(out[4].text, f.metrics) != NULL,
	      "the stored metrics are the result's member");
	CHECK(strcmp(f.version, a.model->version ? a.model->version : "") == 0,
	      "the model's version is stored ('%s')", f.version);
	for (int i = 0; i < 5; i++) {
		free(out[i].text);
		simpool_task_free(t[i]);
	}

	/* a pulse is not stored */
	struct simpool_out po;
	CHECK(simpool_run(p, &d, SIMPOOL_PULSE, NULL, &po) == 0 && po.text &&
	      f.puts == 3, "a pulse runs and is not stored");
	free(po.text);

	/* a report is drawn, not stored; a rated one goes to the codec's
	 * report_rated, which reads its test through the installed source:
	 * none here, so its error names "test" (400), nothing stored */
	CHECK(simpool_run(p, &d, SIMPOOL_REPORT, NULL, &po) == 0 && po.text &&
	      strstr(po.text, "<html") && !strstr(po.text, "id=\"correlation\"") && f.puts == 3,
	      "a report runs, has no rating and is not stored");
	free(po.text);
	struct simpool_rating rt = {.test = ia, .channel = NULL, .cfc = 0};
	CHECK(simpool_run_rated(p, &d, &rt, &po) < 0 && !po.text &&
	      po.e.status == ERR_BAD_INPUT && !strcmp(po.e.field, "test") && f.puts == 3,
	      "a rated report without a test source: 400 naming test (%d '%s': %s)",
	      po.e.status, po.e.field, po.e.msg);

	simpool_stop(p);
	err_clear(&e);
	CHECK(!simpool_submit(p, &a, SIMPOOL_RESULT, "api", ia, on_done, NULL, &e) &&
	      e.status == ERR_UNAVAILABLE, "a stopped pool is 503 (got %d)", e.status);
	CHECK(simpool_run(p, &a, SIMPOOL_RESULT, NULL, &po) < 0 &&
	      po.e.status == ERR_UNAVAILABLE, "simpool_run on a stopped pool is 503");
	CHECK(simpool_run(NULL, &a, SIMPOOL_RESULT, NULL, &po) < 0 &&
	      po.e.status == ERR_UNAVAILABLE, "no pool is 503");
	simpool_free(p);
	scenario_release(&a);
	scenario_release(&b);
	scenario_release(&c);
	scenario_release(&d);
	TEST_MAIN_END();
}
