/*
 * external.h - the external solver adapter (SPEC 10): an optim/ problem
 * whose eval runs one process per design point (an FE solver such as
 * LS-DYNA or OpenRadioss, or any program) in its own work folder and
 * reads the point's metrics back.
 *
 * The command is run with no shell, in a session and process group of its
 * own below a reaper process that kills every descendant when the run
 * ends (no process of a run outlives it), with an empty signal mask and
 * default signal dispositions, in the folder {root}/point-NNNN; its
 * stdout and stderr go to stdout.txt and stderr.txt there, each capped at
 * EXT_MAX_LOG.  The root lies under the work root (ext_work_root); a
 * point's folders are removed once it has its response, unless
 * keep_workdirs.  In each
 * argument {design} becomes the path of a JSON file holding the design
 * point ({"lambda1": 0.3, ...}), {workdir} the folder and {index} the
 * point's number (0-based, in the order points are asked for).  With a
 * keyword template, {workdir}/main.k is an LS-DYNA *PARAMETER block with
 * the design's values followed by the template's text.
 *
 * Responses: EXT_JSON, the process's stdout is a JSON object -- its
 * "metrics" member if it has one, else the object itself -- of metric
 * names (metric_names[]) to numbers, read when the process exits
 * (whatever a background child holds open); EXT_ISOMME / EXT_CSV, the test the
 * run leaves in its folder (the first *.mme, or the first *.csv), analysed
 * as SPEC 9 does (signal/figures.h).  A run that exits non-zero, is
 * killed, outlives timeout_s (its process group is killed), or leaves no
 * usable response is retried once; then the point fails (counted
 * infeasible) and its reason is kept for the result.
 */
#ifndef CRASHPULSE_EXTERNAL_H
#define CRASHPULSE_EXTERNAL_H

#include "optimize.h"

enum ext_responses { EXT_JSON, EXT_ISOMME, EXT_CSV };

enum {
	EXT_MAX_ARGS = 32,
	EXT_MAX_ARG = 512,
	EXT_MAX_PATH = 1024,
	EXT_MAX_PARALLEL = 64,
	EXT_MAX_OUTPUT = 4 << 20,  /* stdout bytes read of one run */
	EXT_MAX_LOG = 16 << 20     /* bytes kept of stdout.txt, of stderr.txt */
};

/* A metric the solver did not give (finite: the evaluator counts a
 * non-finite output as a failed point); encoders print it as null. */
#define EXT_MISSING OPTIM_FAILED

/* Parse a run's stdout (len bytes, NUL-terminated) into raw[nr] indexed
 * like metric_names[] (EXT_MISSING where absent): 0, or -1 with a reason
 * in why (n bytes).  Supplied by the layer that knows JSON (api/). */
typedef int (*ext_parse_fn)(const char *text, size_t len, double *raw,
			    int nr, char *why, size_t n);

struct ext_spec {
	int argc;
	char argv[EXT_MAX_ARGS][EXT_MAX_ARG];
	enum ext_responses responses;
	double timeout_s;                   /* > 0 */
	char keyword_template[EXT_MAX_PATH]; /* "" none */
	int parallel;                       /* runs at a time, >= 1 */
	char root[EXT_MAX_PATH];            /* "" a fresh folder in the work
					     * root; else a folder under it */
	int keep_workdirs;                  /* 0: a point's folders go once it
					     * has its response */
	ext_parse_fn parse_json;            /* for EXT_JSON */
};

struct ext_binding;

/* The folder every run's folder lies under: $CRASHPULSE_WORK_ROOT, else
 * $TMPDIR, else /tmp (borrowed). */
const char *ext_work_root(void);
/* workdir (x->root) as a path under the work root into out (n bytes): a
 * relative one is taken from the work root, an absolute one must lie
 * under it, and neither may have a '..' component.  Lexical only (no
 * I/O): 0, or -1 with e set (422 on evaluator.workdir). */
int ext_workdir_path(const char *workdir, char *out, size_t n, struct err *e);

/* s with its variables bound to the solver as an optim/ problem into p
 * (bounds, objectives and constraints as opt_bind gives them; raw
 * outputs every metric of metric_names[], NAN where the solver gave
 * none).  NULL with e set when the work root cannot be made or the
 * template cannot be read. */
struct ext_binding *ext_bind(const struct ext_spec *x,
			     const struct opt_problem *s,
			     struct optim_problem *p, struct err *e);
/* NULL-safe. */
void ext_binding_free(struct ext_binding *b);
/* The design's N points (x, borrowed until the binding is freed): a
 * point found there runs as {index} = its row; any other point (a
 * verification) as N, N + 1, ... in the order asked for. */
void ext_set_design(struct ext_binding *b, const double *x, int N);

/* The failures so far: how many points failed, and point k's design
 * index (from {index}) and reason (borrowed). */
int ext_n_failed(const struct ext_binding *b);
void ext_failed(const struct ext_binding *b, int k, int *index,
		const char **why);
/* The work root (borrowed). */
const char *ext_root(const struct ext_binding *b);

#endif
