/*
 * Fuzz target of the route table and the handlers behind it, without a
 * daemon: the input is "M" (one byte choosing the method), a URL up to
 * the first newline (path and query, split as libmicrohttpd would hand
 * them over) and the body after it, dispatched with api_dispatch() as
 * server/http.c does, over a scratch database and a one-worker pool.
 * The contract: an answer with a status in [200, 600) and, for every
 * error, a problem+json body.  Runs are kept short with the pulse-sample
 * budget.  fuzz_json.h says how it is run.
 */
#include <stdio.h>
#include <unistd.h>
#include "fuzz_json.h"
#include "../../server/api.h"
#include "../../api/budget.h"
#include "../../server/daemon.h"
#include "../../api/simpool_codec.h"
#include "../../db/db.h"

static const char *const methods[] = {
	"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS", "get",
};

static char dir[] = "/dev/shm/crashpulse-fuzz-XXXXXX";

/* At exit: the pool, the connections, the scratch files. */
static void teardown(void)
{
	static const char *const tails[] = {"", "-wal", "-shm", "-journal"};
	char path[96];

	struct simpool *p = api_daemon.pool;
	api_daemon.pool = NULL;
	simpool_free(p);
	db_global_close();
	for (size_t i = 0; i < sizeof tails / sizeof *tails; i++) {
		snprintf(path, sizeof path, "%s/fuzz.db%s", dir, tails[i]);
		unlink(path);
	}
	rmdir(dir);
}

/* Once: a database under /dev/shm (or /tmp) and the pool. */
static void setup(void)
{
	static int done;
	char path[96];
	struct err e;

	if (done++)
		return;
	if (!mkdtemp(dir)) {
		snprintf(dir, sizeof dir, "/tmp/crashpulse-fuzz-XXXXXX");
		FUZZ_REQUIRE(mkdtemp(dir));
	}
	atexit(teardown);
	snprintf(path, sizeof path, "%s/fuzz.db", dir);
	err_clear(&e);
	FUZZ_REQUIRE(budget_set(BUDGET_PULSE_SAMPLES, 2001, &e) == 0);
	FUZZ_REQUIRE(db_global_init(path, &e) == 0);
	/* no store: results are not kept (server/store.c is the daemon's) */
	struct simpool *p = simpool_start(1, 4, &api_simpool_codec, NULL, &e);
	FUZZ_REQUIRE(p);
	api_daemon.pool = p;
}

/* "k=v&k2" into rq->query (in place, no percent-decoding: libmicrohttpd
 * decodes before we see it); more than API_MAX_QUERY is refused before
 * dispatch by the server, so here too. */
static int split_query(char *q, struct api_req *rq)
{
	for (char *tok = strtok(q, "&"); tok; tok = strtok(NULL, "&")) {
		char *eq = strchr(tok, '=');
		if (rq->n_query == API_MAX_QUERY)
			return -1;
		if (eq)
			*eq = 0;
		rq->query[rq->n_query].key = tok;
		rq->query[rq->n_query++].value = eq ? eq + 1 : NULL;
	}
	return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct api_req rq;
	struct api_resp rs;
	const char *route = NULL;
	char *buf, *nl, *qm;

	if (size < 1)
		return 0;
	setup();
	buf = malloc(size + 1);
	memcpy(buf, data, size);
	buf[size] = 0;
	memset(&rq, 0, sizeof rq);
	rq.method = methods[(uint8_t)buf[0] % (sizeof methods / sizeof *methods)];
	rq.path = buf + 1;
	nl = strchr(buf + 1, '\n');
	rq.body = nl ? nl + 1 : "";
	rq.body_len = nl ? size - (size_t)(nl + 1 - buf) : 0;
	if (nl)
		*nl = 0;
	if ((qm = strchr(buf + 1, '?')))
		*qm = 0;
	rq.content_type = "application/json";
	rq.host = "127.0.0.1";
	api_resp_init(&rs);
	if (!qm || split_query(qm + 1, &rq) == 0) {
		api_dispatch(&rq, &rs, &route);
		FUZZ_REQUIRE(!rs.pending);
		FUZZ_REQUIRE(rs.status == 0 || (rs.status >= 200 && rs.status < 600));
		if (rs.status >= 400)
			FUZZ_REQUIRE(rs.body && rs.content_type &&
				     strstr(rs.content_type, "problem+json"));
	}
	api_resp_release(&rs);
	free(buf);
	return 0;
}
