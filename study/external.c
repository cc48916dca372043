/*
 * This file contains the external solver adapter of external.h: the work
 * folder and input files of one design point, the process (a reaper per
 * run that kills every descendant, the solver in its own session with a
 * clean signal state, stdout and stderr capped on disk, a deadline), the
 * responses (stdout through the caller's parser, or a test left in the
 * folder analysed by signal/), one retry, the removal of the folders of
 * points that answered, and the record of failed points.
 *
 * eval runs on the evaluator's worker threads, one process per thread at
 * a time, so "parallel": N runs N solvers at once.  Everything a run
 * touches is its own (folder, pipes, socket, buffers); the failure list and the
 * counter of extra indices are shared under a mutex / atomically.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <ftw.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "external.h"
#include "../common/clock.h"
#include "../common/strbuf.h"
#include "../signal/figures.h"
#include "../signal/occupant.h"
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
	int fresh;                  /* root made by mkdtemp */
	int made;                   /* the named root did not exist */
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

/*
 * A run is two processes: the reaper R, forked here, and the solver S,
 * spawned by R.  R leaves the caller's session (setsid), marks itself the
 * subreaper of everything below it (PR_SET_CHILD_SUBREAPER: an orphan of
 * S's tree, even one that called setsid, becomes R's child), vforks S in
 * a session and process group of its own, with an empty signal mask and
 * every signal at its default disposition (the job thread's blocked
 * SIGINT/SIGTERM and the daemon's ignored SIGPIPE stay here), and waits
 * for S's exit or for a kill request on its socket.  Either way it then
 * kills S's group and every process it has inherited, until it has no
 * child left, tells the caller how S ended and exits: once R is gone, no
 * descendant of S is left.  The socket also closes when the caller dies,
 * which R takes as a kill request.
 *
 * The caller copies S's stdout and stderr from pipes into stdout.txt and
 * stderr.txt of the work folder, each capped at EXT_MAX_LOG (the rest is
 * read and dropped, counted in a note at the end), and stdout also into
 * memory (at most EXT_MAX_OUTPUT) for the JSON response.  S's exit is the
 * answer: whatever a background child of S still holds open, it is killed
 * by R, so the pipes then reach their end at once.
 */

/* R's report: how S ended. */
struct ext_msg {
	int kind;                   /* EXT_EXITED, EXT_KILLED, EXT_NOFORK */
	int status;                 /* wait status, or errno for EXT_NOFORK */
};
enum { EXT_EXITED = 1, EXT_KILLED, EXT_NOFORK };

extern char **environ;

/* The reaper's descriptors: 0-2 are S's, 3 the socket to the caller, 4
 * its signalfd (both closed in S before exec). */
enum { R_CTL = 3, R_SIG = 4 };

static void r_itoa(char *out, long v)
{
	char t[24];
	int n = 0;

	do
		t[n++] = (char)('0' + v % 10);
	while ((v /= 10) > 0);
	while (n)
		*out++ = t[--n];
	*out = 0;
}

/* SIGKILL to every pid in the text of fd (numbers separated by spaces);
 * the number of pids. */
static int kill_listed(int fd)
{
	char buf[4096];
	long pid = -1;
	ssize_t k;
	int n = 0;

	while ((k = read(fd, buf, sizeof buf)) > 0)
		for (ssize_t i = 0; i < k; i++) {
			if (buf[i] >= '0' && buf[i] <= '9') {
				pid = (pid < 0 ? 0 : pid * 10) + (buf[i] - '0');
				continue;
			}
			if (pid > 0 && kill((pid_t)pid, SIGKILL) == 0)
				n++;
			pid = -1;
		}
	if (pid > 0 && kill((pid_t)pid, SIGKILL) == 0)
		n++;
	return n;
}

/* The PPid of /proc/NAME/stat: the 4th field, after the ')' that ends
 * the command name. */
static long stat_ppid(const char *name)
{
	char path[64] = "/proc/", buf[512];
	int fd;
	ssize_t k;
	char *p = NULL;
	long v = 0;

	strcat(strcat(path, name), "/stat");
	if ((fd = open(path, O_RDONLY | O_CLOEXEC)) < 0)
		return -1;
	k = read(fd, buf, sizeof buf - 1);
	close(fd);
	if (k <= 0)
		return -1;
	buf[k] = 0;
	for (ssize_t i = k - 1; i >= 0 && !p; i--)
		if (buf[i] == ')')
			p = buf + i;
	if (!p || strlen(p) < 5)
		return -1;
	for (p += 4; *p >= '0' && *p <= '9'; p++)
		v = v * 10 + (*p - '0');
	return v;
}

/* SIGKILL to every child of R: from /proc/self/task/PID/children, or
 * (a kernel without it) by the PPid of every process in /proc. */
static void kill_children(void)
{
	char path[64] = "/proc/self/task/", num[24], buf[4096];
	pid_t self = getpid();
	int fd;

	r_itoa(num, self);
	strcat(strcat(path, num), "/children");
	if ((fd = open(path, O_RDONLY | O_CLOEXEC)) >= 0) {
		kill_listed(fd);
		close(fd);
		return;
	}
	if ((fd = open("/proc", O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0)
		return;
	for (long k; (k = syscall(SYS_getdents64, fd, buf, sizeof buf)) > 0;)
		for (long off = 0; off < k;) {
			struct {
				unsigned long long ino;
				long long off;
				unsigned short d_reclen;
				unsigned char type;
				char d_name[];
			} *d = (void *)(buf + off);
			off += d->d_reclen;
			if (d->d_name[0] >= '1' && d->d_name[0] <= '9' &&
			    stat_ppid(d->d_name) == self)
				kill((pid_t)atol(d->d_name), SIGKILL);
		}
	close(fd);
}

/* Kill S's group and every child R has or inherits, until none is left. */
static void kill_all(pid_t s)
{
	const struct timespec ms = {0, 1000000};

	for (;;) {
		pid_t w;
		int st;
		if (s > 0)
			kill(-s, SIGKILL);
		kill_children();
		while ((w = waitpid(-1, &st, WNOHANG)) > 0)
			;
		if (w < 0 && errno == ECHILD)
			return;
		nanosleep(&ms, NULL);
	}
}

/* S between vfork and exec: every signal at its default disposition (the
 * glibc-internal ones are handlers, which exec resets), none blocked, a
 * session of its own, in dir, without R's descriptors.  System calls
 * only: it shares R's memory until exec. */
static void solver(char **argv, const char *dir)
{
	struct sigaction sa;
	sigset_t none;

	memset(&sa, 0, sizeof sa);
	sa.sa_handler = SIG_DFL;
	for (int sig = 1; sig < NSIG; sig++)
		if (sig != SIGKILL && sig != SIGSTOP)
			sigaction(sig, &sa, NULL);
#if defined(__linux__) && (defined(__x86_64__) || defined(__aarch64__))
	/* glibc keeps the signals below SIGRTMIN for itself and refuses them
	 * to sigaction: one inherited ignored would stay so across exec */
	struct {
		void *handler;          /* SIG_DFL */
		unsigned long flags;
		void *restorer;
		unsigned long mask;
	} k = {0, 0, 0, 0};
	for (int sig = 32; sig < SIGRTMIN; sig++)
		syscall(SYS_rt_sigaction, sig, &k, NULL, sizeof k.mask);
#endif
	sigemptyset(&none);
	sigprocmask(SIG_SETMASK, &none, NULL);
	setsid();
	close(R_CTL);
	close(R_SIG);
	if (chdir(dir))
		_exit(126);
	execvp(argv[0], argv);
	_exit(127);
}

/* The reaper (above).  Only system calls until its end: the caller has
 * other threads.  Never returns. */
static void reaper(char **argv, const char *dir, int ctl, int out_w, int err_w)
{
	struct ext_msg m = {EXT_KILLED, 0};
	int hi[4];
	sigset_t all, w;
	pid_t s;

	/* 0-2 for S and the socket at 3, whatever numbers they had */
	hi[0] = open("/dev/null", O_RDONLY | O_CLOEXEC);
	hi[1] = out_w;
	hi[2] = err_w;
	hi[3] = ctl;
	for (int i = 0; i < 4; i++)
		if (hi[i] < 0 || (hi[i] = fcntl(hi[i], F_DUPFD_CLOEXEC, 10)) < 0)
			_exit(1);
	for (int i = 0; i < 4; i++)
		if (dup2(hi[i], i) < 0)
			_exit(1);
#ifdef SYS_close_range
	if (syscall(SYS_close_range, 4u, ~0u, 0u) < 0)
#endif
		for (int fd = 4; fd < 65536; fd++)
			close(fd);
	setsid();
	prctl(PR_SET_CHILD_SUBREAPER, 1);
	/* R itself takes signals only through its signalfd: SIGCHLD, and
	 * SIGTERM/SIGINT/SIGHUP as kill requests */
	sigfillset(&all);
	sigprocmask(SIG_SETMASK, &all, NULL);
	sigemptyset(&w);
	sigaddset(&w, SIGCHLD);
	sigaddset(&w, SIGTERM);
	sigaddset(&w, SIGINT);
	sigaddset(&w, SIGHUP);
	if (signalfd(-1, &w, SFD_NONBLOCK | SFD_CLOEXEC) != R_SIG)
		_exit(1);
	s = vfork();
	if (s == 0)
		solver(argv, dir);
	int done = 0;
	close(0);
	close(1);
	close(2);
	if (s < 0) {
		m.kind = EXT_NOFORK;
		m.status = errno;
		done = 1;
	}
	while (!done) {
		struct pollfd p[2] = {{R_CTL, POLLIN, 0}, {R_SIG, POLLIN, 0}};
		struct signalfd_siginfo si;
		int st;
		pid_t c;
		if (poll(p, 2, -1) < 0)
			continue;
		if (p[0].revents)
			break;                       /* a kill request, or no caller */
		int stop = 0;
		while (read(R_SIG, &si, sizeof si) == (ssize_t)sizeof si)
			if (si.ssi_signo != SIGCHLD)
				stop = 1;
		while ((c = waitpid(-1, &st, WNOHANG)) > 0)
			if (c == s) {
				m.kind = EXT_EXITED;
				m.status = st;
				done = 1;
			}
		if (stop)
			break;
	}
	kill_all(s);
	send(R_CTL, &m, sizeof m, MSG_NOSIGNAL);
	_exit(0);
}

/* Where one of S's streams goes: a file capped at EXT_MAX_LOG, and for
 * stdout the memory copy too. */
struct sink {
	int in;                     /* the pipe, -1 at its end */
	int file;                   /* -1: none */
	size_t on_disk, dropped;
	struct strbuf *mem;         /* NULL: none */
};

static void sink_read(struct sink *k)
{
	char buf[65536];
	ssize_t n = read(k->in, buf, sizeof buf);

	if (n < 0 && (errno == EINTR || errno == EAGAIN))
		return;
	if (n <= 0) {
		close(k->in);
		k->in = -1;
		return;
	}
	if (k->mem && k->mem->len + (size_t)n <= EXT_MAX_OUTPUT)
		strbuf_add(k->mem, buf, (size_t)n);
	size_t take = (size_t)n;
	ssize_t w = 0;
	if (k->on_disk + take > EXT_MAX_LOG)
		take = EXT_MAX_LOG - k->on_disk;
	if (k->file >= 0 && take && (w = write(k->file, buf, take)) > 0)
		k->on_disk += (size_t)w;
	k->dropped += (size_t)n - (size_t)(w > 0 ? w : 0);
}

/* The end of a stream: what is left in the pipe (every writer is gone),
 * then the note of what was dropped. */
static void sink_close(struct sink *k)
{
	double end = clock_mono_s() + 2;

	while (k->in >= 0 && clock_mono_s() < end) {
		struct pollfd p = {k->in, POLLIN, 0};
		if (poll(&p, 1, 100) > 0)
			sink_read(k);
	}
	if (k->in >= 0)
		close(k->in);
	if (k->file >= 0) {
		if (k->dropped) {
			char note[160];
			int l = snprintf(note, sizeof note, "\n[crashpulse: %zu more "
					 "bytes dropped: this file keeps at most "
					 "%d MiB]\n", k->dropped, EXT_MAX_LOG >> 20);
			if (write(k->file, note, (size_t)l) < 0)
				k->dropped = 0;
		}
		close(k->file);
	}
}

static int open_log(const char *dir, const char *name)
{
	char path[EXT_MAX_PATH + 64];

	snprintf(path, sizeof path, "%s/%s", dir, name);
	return open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW,
		    0644);
}

/* Run argv in dir: 0 with its stdout in out, or -1 with why. */
static int spawn(char **argv, const char *dir, double timeout_s,
		 struct strbuf *out, char *why)
{
	int sv[2], o[2], er[2], st = 0, late = 0, got = 0;
	struct ext_msg m = {0, 0};
	pid_t pid;

	if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv))
		return snprintf(why, EXT_WHY, "socketpair: %s", strerror(errno)), -1;
	if (pipe2(o, O_CLOEXEC) || pipe2(er, O_CLOEXEC)) {
		close(sv[0]);
		close(sv[1]);
		return snprintf(why, EXT_WHY, "pipe: %s", strerror(errno)), -1;
	}
	struct sink so = {o[0], open_log(dir, "stdout.txt"), 0, 0, out};
	struct sink se = {er[0], open_log(dir, "stderr.txt"), 0, 0, NULL};
	pid = fork();
	if (pid == 0)
		reaper(argv, dir, sv[1], o[1], er[1]);
	close(sv[1]);
	close(o[1]);
	close(er[1]);
	if (pid < 0) {
		close(sv[0]);
		so.mem = NULL;
		sink_close(&so);
		sink_close(&se);
		return snprintf(why, EXT_WHY, "fork: %s", strerror(errno)), -1;
	}
	double deadline = clock_mono_s() + timeout_s;
	while (!got) {
		double left = deadline - clock_mono_s();
		struct pollfd p[3] = {{sv[0], POLLIN, 0}, {so.in, POLLIN, 0},
				      {se.in, POLLIN, 0}};
		if (left <= 0 && !late) {
			late = 1;
			send(sv[0], "k", 1, MSG_NOSIGNAL);
		}
		if (poll(p, 3, late ? 1000 : (int)(left * 1000) + 1) < 0 &&
		    errno != EINTR)
			break;
		if (p[1].revents)
			sink_read(&so);
		if (p[2].revents)
			sink_read(&se);
		if (p[0].revents) {
			ssize_t k = recv(sv[0], &m, sizeof m, MSG_WAITALL);
			got = k == (ssize_t)sizeof m ? 1 : -1;
		}
	}
	close(sv[0]);
	while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
		;
	sink_close(&so);
	sink_close(&se);
	if (got < 0)
		return snprintf(why, EXT_WHY, "the run's reaper ended early (status "
				"%d)", st), -1;
	if (m.kind == EXT_NOFORK)
		return snprintf(why, EXT_WHY, "fork: %s", strerror(m.status)), -1;
	if (m.kind != EXT_EXITED && late)
		return snprintf(why, EXT_WHY, "timed out after %g s", timeout_s), -1;
	if (m.kind != EXT_EXITED)
		return snprintf(why, EXT_WHY, "stopped: its reaper got a signal"), -1;
	st = m.status;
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
	int v = select_vehicle(t);

	if (v < 0)
		return snprintf(why, EXT_WHY, "the test has no vehicle channel"), -1;
	if (figures_vehicle(&t->ch[v], v0, &fv, &e))
		return snprintf(why, EXT_WHY, "vehicle: %.180s", e.msg), -1;
	put(raw, "peak_vehicle_decel_g", fv.peak_decel_g);
	put(raw, "max_deformation_m", fv.dynamic_crush_m);
	/* the test's crush is the vehicle's whole travel (SPEC 13): what a
	 * model's max_vehicle_travel_m measures */
	put(raw, "max_vehicle_travel_m", fv.dynamic_crush_m);
	put(raw, "rebound_velocity_kmh", fv.rebound_velocity_kmh);
	/* the first occupant's head, never another's (SPEC 13) */
	struct occupant *occ = xcalloc(OCC_MAX, sizeof(*occ));
	int n_occ = occupants_find(t, occ, OCC_MAX);
	if (n_occ)
		occupant_figures(t, &occ[0]);
	if (!n_occ || !occ[0].head_st.ok) {
		int failed = n_occ && occ[0].head_st.error;
		if (failed)
			snprintf(why, EXT_WHY, "head: %.180s", occ[0].head_st.reason);
		free(occ);
		return failed ? -1 : 0;
	}
	fh = occ[0].head;
	free(occ);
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

static int rm_entry(const char *path, const struct stat *st, int flag,
		    struct FTW *f)
{
	(void)st;
	(void)f;
	return flag == FTW_DP ? rmdir(path) : unlink(path);
}

/* path and everything in it, symbolic links not followed. */
static void remove_tree(const char *path)
{
	nftw(path, rm_entry, 16, FTW_DEPTH | FTW_PHYS | FTW_MOUNT);
}

/* ---- one design point ---- */

/* The folder of attempt `attempt` at point index, into dir. */
static void folder(const struct ext_binding *b, int index, int attempt,
		   char *dir)
{
	snprintf(dir, EXT_MAX_PATH + 32, "%s/point-%04d%s", b->root, index,
		 attempt ? "-retry" : "");
}

/* The folder and input files of attempt `attempt` at x, into dir. */
static int prepare(const struct ext_binding *b, const double *x, int index,
		   int attempt, char *dir, char *design, char *why)
{
	char k[EXT_MAX_PATH + 40];

	folder(b, index, attempt, dir);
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

/* A point that has its response leaves no folder (its first attempt's
 * either, after a retry), unless keep_workdirs; a failed one keeps both. */
static void drop_folders(const struct ext_binding *b, int index, int retried)
{
	char dir[EXT_MAX_PATH + 32];

	if (b->x->keep_workdirs)
		return;
	for (int a = 0; a <= retried; a++) {
		folder(b, index, a, dir);
		remove_tree(dir);
	}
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
	if (run_once(b, x, index, 0, raw, first) == 0) {
		drop_folders(b, index, 0);
		return 0;
	}
	if (run_once(b, x, index, 1, raw, why) == 0) {
		drop_folders(b, index, 1);
		return 0;
	}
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

const char *ext_work_root(void)
{
	const char *r = getenv("CRASHPULSE_WORK_ROOT");

	if (!r || !*r)
		r = getenv("TMPDIR");
	return r && *r ? r : "/tmp";
}

/* path with empty and "." components dropped into out (n bytes); -1 at a
 * ".." component (refuse: 1) or when out is too small. */
static int normalize(const char *path, char *out, size_t n, int refuse)
{
	size_t len = 0;

	out[0] = 0;
	if (*path == '/' && n > 1)
		out[len++] = '/', out[len] = 0;
	while (*path) {
		size_t l = strcspn(path, "/");
		if ((l == 1 && path[0] == '.') || l == 0) {
			path += l + (path[l] == '/');
			continue;
		}
		if (l == 2 && path[0] == '.' && path[1] == '.' && refuse)
			return -1;
		if (len + (len && out[len - 1] != '/') + l + 1 > n)
			return -2;
		if (len && out[len - 1] != '/')
			out[len++] = '/';
		memcpy(out + len, path, l);
		out[len += l] = 0;
		path += l + (path[l] == '/');
	}
	return 0;
}

int ext_workdir_path(const char *workdir, char *out, size_t n, struct err *e)
{
	char root[EXT_MAX_PATH], rel[EXT_MAX_PATH];
	const char *r = ext_work_root();
	size_t rl;
	int rc;

	if (normalize(r, root, sizeof root, 0))
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "the work root "
				 "'%.100s' is too long", r);
	rc = normalize(workdir, rel, sizeof rel, 1);
	if (rc == -1)
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' must not have a '..' component: it is a "
				 "folder under the work root %.100s ($CRASHPULSE_WORK_ROOT, "
				 "else $TMPDIR, else /tmp)", root);
	if (rc || !rel[0])
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' must name a folder (at most %d bytes)",
				 EXT_MAX_PATH - 1);
	if (rel[0] != '/') {
		if (snprintf(out, n, "%s%s%s", root, strcmp(root, "/") ? "/" : "",
			     rel) >= (int)n)
			return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
					 "workdir' under the work root is longer than "
					 "%zu bytes", n - 1);
		return 0;
	}
	rl = strlen(root);
	if (strcmp(root, "/") && (strncmp(rel, root, rl) ||
				  (rel[rl] != '/' && rel[rl] != 0)))
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' %.100s is outside the work root %.100s "
				 "($CRASHPULSE_WORK_ROOT, else $TMPDIR, else /tmp): give "
				 "a folder under it, or a relative path", rel, root);
	if (strlen(rel) >= n)
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' is longer than %zu bytes", n - 1);
	strcpy(out, rel);
	return 0;
}

/* mkdir -p of path's components below the work root. */
static int make_dirs(const char *path)
{
	char p[EXT_MAX_PATH];

	snprintf(p, sizeof p, "%s", path);
	for (char *c = p + 1; *c; c++)
		if (*c == '/') {
			*c = 0;
			if (mkdir(p, 0755) && errno != EEXIST)
				return -1;
			*c = '/';
		}
	return mkdir(p, 0755) && errno != EEXIST ? -1 : 0;
}

static int make_root(struct ext_binding *b, struct err *e)
{
	const char *wr = ext_work_root();
	char path[EXT_MAX_PATH], real[PATH_MAX], real_wr[PATH_MAX];
	size_t l;

	if (!b->x->root[0]) {
		snprintf(b->root, sizeof(b->root), "%s/crashpulse-ext-XXXXXX", wr);
		if (!mkdtemp(b->root))
			return err_set(e, ERR_INTERNAL, "cannot make a work folder in "
				       "%.100s: %s", wr, strerror(errno));
		b->fresh = 1;
		return 0;
	}
	if (ext_workdir_path(b->x->root, path, sizeof path, e))
		return -1;
	b->made = access(path, F_OK) != 0;
	if (make_dirs(path))
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "cannot "
				 "make '%.100s': %s", path, strerror(errno));
	/* a symbolic link on the way must not lead out of the work root */
	if (!realpath(path, real) || !realpath(wr, real_wr))
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "cannot "
				 "resolve '%.100s': %s", path, strerror(errno));
	l = strlen(real_wr);
	if (strcmp(real_wr, "/") && (strncmp(real, real_wr, l) ||
				     (real[l] != '/' && real[l] != 0)))
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' %.100s leads to %.100s, outside the work "
				 "root %.100s", path, real, real_wr);
	if (strlen(real) >= sizeof b->root)
		return err_field(e, ERR_UNUSABLE, "evaluator.workdir", "'evaluator."
				 "workdir' is longer than %zu bytes",
				 sizeof b->root - 1);
	strcpy(b->root, real);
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
	/* a fresh root goes with the study when every point answered; a
	 * named one made here, when the points left it empty */
	if (b->root[0] && !b->x->keep_workdirs) {
		if (b->fresh && !b->n_failed)
			remove_tree(b->root);
		else if (b->made)
			rmdir(b->root);
	}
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
