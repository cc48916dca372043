/*
 * This file contains main() of crashpulsed: flags, signals, start-up and
 * the orderly shutdown.  Signals are blocked in every thread and taken
 * by sigwait() here, so SIGTERM/SIGINT never interrupt a request: the
 * daemon stops accepting, lets running requests finish, pauses jobs at
 * their checkpoint and closes the database.
 */
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "http.h"
#include "jobs.h"
#include "../api/api.h"
#include "../api/job.h"
#include "../api/scenario.h"
#include "../api/simpool.h"
#include "../db/db.h"

static const char usage[] =
	"usage: crashpulsed [options]\n"
	"  --listen ADDR:PORT  address to bind (default 127.0.0.1:8080; port 0: any)\n"
	"  --db PATH           SQLite database (default crashpulse.db)\n"
	"  --workers N         simulation worker threads (default: cores)\n"
	"  --queue N           simulations that may wait for a worker before 429\n"
	"                      (default 64 per worker)\n"
	"  --threads N         network threads (default 2 per core, at least 4)\n"
	"  --job-workers N     concurrent jobs (default 1)\n"
	"  --web DIR           static files (default: web/ beside the binary's repo)\n"
	"  --max-body BYTES    largest request body (default 1048576)\n"
	"  --timeout S         idle connection timeout (default 30)\n"
	"  --log-json          access log as JSON lines on stderr\n"
	"  --quiet             no access log\n"
	"  --test-jobs         every job route runs the test job kind (tests only)\n"
	"  --version, --help\n";

static int use_test_kind;

static const struct job_kind *test_kind_find(const char *kind)
{
	(void)kind;
	return &jobs_test_kind;
}

static int parse_long(const char *flag, const char *v, long lo, long hi, long *out)
{
	char *end;
	errno = 0;
	long x = v ? strtol(v, &end, 10) : 0;
	if (!v || !*v || *end || errno || x < lo || x > hi) {
		fprintf(stderr, "crashpulsed: %s wants an integer in [%ld, %ld]\n",
			flag, lo, hi);
		return -1;
	}
	*out = x;
	return 0;
}

static int is_dir(const char *p)
{
	struct stat st;
	return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

/* web/ of the repo the binary was built in (build/crashpulsed), then
 * beside the binary, the working directory, the installed copy. */
static char *find_web(void)
{
	char exe[PATH_MAX], cand[PATH_MAX + 32];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
	if (n > 0) {
		exe[n] = 0;
		char *slash = strrchr(exe, '/');
		if (slash)
			*slash = 0;
		snprintf(cand, sizeof cand, "%s/../web", exe);
		if (is_dir(cand))
			return realpath(cand, NULL);
		snprintf(cand, sizeof cand, "%s/web", exe);
		if (is_dir(cand))
			return realpath(cand, NULL);
	}
	if (is_dir("web"))
		return realpath("web", NULL);
	if (is_dir("/usr/local/share/crashpulse/web"))
		return xstrdup("/usr/local/share/crashpulse/web");
	return NULL;
}

int main(int argc, char **argv)
{
	struct http_opts o = { .listen = "127.0.0.1:8080", .max_body = 1 << 20,
		.timeout_s = 30, .access_log = 1 };
	const char *db_path = "crashpulse.db";
	long cores = sysconf(_SC_NPROCESSORS_ONLN), workers = cores > 0 ? cores : 1;
	long queue = -1, threads = -1, job_threads = 1, v;
	char *web = NULL;
	struct http_server *h = NULL;
	struct err e;
	sigset_t sigs;
	int sig, rc = 1;

	err_clear(&e);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
			fputs(usage, stdout);
			return 0;
		} else if (!strcmp(a, "--version")) {
			printf("crashpulsed %s\n", CRASHPULSE_VERSION);
			return 0;
		} else if (!strcmp(a, "--listen") && val) {
			o.listen = argv[++i];
		} else if (!strcmp(a, "--db") && val) {
			db_path = argv[++i];
		} else if (!strcmp(a, "--web") && val) {
			free(web);
			web = realpath(argv[++i], NULL);
			if (!web || !is_dir(web)) {
				fprintf(stderr, "crashpulsed: --web '%s' is not a directory\n",
					argv[i]);
				return 2;
			}
		} else if (!strcmp(a, "--workers")) {
			if (parse_long(a, argv[++i], 1, 256, &workers) < 0)
				return 2;
		} else if (!strcmp(a, "--queue")) {
			if (parse_long(a, val, 1, 1000000, &queue) < 0)
				return 2;
			i++;
		} else if (!strcmp(a, "--threads")) {
			if (parse_long(a, val, 1, 1024, &threads) < 0)
				return 2;
			i++;
		} else if (!strcmp(a, "--job-workers")) {
			if (parse_long(a, val, 0, 64, &job_threads) < 0)
				return 2;
			i++;
		} else if (!strcmp(a, "--max-body")) {
			if (parse_long(a, val, 64, 1L << 30, &v) < 0)
				return 2;
			o.max_body = v;
			i++;
		} else if (!strcmp(a, "--timeout")) {
			if (parse_long(a, val, 1, 3600, &v) < 0)
				return 2;
			o.timeout_s = v;
			i++;
		} else if (!strcmp(a, "--log-json")) {
			o.log_json = 1;
		} else if (!strcmp(a, "--quiet")) {
			o.access_log = 0;
		} else if (!strcmp(a, "--test-jobs")) {
			use_test_kind = 1;
		} else {
			fprintf(stderr, "crashpulsed: unknown or incomplete option '%s'\n%s",
				a, usage);
			return 2;
		}
	}
	if (queue < 0)
		queue = 64 * workers;
	if (threads < 0)
		threads = cores > 2 ? 2 * cores : 4;
	if (!web)
		web = find_web();
	o.web_dir = web;
	o.threads = threads;
	if (use_test_kind)
		api_job_kind_find = test_kind_find;

	/* Before any thread starts, so every thread inherits the mask. */
	signal(SIGPIPE, SIG_IGN);
	sigemptyset(&sigs);
	sigaddset(&sigs, SIGTERM);
	sigaddset(&sigs, SIGINT);
	pthread_sigmask(SIG_BLOCK, &sigs, NULL);

	if (db_global_init(db_path, &e) < 0 || db_checkpointer_start(0.5, &e) < 0)
		goto out;
	if (simpool_start(workers, queue, &e) < 0)
		goto out;
	if (jobs_start(job_threads, workers, &e) < 0)
		goto out;
	if (!(h = http_start(&o, &e)))
		goto out;
	/* The host part as given, the port as bound (port 0 picks one). */
	const char *colon = strrchr(o.listen, ':');
	fprintf(stderr, "crashpulsed %s: listening on http://%.*s:%d/ (database %s, "
		"%ld workers, web %s)\n", CRASHPULSE_VERSION,
		(int)(colon - o.listen), o.listen, http_port(h), db_path, workers,
		web ? web : "none");
	fflush(stderr);

	while (sigwait(&sigs, &sig) != 0)
		;
	fprintf(stderr, "crashpulsed: %s, shutting down\n",
		sig == SIGTERM ? "SIGTERM" : "SIGINT");
	/* Stop accepting; answer what has begun; then refuse what is still
	 * queued for the pool (503) and answer those too. */
	http_quiesce(h);
	http_drain(h, 30);
	simpool_stop();
	http_drain(h, 5);
	http_stop(h);
	h = NULL;
	rc = 0;
out:
	if (rc && e.msg[0])
		fprintf(stderr, "crashpulsed: %s\n", e.msg);
	http_stop(h);
	jobs_stop();
	simpool_stop();
	db_global_close();
	db_checkpointer_stop();
	free(web);
	if (rc == 0)
		fprintf(stderr, "crashpulsed: stopped cleanly\n");
	return rc;
}
