/*
 * job.h - the job kinds (optimization, sweep, calibration, sensitivity;
 * doe for the CLI) as the hosts that run them see them: the daemon's job
 * workers (server/jobs.c) and the CLI (cli/optimize.c, cli/doe.c,
 * cli_run_job in cli/calibrate.c).
 *
 * The contract: a job kind is split in two.
 *  - Its *codec*, here in api/: validate (a request body -> the canonical
 *    problem: defaults filled, hashed for the cache, so the same problem
 *    is the same job id and the same stored result), cost (planned
 *    evaluations, for budget limits), decode (canonical JSON -> the
 *    study's problem struct), encode (the study's result struct -> the
 *    result JSON), snapshot (a progress snapshot -> JSON), tag (the name
 *    its checkpoints are stored under) and free.
 *  - Its *runner*, in study/ (study/study.h): problem + `struct
 *    study_ctx` -> result struct.  Progress, cancellation, checkpoints (as
 *    opaque bytes), the store (study/store.h) and the job's id reach the
 *    study through the one study_ctx its host fills; there is no JSON
 *    twin of it.
 * A host drives both halves: decode, run, encode (job_run below does the
 * three and unwraps a stored checkpoint).  A host that stores checkpoints
 * keeps them as job_checkpoint_json's text: {"checkpoint": 2, "study":
 * TAG, "state": BASE64 of the bytes}; a stored state of another tag or
 * version is ignored (the study starts afresh), so an old checkpoint is
 * never misread.
 */
#ifndef CRASHPULSE_JOB_H
#define CRASHPULSE_JOB_H

#include <jansson.h>
#include "../common/err.h"
#include "../study/study.h"

struct job_kind {
	const char *kind;   /* "optimization", "sweep", "calibration", ... */
	/* Validate a request body; returns its canonical form (defaults
	 * filled, new reference) or NULL with e set (status 400/413/422,
	 * e->field naming the field). */
	json_t *(*validate)(json_t *body, struct err *e);
	/* Evaluations the canonical problem plans (for budget limits). */
	long (*cost)(json_t *canonical);
	/* The canonical problem (borrowed) as the study's problem struct
	 * (malloc'd, released by free), or NULL with e set. */
	void *(*decode)(json_t *canonical, struct err *e);
	/* The study's runner (study/): problem -> result struct. */
	study_runner run;
	/* The result struct as the kind's result JSON, new reference, or
	 * NULL with e set.  May fold the result in place (it is freed
	 * right after). */
	json_t *(*encode)(const void *problem, void *result, struct err *e);
	/* A progress snapshot (study_progress.snapshot, the study's own
	 * struct) as JSON, new reference; NULL: the kind has none. */
	json_t *(*snapshot)(const void *problem, const void *snapshot);
	/* The tag checkpoints of problem are stored under; NULL: kind. */
	const char *(*tag)(const void *problem);
	/* Release a decoded problem and its result (either may be NULL). */
	void (*free)(void *problem, void *result);
};

/* One run of a kind in this process, as a host drives it. */
struct job_run {
	const struct job_kind *kind;
	void *problem;              /* kind->decode's */
	const char *tag;            /* its checkpoints' tag */
	unsigned char *resume;      /* the stored checkpoint's bytes, or NULL */
	size_t resume_len;
};

/* Decode canonical (borrowed) into r and unwrap resume (a stored
 * checkpoint, job_checkpoint_json's form, borrowed, may be NULL: it is
 * ignored unless it is r's tag and version).  0, or -1 with e set. */
int job_run_init(struct job_run *r, const struct job_kind *k, json_t *canonical,
		 json_t *resume, struct err *e);
/* Run r's problem over c (the host's; c->resume is set from r) and
 * encode the result: new reference, or NULL with e set. */
json_t *job_run_go(struct job_run *r, struct study_ctx *c, struct err *e);
/* A progress snapshot of r's study as JSON (new reference), or NULL. */
json_t *job_run_snapshot(const struct job_run *r, const void *snapshot);
/* Checkpoint bytes of r's study (borrowed) as the stored JSON, new
 * reference. */
json_t *job_checkpoint_json(const struct job_run *r, const void *state, size_t len);
void job_run_release(struct job_run *r);

/* The id of a job (api/jobs_api.c): the SHA-256, 64 hex digits, of
 * this build's version, the kind and the canonical problem's compact
 * exact JSON (json_dump_exact), so the same problem is the same job
 * wherever it is stored from (POST, crashpulse merge --db). */
void api_job_id(const char *kind, const char *canon, char hex[65]);

/* The registered kinds (api/jobkinds.c), NULL-terminated. */
extern const struct job_kind *const job_kinds[];
const struct job_kind *job_kind_find(const char *kind);

#endif
