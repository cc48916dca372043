/*
 * This file contains the executors (executor.h): the defaults, the
 * shard arithmetic and the Slurm job-array driver.  Slurm is driven
 * through its commands (sbatch, squeue, scancel) run with fork/exec, so
 * the program links nothing of Slurm's and runs where it is absent.
 *
 * A shard is finished when its output file exists (the task renames it
 * into place as its last act), so the folder, not the scheduler's
 * accounting, is the record of what is done.  Which unfinished tasks
 * failed: when sacct answers (accounting through slurmdbd), a task it
 * says ended in any state but COMPLETED; one it says COMPLETED is given
 * SLURM_OUTPUT_GRACE_POLLS polls for its output to show (a shared
 * filesystem's attribute cache) instead of being run again; one it does
 * not know yet goes by squeue.  Without accounting (small sites, the
 * test cluster: "accounting storage is disabled"), squeue says which
 * tasks are still pending or running and a task neither live nor
 * finished failed.  The source in use is logged whenever it changes.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "executor.h"

struct executor executor_default;

const char *const executor_work_names[WORK_N_KINDS] = {
	[WORK_SWEEP] = "sweep",
	[WORK_DESIGN_POINTS] = "design-points",
	[WORK_EXTERNAL_RUNS] = "external-runs",
};

int executor_work_kind(const char *dir, struct err *e)
{
	char path[PATH_MAX + 16], name[32] = "";
	snprintf(path, sizeof path, "%s/kind", dir);
	FILE *f = fopen(path, "r");
	if (!f)
		return WORK_SWEEP;
	int got = fscanf(f, "%31s", name);
	fclose(f);
	for (int k = 0; got == 1 && k < WORK_N_KINDS; k++)
		if (!strcmp(name, executor_work_names[k]))
			return k;
	return err_set(e, ERR_BAD_INPUT, "'%s' names no kind of work (sweep, design-points, "
		       "external-runs)", path);
}

static void env_copy(char *dst, size_t cap, const char *name)
{
	const char *v = getenv(name);
	snprintf(dst, cap, "%s", v ? v : "");
}

void executor_init(struct executor *x)
{
	char self[PATH_MAX];
	ssize_t n;

	memset(x, 0, sizeof *x);
	x->kind = EXECUTOR_LOCAL;
	env_copy(x->slurm.partition, sizeof x->slurm.partition, "SLURM_PARTITION");
	env_copy(x->slurm.account, sizeof x->slurm.account, "SLURM_ACCOUNT");
	env_copy(x->slurm.time, sizeof x->slurm.time, "SLURM_TIMELIMIT");
	const char *c = getenv("SLURM_CPUS_PER_TASK");
	x->slurm.cpus = c && atoi(c) > 0 ? atoi(c) : 1;
	const char *p = getenv("CRASHPULSE_SLURM_POLL_S");
	x->slurm.poll_s = p && atof(p) >= 0.1 ? atof(p) : 2;
	/* crashpulsed and crashpulse are built and installed side by side */
	n = readlink("/proc/self/exe", self, sizeof self - 1);
	self[n > 0 ? n : 0] = 0;
	char *slash = strrchr(self, '/');
	if (slash)
		snprintf(x->slurm.binary, sizeof x->slurm.binary, "%.*s/crashpulse",
			 (int)(slash - self), self);
	else
		snprintf(x->slurm.binary, sizeof x->slurm.binary, "crashpulse");
}

int executor_set_kind(struct executor *x, const char *name, struct err *e)
{
	static const struct {
		const char *name;
		enum executor_kind kind;
	} kinds[] = {{"local", EXECUTOR_LOCAL}, {"slurm", EXECUTOR_SLURM}};

	for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
		if (strcmp(name, kinds[i].name) == 0) {
			x->kind = kinds[i].kind;
			return 0;
		}
	return err_field(e, ERR_BAD_INPUT, "executor", "'--executor' must be local or slurm, "
			 "got '%s'", name);
}

int executor_shards(const struct executor *x, long total)
{
	long n = x->shards > 0 ? x->shards : (total + 9999) / 10000;
	if (n > total)
		n = total;
	return n < 1 ? 1 : n > 1000 ? 1000 : (int)n;
}

void executor_shard_path(const char *dir, int k, char *out, size_t cap)
{
	snprintf(out, cap, "%s/out/%d.jsonl", dir, k);
}

/* Run argv, its stdout into out (cap bytes, NUL-terminated, may be
 * cut), its stderr to ours unless quiet; the exit status, or -1 when it
 * could not run. */
static int run_cmd(char *const argv[], char *out, size_t cap, int quiet)
{
	int fd[2];
	if (pipe(fd) < 0)
		return -1;
	pid_t pid = fork();
	if (pid < 0) {
		close(fd[0]);
		close(fd[1]);
		return -1;
	}
	if (pid == 0) {
		dup2(fd[1], 1);
		int null = quiet ? open("/dev/null", O_WRONLY) : -1;
		if (null >= 0)
			dup2(null, 2);
		close(fd[0]);
		close(fd[1]);
		execvp(argv[0], argv);
		_exit(127);
	}
	close(fd[1]);
	size_t len = 0;
	ssize_t r;
	char sink[512];
	while ((r = read(fd[0], len + 1 < cap ? out + len : sink,
			 len + 1 < cap ? cap - 1 - len : sizeof sink)) > 0 ||
	       (r < 0 && errno == EINTR))
		if (r > 0 && len + 1 < cap)
			len += (size_t)r;
	close(fd[0]);
	if (cap)
		out[len] = 0;
	int st;
	while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
		;
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int write_file(const char *path, const char *text, mode_t mode,
		      struct err *e)
{
	FILE *f = fopen(path, "w");
	if (!f || fputs(text, f) < 0 || fclose(f) != 0)
		return err_set(e, ERR_INTERNAL, "slurm: cannot write '%s': %s", path, strerror(errno));
	chmod(path, mode);
	return 0;
}

/* kind, shards, task.sh and the out/ and log/ folders. */
static int prepare(const struct executor *x, int n, struct err *e)
{
	char path[PATH_MAX + 32], text[PATH_MAX * 3];

	snprintf(path, sizeof path, "%s/out", x->work_dir);
	mkdir(path, 0777);
	snprintf(path, sizeof path, "%s/log", x->work_dir);
	mkdir(path, 0777);
	/* a fresh array: an output left by an earlier run of the folder
	 * would read as a finished shard */
	for (int k = 0; k < n; k++) {
		executor_shard_path(x->work_dir, k, path, sizeof path);
		unlink(path);
	}
	snprintf(path, sizeof path, "%s/shards", x->work_dir);
	snprintf(text, sizeof text, "%d\n", n);
	if (write_file(path, text, 0644, e) < 0)
		return -1;
	snprintf(path, sizeof path, "%s/kind", x->work_dir);
	snprintf(text, sizeof text, "%s\n", executor_work_names[x->work]);
	if (write_file(path, text, 0644, e) < 0)
		return -1;
	/* sbatch's --export default (ALL) is a site setting (SBATCH_EXPORT):
	 * the one variable that gates external commands is set here */
	snprintf(path, sizeof path, "%s/task.sh", x->work_dir);
	snprintf(text, sizeof text, "#!/bin/sh\n# one shard of a crashpulse study\n"
		 "%sexec '%s' shard '%s' \"$SLURM_ARRAY_TASK_ID\"\n",
		 x->pass_external ? "CRASHPULSE_ALLOW_EXTERNAL=1\nexport CRASHPULSE_ALLOW_EXTERNAL\n"
		 : "unset CRASHPULSE_ALLOW_EXTERNAL\n", x->slurm.binary, x->work_dir);
	return write_file(path, text, 0755, e);
}

/* sbatch the tasks named by list ("0-7" or "1,5"); *id the job id. */
static int submit(const struct executor *x, const char *list, long *id,
		  struct err *e)
{
	const struct slurm_opts *o = &x->slurm;
	char arr[4096], out[256], logp[PATH_MAX + 32], task[PATH_MAX + 32];
	char part[96], acct[96], tm[64], cpus[32];
	char *argv[16];
	int a = 0;

	snprintf(arr, sizeof arr, "--array=%s", list);
	snprintf(logp, sizeof logp, "--output=%s/log/%%A_%%a.out", x->work_dir);
	snprintf(task, sizeof task, "%s/task.sh", x->work_dir);
	snprintf(cpus, sizeof cpus, "--cpus-per-task=%d", o->cpus);
	argv[a++] = "sbatch";
	argv[a++] = "--parsable";
	argv[a++] = "--job-name=crashpulse";
	argv[a++] = arr;
	argv[a++] = logp;
	argv[a++] = cpus;
	if (o->partition[0])
		snprintf(part, sizeof part, "--partition=%s", o->partition), argv[a++] = part;
	if (o->account[0])
		snprintf(acct, sizeof acct, "--account=%s", o->account), argv[a++] = acct;
	if (o->time[0])
		snprintf(tm, sizeof tm, "--time=%s", o->time), argv[a++] = tm;
	argv[a++] = task;
	argv[a] = NULL;
	int rc = run_cmd(argv, out, sizeof out, 0);
	*id = atol(out);        /* "--parsable": "ID" or "ID;cluster" */
	if (rc != 0 || *id <= 0)
		return err_set(e, ERR_UPSTREAM, "slurm: sbatch %s failed (exit %d)%s%s", arr, rc,
			       out[0] ? ": " : "", out);
	return 0;
}

/* Mark live[k] for every task of the job ids still pending or running.
 * squeue prints one index ("3"), or a range of pending ones ("[0-3]",
 * "0-3%2") per line. */
static void live_tasks(long a, long b, int n, char *live)
{
	char ids[64], out[1 << 16];
	char *argv[] = {"squeue", "-h", "-r", "-o", "%K", "-j", ids, NULL};

	memset(live, 0, (size_t)n);
	if (b > 0)
		snprintf(ids, sizeof ids, "%ld,%ld", a, b);
	else
		snprintf(ids, sizeof ids, "%ld", a);
	if (run_cmd(argv, out, sizeof out, 1) != 0)
		return;         /* ended and purged: none live */
	for (char *p = out; *p;) {
		p += strspn(p, "[ \t\n,");
		if (!*p)
			break;
		char *end;
		long lo = strtol(p, &end, 10), hi = lo;
		if (end == p) {
			p++;
			continue;
		}
		if (*end == '-')
			hi = strtol(end + 1, &end, 10);
		for (long k = lo; k <= hi && k < n; k++)
			if (k >= 0)
				live[k] = 1;
		p = end + strcspn(end, ",\n");
	}
}

static int shard_done(const char *dir, int k)
{
	char path[PATH_MAX + 32];
	struct stat st;
	executor_shard_path(dir, k, path, sizeof path);
	return stat(path, &st) == 0;
}



/* The driver's state, checkpointed as text: "A R FLAGS" with the array
 * id, the resubmission's id (0: none yet) and one '0'/'1' per shard
 * (resubmitted once already). */
struct slurm_run {
	long array, retry;
	char *retried, *live, *acct;
	int *grace;             /* polls a completed task's output is awaited */
	int n;
	int source;             /* -1 not probed, 0 squeue + folder, 1 sacct */
};

static void save(const struct slurm_run *s, const struct study_ctx *ctx)
{
	if (!ctx->checkpoint)
		return;
	size_t cap = (size_t)s->n + 64;
	char *t = xmalloc(cap);
	int len = snprintf(t, cap, "%ld %ld ", s->array, s->retry);
	memcpy(t + len, s->retried, (size_t)s->n);
	ctx->checkpoint(ctx->ud, t, (size_t)len + (size_t)s->n);
	free(t);
}

static void load(struct slurm_run *s, const struct study_ctx *ctx)
{
	char buf[64];
	if (!ctx->resume || ctx->resume_len < 4 || ctx->resume_len > (size_t)s->n + 63)
		return;
	size_t head = ctx->resume_len - (size_t)s->n;
	if (head >= sizeof buf)
		return;
	memcpy(buf, ctx->resume, head);
	buf[head] = 0;
	if (sscanf(buf, "%ld %ld", &s->array, &s->retry) != 2)
		s->array = s->retry = 0;
	else
		memcpy(s->retried, (const char *)ctx->resume + head, (size_t)s->n);
}

static void cancel(const struct slurm_run *s)
{
	char a[32], b[32], out[256];
	char *argv[] = {"scancel", a, s->retry > 0 ? b : NULL, NULL};
	snprintf(a, sizeof a, "%ld", s->array);
	snprintf(b, sizeof b, "%ld", s->retry);
	run_cmd(argv, out, sizeof out, 0);
}

/* ---- which tasks failed: sacct when it answers, else squeue + folder ---- */

/* A task's state as sacct prints it, by the first word: live (still to
 * end), completed, or ended otherwise (failed, cancelled, timeout, node
 * failure, out of memory, preempted, ...). */
static char state_class(const char *st)
{
	static const char *const live[] = {"PENDING", "RUNNING", "REQUEUED",
		"RESIZING", "SUSPENDED", "CONFIGURING", "COMPLETING", "REQUEUE_HOLD",
		"REQUEUE_FED", "SIGNALING", "STAGE_OUT", "STOPPED", NULL};
	size_t len = strcspn(st, " |\n");

	if (len == 9 && !strncmp(st, "COMPLETED", 9))
		return 'C';
	for (int i = 0; live[i]; i++)
		if (strlen(live[i]) == len && !strncmp(st, live[i], len))
			return 'L';
	return 'F';
}

/* One line "ID_K|STATE" (or "ID_[0-3]|PENDING") of job id into state[]. */
static void sacct_line(const char *p, long id, int n, char *state)
{
	char *end;
	if (strtol(p, &end, 10) != id || *end != '_')
		return;
	p = end + 1 + (end[1] == '[');
	long lo = strtol(p, &end, 10), hi = lo;
	if (end == p)
		return;
	if (*end == '-')
		hi = strtol(end + 1, &end, 10);
	const char *bar = strchr(end, '|');
	for (long k = lo; bar && k <= hi && k < n; k++)
		if (k >= 0)
			state[k] = state_class(bar + 1);
}

/* The states of the tasks of the array a and its resubmission b (0:
 * none) from accounting, each 'L', 'C', 'F' or 0 (not known to it yet);
 * a task resubmitted (retried[k] '1') goes by b's run only.  -1 when
 * sacct does not answer (no slurmdbd: "accounting storage is
 * disabled"). */
static int sacct_states(long a, long b, int n, const char *retried, char *state)
{
	char ids[64], out[1 << 16];
	char *argv[] = {"sacct", "-n", "-X", "-P", "-o", "JobID,State", "-j", ids, NULL};

	memset(state, 0, (size_t)n);
	snprintf(ids, sizeof ids, b > 0 ? "%ld,%ld" : "%ld", a, b);
	if (run_cmd(argv, out, sizeof out, 1) != 0)
		return -1;
	for (int pass = 0; pass < (b > 0 ? 2 : 1); pass++) {
		for (int k = 0; pass && k < n; k++)
			if (retried[k] == '1')
				state[k] = 0;
		for (char *p = out; *p; p += strcspn(p, "\n"), p += *p == '\n')
			sacct_line(p, pass ? b : a, n, state);
	}
	return 0;
}


/* Polls a task that sacct says COMPLETED may take to show its output
 * (a shared filesystem's attribute cache), and that a task gone from
 * squeue may take to reach accounting, before it counts as failed. */
enum { SLURM_OUTPUT_GRACE_POLLS = 30, SLURM_ACCT_LAG_POLLS = 5 };

static void say_source(struct slurm_run *s, int source)
{
	if (s->source == source)
		return;
	s->source = source;
	fprintf(stderr, "slurm: failed tasks detected by %s\n", source ?
		"sacct (accounting)" : "squeue and the work folder (sacct does not "
		"answer: no accounting database)");
}

/* 1 if shard k (not finished) is to be resubmitted (why: the reason). */
static int task_failed(struct slurm_run *s, int k, const char **why)
{
	*why = "neither pending, running nor finished";
	if (s->source == 1 && s->acct[k] == 'L')
		return 0;
	if (s->source == 1 && s->acct[k] == 'F') {
		*why = "sacct: ended without completing";
		return 1;
	}
	if (s->source == 1 && s->acct[k] == 'C') {
		*why = "sacct: COMPLETED, but its output never appeared";
		return ++s->grace[k] > SLURM_OUTPUT_GRACE_POLLS;
	}
	if (s->live[k])
		return 0;
	return s->source != 1 || ++s->grace[k] > SLURM_ACCT_LAG_POLLS;
}
/* One poll: count the finished shards; resubmit (once) the failed ones.
 * Returns finished shards, or -1 with e set. */
static int poll_once(const struct executor *x, struct slurm_run *s,
		     const struct study_ctx *ctx, struct err *e)
{
	char list[4096];
	size_t len = 0;
	int done = 0, again = 0;
	const char *why, *reason = "";

	say_source(s, sacct_states(s->array, s->retry, s->n, s->retried, s->acct) == 0);
	live_tasks(s->array, s->retry, s->n, s->live);
	for (int k = 0; k < s->n; k++) {
		if (shard_done(x->work_dir, k)) {
			done++;
			continue;
		}
		if (!task_failed(s, k, &why))
			continue;
		if (s->retried[k] == '1')
			return err_set(e, ERR_UPSTREAM, "slurm: shard %d of job %ld failed twice, "
				       "%s (see %s/log/)", k, s->array, why, x->work_dir);
		if (len + 16 < sizeof list) {
			reason = why;
			len += (size_t)snprintf(list + len, sizeof list - len, "%s%d",
						again ? "," : "", k);
			s->retried[k] = '1';
			s->grace[k] = 0;
			again++;
		}
	}
	if (again) {
		long id;
		fprintf(stderr, "slurm: resubmitting %d failed task(s) of job %ld: %s "
			"(%s%s)\n", again, s->array, list, again > 1 ? "the last: " : "",
			reason);
		if (submit(x, list, &id, e) < 0)
			return -1;
		s->retry = id;
		save(s, ctx);
	}
	return done;
}

int executor_slurm_run(const struct executor *x, int n,
		       const struct study_ctx *ctx, struct err *e)
{
	struct slurm_run s = {.n = n, .source = -1};
	char range[32];
	int rc = -1, done = 0;
	struct timespec t0;

	clock_gettime(CLOCK_MONOTONIC, &t0);
	s.retried = xmalloc((size_t)n);
	s.live = xmalloc((size_t)n);
	s.acct = xmalloc((size_t)n);
	s.grace = xcalloc((size_t)n, sizeof *s.grace);
	memset(s.retried, '0', (size_t)n);
	load(&s, ctx);
	if (!s.array) {
		snprintf(range, sizeof range, "0-%d", n - 1);
		if (prepare(x, n, e) < 0 || submit(x, range, &s.array, e) < 0)
			goto out;
		save(&s, ctx);
	}
	fprintf(stderr, "slurm: job array %ld, %d task(s), work folder %s\n",
		s.array, n, x->work_dir);
	while ((done = poll_once(x, &s, ctx, e)) >= 0) {
		struct timespec t;
		clock_gettime(CLOCK_MONOTONIC, &t);
		double el = (double)(t.tv_sec - t0.tv_sec) + (t.tv_nsec - t0.tv_nsec) / 1e9;
		struct study_progress p = {.done = done, .planned = n, .n_stages = 1,
					   .elapsed_s = el, .eta_s = -1};
		study_report(ctx, &p);
		if (done == n) {
			rc = 0;
			break;
		}
		for (double w = 0; w < x->slurm.poll_s; w += 0.1) {
			if (study_cancelled(ctx)) {
				if (x->stop_only && x->stop_only(x->stop_ud)) {
					err_set(e, ERR_CANCELLED, "stopped; job array %ld left "
						"running", s.array);
					goto out;
				}
				cancel(&s);
				err_set(e, ERR_CANCELLED, "cancelled: scancel %ld", s.array);
				goto out;
			}
			nanosleep(&(struct timespec){0, 100000000}, NULL);
		}
	}
out:
	free(s.retried);
	free(s.live);
	free(s.acct);
	free(s.grace);
	return rc;
}

int executor_folder(const struct executor *base, const char *sub,
		    struct executor *out, struct err *e)
{
	*out = *base;
	if (!base->work_dir[0])
		return err_set(e, ERR_BAD_INPUT, "slurm: --executor slurm needs --work-dir "
			       "DIR (a folder every node sees at the same path)");
	if (snprintf(out->work_dir, sizeof out->work_dir, "%s%s%s", base->work_dir,
		     sub ? "/" : "", sub ? sub : "") >= (int)sizeof out->work_dir)
		return err_set(e, ERR_INTERNAL, "slurm: the work folder's path is too long");
	return 0;
}

/* WORKDIR/spec.json, through a .part file renamed into place. */
static int write_spec(const char *dir, const char *spec, struct err *e)
{
	char path[PATH_MAX + 16], part[PATH_MAX + 24];
	size_t len = strlen(spec);

	mkdir(dir, 0777);
	snprintf(path, sizeof path, "%s/spec.json", dir);
	snprintf(part, sizeof part, "%s.part", path);
	FILE *f = fopen(part, "w");
	int ok = f && fwrite(spec, 1, len, f) == len;
	if (f && fclose(f) != 0)
		ok = 0;
	if (!ok || rename(part, path) != 0) {
		int errnum = errno;
		if (f)
			unlink(part);
		return err_set(e, ERR_BAD_INPUT, "slurm: cannot write '%s' (the work "
			       "folder must exist or be creatable, on a filesystem every "
			       "node shares): %s", path, strerror(errnum));
	}
	return 0;
}

/* Shard k's output, line by line, into rd. */
static int read_back(const char *dir, int k, const struct executor_reader *rd,
		     struct err *e)
{
	char path[PATH_MAX + 32], *line = NULL;
	size_t cap = 0;
	ssize_t len;
	int rc = 0;

	executor_shard_path(dir, k, path, sizeof path);
	FILE *f = fopen(path, "r");
	if (!f)
		return err_set(e, ERR_INTERNAL, "slurm: shard output '%s' is gone", path);
	while (rc == 0 && (len = getline(&line, &cap, f)) > 0)
		rc = rd->line(rd->ud, k, line, (size_t)len, e);
	if (rc == 0 && ferror(f))
		rc = err_set(e, ERR_INTERNAL, "slurm: cannot read '%s'", path);
	free(line);
	fclose(f);
	if (rc == 0 && rd->shard_end)
		rc = rd->shard_end(rd->ud, k, e);
	return rc;
}

int executor_run_folder(const struct executor *x, const char *spec, int n,
			const struct study_ctx *ctx,
			const struct executor_reader *rd, struct err *e)
{
	if (write_spec(x->work_dir, spec, e) < 0 || executor_slurm_run(x, n, ctx, e) < 0)
		return -1;
	if (rd->begin && rd->begin(rd->ud, e) < 0)
		return -1;
	for (int k = 0; k < n; k++)
		if (read_back(x->work_dir, k, rd, e) < 0)
			return -1;
	return 0;
}
