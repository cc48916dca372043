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
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "http.h"
#include "jobs.h"
#include "api.h"
#include "../api/budget.h"
#include "../api/job.h"
#include "../api/scenario.h"
#include "daemon.h"
#include "../api/simpool_codec.h"
#include "store.h"
#include "../db/db.h"
#include "../study/executor.h"
#include "../study/testref.h"
#include "store.h"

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
	"  --max-upload BYTES  largest measured test uploaded to /api/v1/tests\n"
	"                      (default 67108864)\n"
	"  --timeout S         idle connection timeout (default 30)\n"
	"  --head-timeout S    a request head must arrive whole within S seconds of\n"
	"                      the connection (or of the previous answer); default 10\n"
	"  --max-conns N       connections at once (default 4096)\n"
	"  --max-conns-per-ip N  connections at once from one address (default 256)\n"
	"  --body-timeout S    a request body must arrive whole within S seconds of\n"
	"                      its head, or at --body-min-rate on average; default 30\n"
	"  --body-min-rate B   bytes a second (default 65536)\n"
	"  --max-body-conns N  connections receiving a body at once; more get 503\n"
	"                      (default 128)\n"
	"  --upload-workers N  threads that analyse uploaded tests (default 2)\n"
	"  --log-json          access log as JSON lines on stderr\n"
	"  --quiet             no access log\n"
	"  --token-file FILE   require 'Authorization: Bearer TOKEN' (the file's first\n"
	"                      line) on writes, job routes and uploads (default:\n"
	"                      $CRASHPULSE_TOKEN_FILE; none: no token)\n"
	"  --token-reads       reads of /api/ and /metrics need the token too\n"
	"  --allow-host NAME   answer for Host NAME too (repeatable; by default only\n"
	"                      the listen address, and localhost on loopback)\n"
	"  --executor KIND     where sweep jobs and the design points of surrogate\n"
	"                      studies run: local (default, these threads) or slurm\n"
	"                      (one job array per job; docs/cluster.md)\n"
	"  --work-dir DIR      slurm: a folder on a filesystem every node shares\n"
	"  --shards N          slurm: array tasks per job (default: one per 10,000\n"
	"                      runs, one per run of an external solver); sbatch\n"
	"                      options from SLURM_PARTITION,\n"
	"                      SLURM_ACCOUNT, SLURM_TIMELIMIT, SLURM_CPUS_PER_TASK\n"
	"  --test-jobs         every job route runs the test job kind (tests only)\n"
	"  --version, --help\n"
	"limits of one request's work (api/budget.h; docs/daemon.md \"Limits\"):\n";

static int use_test_kind;

static void print_usage(FILE *f)
{
	struct strbuf sb = STRBUF_INIT;

	budget_usage(&sb);
	fputs(usage, f);
	fputs(sb.buf, f);
	strbuf_release(&sb);
}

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

struct daemon_opts {
	struct http_opts http;
	const char *db_path;
	long workers, queue, threads, job_threads, max_body, max_upload, timeout_s;
	long head_timeout_s, max_conns, max_conns_per_ip;
	long body_timeout_s, body_min_rate, max_body_conns, upload_workers;
	int help, version, token_reads;
	char *web;
	const char *token_file;
	char token[256];
	const char *allow[17];
	int n_allow;
	char listen_host[128];
	const char *executor, *work_dir;
	long shards;
};

/* The flags, one row each: a long in [lo, hi], a string, or a switch
 * (an int set to `on`). */
enum flag_type { FLAG_LONG, FLAG_STR, FLAG_SET };

struct flag {
	const char *name;
	enum flag_type type;
	long lo, hi;
	size_t off;     /* into struct daemon_opts */
	int on;
};

#define OPT(f) offsetof(struct daemon_opts, f)
static const struct flag flags[] = {
	{"--listen", FLAG_STR, 0, 0, OPT(http.listen), 0},
	{"--db", FLAG_STR, 0, 0, OPT(db_path), 0},
	{"--workers", FLAG_LONG, 1, 256, OPT(workers), 0},
	{"--queue", FLAG_LONG, 1, 1000000, OPT(queue), 0},
	{"--threads", FLAG_LONG, 1, 1024, OPT(threads), 0},
	{"--job-workers", FLAG_LONG, 0, 64, OPT(job_threads), 0},
	{"--max-body", FLAG_LONG, 64, 1L << 30, OPT(max_body), 0},
	{"--max-upload", FLAG_LONG, 64, 1L << 30, OPT(max_upload), 0},
	{"--timeout", FLAG_LONG, 1, 3600, OPT(timeout_s), 0},
	{"--head-timeout", FLAG_LONG, 1, 3600, OPT(head_timeout_s), 0},
	{"--max-conns", FLAG_LONG, 16, 60000, OPT(max_conns), 0},
	{"--max-conns-per-ip", FLAG_LONG, 1, 60000, OPT(max_conns_per_ip), 0},
	{"--body-timeout", FLAG_LONG, 1, 3600, OPT(body_timeout_s), 0},
	{"--body-min-rate", FLAG_LONG, 1, 1L << 30, OPT(body_min_rate), 0},
	{"--max-body-conns", FLAG_LONG, 1, 60000, OPT(max_body_conns), 0},
	{"--upload-workers", FLAG_LONG, 1, 64, OPT(upload_workers), 0},
	{"--token-file", FLAG_STR, 0, 0, OPT(token_file), 0},
	{"--executor", FLAG_STR, 0, 0, OPT(executor), 0},
	{"--work-dir", FLAG_STR, 0, 0, OPT(work_dir), 0},
	{"--shards", FLAG_LONG, 1, 1000, OPT(shards), 0},
	{"--token-reads", FLAG_SET, 0, 0, OPT(token_reads), 1},
	{"--log-json", FLAG_SET, 0, 0, OPT(http.log_json), 1},
	{"--quiet", FLAG_SET, 0, 0, OPT(http.access_log), 0},
	{"--help", FLAG_SET, 0, 0, OPT(help), 1},
	{"-h", FLAG_SET, 0, 0, OPT(help), 1},
	{"--version", FLAG_SET, 0, 0, OPT(version), 1},
};
#undef OPT

/* One flag at argv[*i]; 0 ok, -1 after a message. */
static int parse_flag(struct daemon_opts *d, int argc, char **argv, int *i)
{
	const char *a = argv[*i], *val = *i + 1 < argc ? argv[*i + 1] : NULL;
	char *base = (char *)d;

	if (!strcmp(a, "--test-jobs")) {
		use_test_kind = 1;
		return 0;
	}
	if (!strcmp(a, "--allow-host") && val) {
		if (d->n_allow == 16) {
			fprintf(stderr, "crashpulsed: at most 16 --allow-host names\n");
			return -1;
		}
		d->allow[d->n_allow++] = argv[++*i];
		return 0;
	}
	if (!strcmp(a, "--web") && val) {
		free(d->web);
		d->web = realpath(argv[++*i], NULL);
		if (!d->web || !is_dir(d->web)) {
			fprintf(stderr, "crashpulsed: --web '%s' is not a directory\n", argv[*i]);
			return -1;
		}
		return 0;
	}
	/* the budget table's rows: --max-NAME N */
	struct err e;
	int b = budget_flag(a, val, &e);
	if (b < 0) {
		fprintf(stderr, "crashpulsed: %s\n", e.msg);
		return -1;
	}
	if (b > 0) {
		++*i;
		return 0;
	}
	for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++) {
		const struct flag *f = &flags[k];
		if (strcmp(a, f->name))
			continue;
		if (f->type == FLAG_SET) {
			*(int *)(base + f->off) = f->on;
			return 0;
		}
		if (f->type == FLAG_STR && val) {
			*(const char **)(base + f->off) = argv[++*i];
			return 0;
		}
		if (f->type == FLAG_LONG) {
			++*i;
			return parse_long(a, val, f->lo, f->hi, (long *)(base + f->off));
		}
	}
	fprintf(stderr, "crashpulsed: unknown or incomplete option '%s'\n", a);
	print_usage(stderr);
	return -1;
}

/* executor_default from --executor, --work-dir, --shards. */
static int setup_executor(struct daemon_opts *d)
{
	struct executor *x = &executor_default;
	struct err e;

	executor_init(x);
	x->shards = (int)d->shards;
	if (d->executor && executor_set_kind(x, d->executor, &e) < 0) {
		fprintf(stderr, "crashpulsed: %s\n", e.msg);
		return -1;
	}
	if (d->work_dir) {
		mkdir(d->work_dir, 0777);
		char *rp = realpath(d->work_dir, NULL);
		if (!rp || strlen(rp) >= sizeof x->work_dir) {
			fprintf(stderr, "crashpulsed: --work-dir '%s' is not a folder\n", d->work_dir);
			free(rp);
			return -1;
		}
		snprintf(x->work_dir, sizeof x->work_dir, "%s", rp);
		free(rp);
	}
	if (x->kind == EXECUTOR_SLURM && !x->work_dir[0]) {
		fprintf(stderr, "crashpulsed: --executor slurm needs --work-dir DIR (a folder "
			"every node of the cluster shares)\n");
		return -1;
	}
	return 0;
}

/* The token: the first line of the file, at least 16 characters. */
static int load_token(struct daemon_opts *d)
{
	FILE *f;
	size_t n;

	if (!d->token_file)
		d->token_file = getenv("CRASHPULSE_TOKEN_FILE");
	if (!d->token_file || !*d->token_file)
		return 0;
	if (!(f = fopen(d->token_file, "r"))) {
		fprintf(stderr, "crashpulsed: --token-file '%s': %s\n", d->token_file,
			strerror(errno));
		return -1;
	}
	if (!fgets(d->token, sizeof d->token, f))
		d->token[0] = 0;
	fclose(f);
	n = strcspn(d->token, "\r\n");
	while (n && (d->token[n - 1] == ' ' || d->token[n - 1] == '\t'))
		n--;
	d->token[n] = 0;
	if (n < 16) {
		fprintf(stderr, "crashpulsed: --token-file '%s': the token must be at least "
			"16 characters on the first line\n", d->token_file);
		return -1;
	}
	return 0;
}

/* Who may do what (api_access), and a loud word when the port is open
 * to other machines without a token. */
static int setup_access(struct daemon_opts *d)
{
	const char *l = d->http.listen, *colon = strrchr(l, ':');
	size_t n = colon ? (size_t)(colon - l) : 0;

	if (load_token(d) < 0)
		return -1;
	if (n >= 2 && l[0] == '[' && l[n - 1] == ']')
		snprintf(d->listen_host, sizeof d->listen_host, "%.*s", (int)n - 2, l + 1);
	else
		snprintf(d->listen_host, sizeof d->listen_host, "%.*s", (int)n, l);
	if (!d->listen_host[0])         /* ":8080" binds 127.0.0.1 (http.c) */
		snprintf(d->listen_host, sizeof d->listen_host, "127.0.0.1");
	const char *h = d->listen_host;
	api_access.listen_host = h;
	api_access.listen_any = !strcmp(h, "0.0.0.0") || !strcmp(h, "::");
	api_access.listen_loopback = !strncmp(h, "127.", 4) || !strcmp(h, "::1");
	api_access.token = d->token[0] ? d->token : NULL;
	api_access.token_reads = d->token_reads;
	d->allow[d->n_allow] = NULL;
	api_access.allow_hosts = d->allow;
	const char *ext = getenv("CRASHPULSE_ALLOW_EXTERNAL");
	/* A job that runs a process (an "evaluator" runs a command the
	 * request names; the Slurm executor runs sbatch for every sweep and
	 * surrogate study): only for a client that holds the token, never
	 * for whatever page a browser on this machine opens. */
	const char *runs = ext && !strcmp(ext, "1") ? "CRASHPULSE_ALLOW_EXTERNAL=1 lets jobs run commands"
		: executor_default.kind == EXECUTOR_SLURM ? "--executor slurm lets jobs submit to Slurm"
		: NULL;
	if (runs && !api_access.token) {
		fprintf(stderr, "crashpulsed: %s: it needs a token (--token-file FILE or "
			"CRASHPULSE_TOKEN_FILE)\n", runs);
		return -1;
	}
	if (!api_access.listen_loopback && !api_access.token)
		fprintf(stderr, "crashpulsed: WARNING: listening on %s beyond loopback "
			"WITHOUT A TOKEN: anyone who reaches the port can run and cancel "
			"jobs. Start with --token-file FILE (or CRASHPULSE_TOKEN_FILE).\n", l);
	return 0;
}

static int parse_flags(struct daemon_opts *d, int argc, char **argv)
{
	long cores = sysconf(_SC_NPROCESSORS_ONLN);

	memset(d, 0, sizeof(*d));
	d->http.listen = "127.0.0.1:8080";
	d->http.access_log = 1;
	d->db_path = "crashpulse.db";
	d->workers = cores > 0 ? cores : 1;
	d->queue = d->threads = -1;
	d->job_threads = 1;
	d->max_body = 1 << 20;
	d->max_upload = 64L << 20;
	d->timeout_s = 30;
	d->head_timeout_s = 10;
	d->max_conns = 4096;
	d->max_conns_per_ip = 256;
	d->body_timeout_s = 30;
	d->body_min_rate = 64 * 1024;
	d->max_body_conns = 128;
	d->upload_workers = 2;
	for (int i = 1; i < argc; i++)
		if (parse_flag(d, argc, argv, &i) < 0)
			return -1;
	if (d->queue < 0)
		d->queue = 64 * d->workers;
	if (d->threads < 0)
		d->threads = cores > 2 ? 2 * cores : 4;
	if (!d->web)
		d->web = find_web();
	d->http.web_dir = d->web;
	d->http.threads = d->threads;
	d->http.max_body = d->max_body;
	d->http.max_upload = d->max_upload;
	d->http.timeout_s = d->timeout_s;
	d->http.head_timeout_s = d->head_timeout_s;
	d->http.max_conns = d->max_conns;
	d->http.max_conns_per_ip = d->max_conns_per_ip;
	d->http.body_timeout_s = d->body_timeout_s;
	d->http.body_min_rate = d->body_min_rate;
	d->http.max_body_conns = d->max_body_conns;
	d->http.upload_workers = d->upload_workers;
	return d->help || d->version ? 0 : setup_executor(d) < 0 ? -1 : setup_access(d);
}

/* Start everything, serve until SIGTERM/SIGINT, stop in order. */
static int serve(struct daemon_opts *d, sigset_t *sigs)
{
	struct http_server *h = NULL;
	struct simpool *pool = NULL;
	struct err e;
	int sig, rc = 1;

	err_clear(&e);
	if (db_global_init(d->db_path, &e) < 0 || db_lock_exclusive(d->db_path, &e) < 0 ||
	    db_checkpointer_start(0.5, &e) < 0 ||
	    !(pool = simpool_start(d->workers, d->queue, &api_simpool_codec,
				   &server_store, &e)))
		goto out;
	api_daemon.pool = pool;
	if (jobs_start(d->job_threads, d->workers, &e) < 0 ||
	    !(h = http_start(&d->http, &e)))
		goto out;
	/* The host part as given, the port as bound (port 0 picks one). */
	const char *colon = strrchr(d->http.listen, ':');
	fprintf(stderr, "crashpulsed %s: listening on http://%.*s:%d/ (database %s, "
		"%ld workers, web %s)\n", CRASHPULSE_VERSION,
		(int)(colon - d->http.listen), d->http.listen, http_port(h), d->db_path,
		d->workers, d->web ? d->web : "none");
	fflush(stderr);

	while (sigwait(sigs, &sig) != 0)
		;
	fprintf(stderr, "crashpulsed: %s, shutting down\n",
		sig == SIGTERM ? "SIGTERM" : "SIGINT");
	/* Stop accepting; answer what has begun; then refuse what is still
	 * queued for the pool (503) and answer those too. */
	http_quiesce(h);
	http_drain(h, 30);
	simpool_stop(pool);
	http_drain(h, 5);
	http_stop(h);
	h = NULL;
	rc = 0;
out:
	if (rc && e.msg[0])
		fprintf(stderr, "crashpulsed: %s\n", e.msg);
	http_stop(h);
	jobs_stop();
	api_daemon.pool = NULL;
	simpool_free(pool);
	db_global_close();
	if (db_checkpointer_stop(&e) < 0) {
		fprintf(stderr, "crashpulsed: %s\n", e.msg);
		rc = 1;
	}
	return rc;
}

int main(int argc, char **argv)
{
	struct daemon_opts d;
	sigset_t sigs;
	int rc;

	if (parse_flags(&d, argc, argv) < 0) {
		free(d.web);
		return 2;
	}
	if (d.help || d.version) {
		if (d.help)
			print_usage(stdout);
		else
			printf("crashpulsed %s\n", CRASHPULSE_VERSION);
		free(d.web);
		return 0;
	}
	if (use_test_kind)
		api_daemon.kind_find = test_kind_find;
	/* a request's "test" reference is a stored test's id, never a path */
	static struct test_source tests;
	tests = testref_store_source(&server_store);
	scenario_set_test_source(&tests);

	/* Before any thread starts, so every thread inherits the mask. */
	signal(SIGPIPE, SIG_IGN);
	sigemptyset(&sigs);
	sigaddset(&sigs, SIGTERM);
	sigaddset(&sigs, SIGINT);
	pthread_sigmask(SIG_BLOCK, &sigs, NULL);

	rc = serve(&d, &sigs);
	free(d.web);
	if (rc == 0)
		fprintf(stderr, "crashpulsed: stopped cleanly\n");
	return rc;
}
