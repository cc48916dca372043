/*
 * This file contains the external solver adapter of external.h: the work
 * folder and input files of one design point, the process (fork/exec in
 * its own process group, stdout through a pipe, a deadline enforced with
 * poll and SIGKILL to the group), the responses (stdout through the
 * caller's parser, or a test left in the folder analysed by signal/), one
 * retry, and the record of failed points.
 *
 * eval runs on the evaluator's worker threads, one process per thread at
 * a time, so "parallel": N runs N solvers at once.  Everything a run
 * touches is its own (folder, pipe, buffers); the failure list and the
 * counter of extra indices are shared under a mutex / atomically.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "external.h"
#include "../common/clock.h"
#include "../common/strbuf.h"
#include "../signal/figures.h"
#include "../signal/select.h"

/* LS-DYNA's *PARAMETER card: the type letter and the name in a field of
 * 10 characters, the value in the next 10. */
enum { EXT_PARAM_NAME = 8, EXT_FIELD = 10, EXT_WHY = 200 };

struct ext_fail {
	int index;
	char why[EXT_WHY];
};

struct ext_binding {
	const struct ext_spec *x;
	const struct opt_problem *s;
	char root[EXT_MAX_PATH];
	char *tmpl;                 /* the keyword template's text, or NULL */
	const double *design;
	int N;
	int nr;                     /* raw outputs: every metric */
	atomic_int extra;           /* next index of a point off the design */
	pthread_mutex_t lock;
	struct ext_fail *failed;
	int n_failed, cap;
};

/* ---- the input files ---- */

static int write_file(const char *path, const char *text, size_t len)
{
	FILE *f = fopen(path, "w");

	if (!f)
		return -1;
	if (fwrite(text, 1, len, f) != len) {
		fclose(f);
		return -1;
	}
	return fclose(f) == 0 ? 0 : -1;
}

static int write_design(const struct ext_binding *b, const char *path,
			const double *x)
{
	struct strbuf sb = STRBUF_INIT;
	int rc;

	strbuf_addch(&sb, '{');
	for (int i = 0; i < b->s->n_var; i++) {
		strbuf_addf(&sb, "%s\"%s\": ", i ? ", " : "", b->s->var[i]);
		strbuf_add_double(&sb, x[i]);
	}
	strbuf_addstr(&sb, "}\n");
	rc = write_file(path, sb.buf, sb.len);
	strbuf_release(&sb);
	return rc;
}

/* v in at most 10 characters, with as many digits as fit. */
static void field_value(char *out, double v)
{
	for (int prec = 9; prec >= 1; prec--) {
		snprintf(out, EXT_FIELD + 1 + 16, "%.*g", prec, v);
		if (strlen(out) <= EXT_FIELD)
			return;
	}
}

/* The template after its own *KEYWORD line (if it opens with one before
 * any other keyword): the deck must open with *KEYWORD, and the
 * *PARAMETER block must come before the cards that use the names. */
static const char *template_body(const char *t)
{
	const char *p = t;

	while (*p) {
		const char *nl = strchr(p, '\n');
		if (!strncasecmp(p, "*KEYWORD", 8))
			return nl ? nl + 1 : p + strlen(p);
		if (*p == '*')
			break;
		p = nl ? nl + 1 : p + strlen(p);
	}
	return t;
}

static int write_keyword(const struct ext_binding *b, const char *path,
			 const double *x, int index)
{
	struct strbuf sb = STRBUF_INIT;
	char v[EXT_FIELD + 17];
	int rc;

	strbuf_addf(&sb, "*KEYWORD\n$ crashpulse design point %d: *PARAMETER "
		    "block ahead of the keyword template\n*PARAMETER\n"
		    "$#   prmr1      val1\n", index);
	for (int i = 0; i < b->s->n_var; i++) {
		field_value(v, x[i]);
		strbuf_addf(&sb, "R %-8s%10s\n", b->s->var[i], v);
	}
	strbuf_addstr(&sb, template_body(b->tmpl));
	rc = write_file(path, sb.buf, sb.len);
	strbuf_release(&sb);
	return rc;
}

/* ---- the process ---- */

/* arg with {design}, {workdir} and {index} replaced into sb. */
static void substitute(struct strbuf *sb, const char *arg, const char *design,
		       const char *dir, int index)
{
	static const char *const keys[] = {"{design}", "{workdir}", "{index}"};

	strbuf_reset(sb);
	while (*arg) {
		int k = -1;
		for (int i = 0; i < 3 && k < 0; i++)
			if (!strncmp(arg, keys[i], strlen(keys[i])))
				k = i;
		if (k < 0) {
			strbuf_addch(sb, *arg++);
			continue;
		}
		if (k == 0)
			strbuf_addstr(sb, design);
		else if (k == 1)
			strbuf_addstr(sb, dir);
		else
			strbuf_addf(sb, "%d", index);
		arg += strlen(keys[k]);
	}
}

/* The child: its own process group, in dir, stdout to the pipe, stderr to
 * dir/stderr.txt, stdin from /dev/null.  Never returns. */
static void child(char **argv, const char *dir, const char *err_path,
		  int out_fd)
{
	int fd;

	/* only async-signal-safe calls between fork and exec: the parent
	 * has other threads */
	setpgid(0, 0);
	if (chdir(dir))
		_exit(126);
	fd = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (fd >= 0)
		dup2(fd, 2);
	dup2(out_fd, 1);
	fd = open("/dev/null", O_RDONLY);
	if (fd >= 0)
		dup2(fd, 0);
	execvp(argv[0], argv);
	_exit(127);
}

/* Read the child's stdout into out until EOF or the deadline; 1 when the
 * deadline passed. */
static int drain(int fd, double deadline, struct strbuf *out)
{
	char buf[65536];

	for (;;) {
		double left = deadline - clock_mono_s();
		struct pollfd p = {fd, POLLIN, 0};
		ssize_t k;
		if (left <= 0)
			return 1;
		if (poll(&p, 1, (int)(left * 1000) + 1) < 0 && errno != EINTR)
			return 0;
		if (!p.revents)
			continue;
		k = read(fd, buf, sizeof(buf));
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return 0;
		if (out->len + (size_t)k <= EXT_MAX_OUTPUT)
			strbuf_add(out, buf, (size_t)k);
	}
}

/* Run argv in dir: 0 with its stdout in out, or -1 with why. */
static int spawn(char **argv, const char *dir, double timeout_s,
		 struct strbuf *out, char *why)
{
	int fds[2], st = 0, late;
	char err_path[EXT_MAX_PATH + 64];
	pid_t pid;

	snprintf(err_path, sizeof(err_path), "%s/stderr.txt", dir);
	if (pipe2(fds, O_CLOEXEC))
		return snprintf(why, EXT_WHY, "pipe: %s", strerror(errno)), -1;
	pid = fork();
	if (pid < 0) {
		close(fds[0]);
		close(fds[1]);
		return snprintf(why, EXT_WHY, "fork: %s", strerror(errno)), -1;
	}
	if (pid == 0)
		child(argv, dir, err_path, fds[1]);
	setpgid(pid, pid); /* also here: no race with the kill below */
	close(fds[1]);
	late = drain(fds[0], clock_mono_s() + timeout_s, out);
	close(fds[0]);
	if (late)
		kill(-pid, SIGKILL);
	while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
		;
	/* whatever the group left behind goes too */
	kill(-pid, SIGKILL);
	if (late)
		return snprintf(why, EXT_WHY, "timed out after %g s", timeout_s), -1;
	if (WIFSIGNALED(st))
		return snprintf(why, EXT_WHY, "killed by signal %d", WTERMSIG(st)), -1;
	if (WEXITSTATUS(st) == 127)
		return snprintf(why, EXT_WHY, "cannot run '%.60s'", argv[0]), -1;
	if (WEXITSTATUS(st))
		return snprintf(why, EXT_WHY, "exit status %d", WEXITSTATUS(st)), -1;
	return 0;
}

/* ---- the responses ---- */

static int metric_at(const char *name)
{
	for (int k = 0; metric_names[k]; k++)
		if (!strcmp(metric_names[k], name))
			return k;
	return -1;
}

static void put(double *raw, const char *name, double v)
{
	int k = metric_at(name);
	if (k >= 0 && isfinite(v))
		raw[k] = v;
}

/* The first file in dir ending in ext, into path. */
static int find_test(const char *dir, const char *ext, char *path, size_t n)
{
	DIR *d = opendir(dir);
	struct dirent *de;
	int found = 0;

	if (!d)
		return 0;
	while (!found && (de = readdir(d))) {
		size_t l = strlen(de->d_name), el = strlen(ext);
		if (l > el && !strcasecmp(de->d_name + l - el, ext)) {
			snprintf(path, n, "%s/%s", dir, de->d_name);
			found = 1;
		}
	}
	closedir(d);
	return found;
}

/* The SPEC 9 figures of the test t as metrics: vehicle peak, crush and
 * rebound; the head's HIC15, HIC36, AIS3+ risk and peak resultant (the
 * occupant's peak deceleration). */
static int test_metrics(const struct sig_test *t, double v0, double *raw,
			char *why)
{
	struct figures_vehicle fv;
	struct figures_head fh;
	struct err e;
	int v = select_vehicle(t), h[3];

	if (v < 0)
		return snprintf(why, EXT_WHY, "the test has no vehicle channel"), -1;
	if (figures_vehicle(&t->ch[v], v0, &fv, &e))
		return snprintf(why, EXT_WHY, "vehicle: %.180s", e.msg), -1;
	put(raw, "peak_vehicle_decel_g", fv.peak_decel_g);
	put(raw, "max_deformation_m", fv.dynamic_crush_m);
	put(raw, "rebound_velocity_kmh", fv.rebound_velocity_kmh);
	if (select_head(t, NULL, h, &e) != 0)
		return 0;
	const struct sig_channel *ch[3] = {&t->ch[h[0]], &t->ch[h[1]], &t->ch[h[2]]};
	if (figures_head(ch, &fh, &e))
		return snprintf(why, EXT_WHY, "head: %.180s", e.msg), -1;
	put(raw, "hic15", fh.hic15.value);
	put(raw, "hic36", fh.hic36.value);
	put(raw, "ais3_risk", fh.ais3_risk);
	put(raw, "peak_occupant_decel_g", fh.peak_resultant_g);
	return 0;
}

static int test_responses(const struct ext_binding *b, const char *dir,
			  double *raw, char *why)
{
	const char *ext = b->x->responses == EXT_ISOMME ? ".mme" : ".csv";
	char path[EXT_MAX_PATH + 300];
	struct sig_test t;
	struct err e;
	double v0 = b->s->base.speed_kmh;
	int rc;

	if (!find_test(dir, ext, path, sizeof(path)))
		return snprintf(why, EXT_WHY, "no %s test in the work folder", ext), -1;
	sig_test_init(&t);
	if (sig_test_open(path, &t, &e))
		return snprintf(why, EXT_WHY, "%.190s", e.msg), -1;
	/* the run's own impact speed if its header gives one */
	if (sig_impact_speed(&t, '1', &v0, &e) < 0)
		v0 = b->s->base.speed_kmh;
	rc = test_metrics(&t, v0, raw, why);
	sig_test_release(&t);
	return rc;
}

/* Every metric the problem reads must be there. */
static int check_needed(const struct ext_binding *b, const double *raw,
			char *why)
{
	const struct opt_problem *s = b->s;

	for (int i = 0; i < s->n_obj + s->n_con; i++) {
		int k = i < s->n_obj ? s->obj_metric[i] : s->con_metric[i - s->n_obj];
		if (raw[k] == EXT_MISSING)
			return snprintf(why, EXT_WHY, "the response has no '%s'",
					metric_names[k]), -1;
	}
	return 0;
}

/* ---- one design point ---- */

/* The folder and input files of attempt `attempt` at x, into dir. */
static int prepare(const struct ext_binding *b, const double *x, int index,
		   int attempt, char *dir, char *design, char *why)
{
	char k[EXT_MAX_PATH + 40];

	snprintf(dir, EXT_MAX_PATH + 32, "%s/point-%04d%s", b->root, index,
		 attempt ? "-retry" : "");
	if (mkdir(dir, 0755) && errno != EEXIST)
		return snprintf(why, EXT_WHY, "cannot make %.150s: %s", dir,
				strerror(errno)), -1;
	snprintf(design, EXT_MAX_PATH + 48, "%s/design.json", dir);
	if (write_design(b, design, x))
		return snprintf(why, EXT_WHY, "cannot write %.150s", design), -1;
	snprintf(k, sizeof(k), "%s/main.k", dir);
	if (b->tmpl && write_keyword(b, k, x, index))
		return snprintf(why, EXT_WHY, "cannot write %.150s", k), -1;
	return 0;
}

static int run_once(const struct ext_binding *b, const double *x, int index,
		    int attempt, double *raw, char *why)
{
	char dir[EXT_MAX_PATH + 32], design[EXT_MAX_PATH + 48];
	char *argv[EXT_MAX_ARGS + 1];
	struct strbuf args[EXT_MAX_ARGS], out = STRBUF_INIT;
	int argc = b->x->argc, rc = -1;

	if (prepare(b, x, index, attempt, dir, design, why))
		return -1;
	for (int i = 0; i < argc; i++) {
		strbuf_init(&args[i], 0);
		substitute(&args[i], b->x->argv[i], design, dir, index);
		argv[i] = args[i].buf;
	}
	argv[argc] = NULL;
	for (int k = 0; metric_names[k]; k++)
		raw[k] = EXT_MISSING;
	if (spawn(argv, dir, b->x->timeout_s, &out, why))
		goto out;
	if (b->x->responses == EXT_JSON)
		rc = b->x->parse_json(out.buf, out.len, raw, b->nr, why, EXT_WHY);
	else
		rc = test_responses(b, dir, raw, why);
	if (!rc)
		rc = check_needed(b, raw, why);
out:
	for (int i = 0; i < argc; i++)
		strbuf_release(&args[i]);
	strbuf_release(&out);
	return rc;
}

static int point_index(struct ext_binding *b, const double *x)
{
	int n = b->s->n_var;

	for (int k = 0; k < b->N; k++)
		if (!memcmp(b->design + (size_t)k * n, x, sizeof(double) * n))
			return k;
	return b->N + atomic_fetch_add(&b->extra, 1);
}

static void record_failure(struct ext_binding *b, int index, const char *why)
{
	pthread_mutex_lock(&b->lock);
	if (b->n_failed == b->cap) {
		b->cap = b->cap ? 2 * b->cap : 8;
		b->failed = xrealloc(b->failed, b->cap * sizeof(*b->failed));
	}
	b->failed[b->n_failed].index = index;
	snprintf(b->failed[b->n_failed].why, EXT_WHY, "%s", why);
	b->n_failed++;
	pthread_mutex_unlock(&b->lock);
}

static int ext_eval(void *ud, void *tctx, const double *x, double *raw)
{
	struct ext_binding *b = ud;
	char why[EXT_WHY], first[EXT_WHY];
	int index = point_index(b, x);

	(void)tctx;
	/* the raw outputs end with the run's validity (study/optimize.h),
	 * which an external solver does not report: its runs count valid */
	raw[b->nr] = 1;
	if (run_once(b, x, index, 0, raw, first) == 0)
		return 0;
	if (run_once(b, x, index, 1, raw, why) == 0)
		return 0;
	if (strcmp(first, why)) {
		char both[2 * EXT_WHY + 16];
		snprintf(both, sizeof(both), "%s; retry: %s", first, why);
		record_failure(b, index, both);
	} else {
		record_failure(b, index, why);
	}
	return -1;
}

/* ---- the binding ---- */

static int make_root(struct ext_binding *b, struct err *e)
{
	const char *tmp = getenv("TMPDIR");

	if (b->x->root[0]) {
		snprintf(b->root, sizeof(b->root), "%s", b->x->root);
		if (mkdir(b->root, 0755) && errno != EEXIST)
			return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "cannot "
					 "make '%.100s': %s", b->root, strerror(errno));
		return 0;
	}
	snprintf(b->root, sizeof(b->root), "%s/crashpulse-ext-XXXXXX",
		 tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(b->root))
		return err_set(e, ERR_INTERNAL, "cannot make a work folder in %s: %s",
			       tmp && *tmp ? tmp : "/tmp", strerror(errno));
	return 0;
}

static int load_template(struct ext_binding *b, struct err *e)
{
	const char *path = b->x->keyword_template;
	size_t len;

	if (!path[0])
		return 0;
	for (int i = 0; i < b->s->n_var; i++)
		if (strlen(b->s->var[i]) > EXT_PARAM_NAME)
			return err_field(e, ERR_UNUSABLE, "evaluator.keyword_template",
					 "variable '%s' is longer than the %d "
					 "characters of an LS-DYNA parameter name",
					 b->s->var[i], EXT_PARAM_NAME);
	b->tmpl = sig_read_file(path, path, 64u << 20, &len, e);
	if (!b->tmpl)
		return err_field(e, ERR_UNUSABLE, "evaluator.keyword_template",
				 "%s", e->msg);
	return 0;
}

struct ext_binding *ext_bind(const struct ext_spec *x,
			     const struct opt_problem *s,
			     struct optim_problem *p, struct err *e)
{
	struct ext_binding *b = xcalloc(1, sizeof(*b));

	b->x = x;
	b->s = s;
	while (metric_names[b->nr])
		b->nr++;
	pthread_mutex_init(&b->lock, NULL);
	if (make_root(b, e) || load_template(b, e)) {
		ext_binding_free(b);
		return NULL;
	}
	/* bounds, objectives and constraints as for the built-in model */
	opt_binding_free(opt_bind(s, p));
	p->eval = ext_eval;
	p->tctx_new = NULL;
	p->tctx_free = NULL;
	p->ud = b;
	return b;
}

void ext_binding_free(struct ext_binding *b)
{
	if (!b)
		return;
	pthread_mutex_destroy(&b->lock);
	free(b->tmpl);
	free(b->failed);
	free(b);
}

void ext_set_design(struct ext_binding *b, const double *x, int N)
{
	b->design = x;
	b->N = N;
	atomic_store(&b->extra, N);
}

int ext_n_failed(const struct ext_binding *b)
{
	return b->n_failed;
}

void ext_failed(const struct ext_binding *b, int k, int *index,
		const char **why)
{
	*index = b->failed[k].index;
	*why = b->failed[k].why;
}

const char *ext_root(const struct ext_binding *b)
{
	return b->root;
}
