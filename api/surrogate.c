/*
 * This file contains surrogate studies in the api layer (surrogate.h):
 * the "strategy", "surrogate" and "evaluator" fields parsed and checked
 * on top of an optimisation problem (every error names its field), the
 * canonical problem, the cost, the problem decoded for study/surrogate.c
 * (the surrogate strategy of the "optimization" study), and the result as
 * JSON.
 *
 * An external solver runs programs named in the request, so a problem
 * with "evaluator" is refused unless the environment variable
 * CRASHPULSE_ALLOW_EXTERNAL is 1: a daemon open to a network must not run
 * commands for whoever can post a job.  `crashpulse doe` sets it (the
 * user runs their own command); the daemon's operator sets it knowingly.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "surrogate.h"
#include "optimization.h"
#include "scenario.h"
#include "surrogate_slurm.h"
#include "../study/external.h"

struct name_val {
	const char *name;
	int value;
};

static const struct name_val design_names[] = {
	{"d-optimal", SURR_D_OPTIMAL},
	{"latin-hypercube", SURR_LATIN_HYPERCUBE},
	{"full-factorial", SURR_FULL_FACTORIAL},
	{NULL, 0},
};

static const struct name_val surface_names[] = {
	{"linear", DOE_LINEAR},
	{"quadratic", DOE_QUADRATIC},
	{NULL, 0},
};

/* "surface": the polynomials, and the learning surfaces of SPEC 14 */
static const struct name_val learn_names[] = {
	{"linear", SURF_LINEAR},
	{"quadratic", SURF_QUADRATIC},
	{"kriging", SURF_KRIGING},
	{"rbf", SURF_RBF},
	{"auto", SURF_AUTO},
	{NULL, 0},
};

static const struct name_val response_names[] = {
	{"json", EXT_JSON},
	{"isomme", EXT_ISOMME},
	{"csv", EXT_CSV},
	{NULL, 0},
};

static const char *name_of(const struct name_val *t, int v)
{
	for (; t->name; t++)
		if (t->value == v)
			return t->name;
	return "?";
}

/* A string field from table t into *out (def when absent). */
static int get_name(json_t *o, const char *key, const char *field,
		    const struct name_val *t, int def, int *out, struct err *e)
{
	json_t *v = json_object_get(o, key);
	char names[128] = "";

	*out = def;
	if (!v)
		return 0;
	for (const struct name_val *n = t; json_is_string(v) && n->name; n++)
		if (!strcmp(n->name, json_string_value(v))) {
			*out = n->value;
			return 0;
		}
	for (const struct name_val *n = t; n->name; n++)
		snprintf(names + strlen(names), sizeof(names) - strlen(names),
			 "%s\"%s\"", n == t ? "" : ", ", n->name);
	return err_field(e, ERR_BAD_INPUT, field, "'%s' must be one of %s",
			 field, names);
}

/* An integer field in [lo, hi] into *out (def when absent). */
static int get_int(json_t *o, const char *key, const char *field, long lo,
		   long hi, long def, long *out, struct err *e)
{
	json_t *v = json_object_get(o, key);

	*out = def;
	if (!v)
		return 0;
	if (!json_is_integer(v))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be an "
				 "integer", field);
	*out = (long)json_integer_value(v);
	if (*out < lo || *out > hi)
		return err_field(e, ERR_UNUSABLE, field, "'%s' must be in [%ld, "
				 "%ld], got %ld", field, lo, hi, *out);
	return 0;
}

/* Only the keys of allow[] in o (an object, or absent). */
static int only_keys(json_t *o, const char *field, const char *const *allow,
		     struct err *e)
{
	const char *key;
	json_t *v;

	if (!o)
		return 0;
	if (!json_is_object(o))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be an "
				 "object", field);
	json_object_foreach(o, key, v) {
		int ok = 0;
		for (int i = 0; allow[i]; i++)
			ok |= !strcmp(allow[i], key);
		if (!ok)
			return err_field(e, ERR_BAD_INPUT, field, "'%s.%.60s' is "
					 "not a field", field, key);
	}
	return 0;
}

/* ---- "surrogate" ---- */

#define F_LEVELS "surrogate.design.levels"
#define F_POINTS "surrogate.design.points"

/* levels: one count for every variable, or an array of one per variable
 * (full-factorial); one count (d-optimal, the candidate grid). */
static int parse_levels(json_t *v, struct surr_job *j, struct err *e)
{
	struct surr_spec *sp = &j->st.sp.sp;
	int n = j->st.sp.opt->n_var, lo = sp->surface == DOE_QUADRATIC ? 3 : 2;
	int def = lo, arr = json_is_array(v);

	if (v && sp->design == SURR_LATIN_HYPERCUBE)
		return err_field(e, ERR_UNUSABLE, F_LEVELS, "'%s' does not apply "
				 "to a latin-hypercube design", F_LEVELS);
	if (arr && (sp->design != SURR_FULL_FACTORIAL ||
		    (int)json_array_size(v) != n))
		return err_field(e, ERR_BAD_INPUT, F_LEVELS, "'%s' must be an "
				 "integer%s", F_LEVELS, sp->design ==
				 SURR_FULL_FACTORIAL ? " or one per variable" : "");
	for (int i = 0; i < n; i++) {
		json_t *x = arr ? json_array_get(v, i) : v;
		long l = def;
		if (x && !json_is_integer(x))
			return err_field(e, ERR_BAD_INPUT, F_LEVELS, "'%s' must "
					 "be integers", F_LEVELS);
		if (x)
			l = (long)json_integer_value(x);
		if (l < lo || l > DOE_MAX_LEVELS)
			return err_field(e, ERR_UNUSABLE, F_LEVELS, "'%s' must be "
					 "in [%d, %d] for a %s surface, got %ld",
					 F_LEVELS, lo, DOE_MAX_LEVELS,
					 name_of(surface_names, sp->surface), l);
		sp->levels[i] = (int)l;
	}
	return 0;
}

static int parse_points(json_t *d, struct surr_job *j, struct err *e)
{
	struct surr_spec *sp = &j->st.sp.sp;
	int p = doe_terms(sp->surface, j->st.sp.opt->n_var);
	long pts;

	if (sp->design == SURR_FULL_FACTORIAL) {
		long size = doe_factorial_size(j->st.sp.opt->n_var, sp->levels);
		if (size < 0)
			return err_field(e, ERR_TOO_LARGE, F_LEVELS, "the full "
					 "factorial has more than %d points",
					 DOE_MAX_POINTS);
		if (get_int(d, "points", F_POINTS, size, size, size, &pts, e))
			return -1;
		sp->points = (int)size;
		return 0;
	}
	/* twice the terms, the source's 30 points for four factors */
	if (get_int(d, "points", F_POINTS, p, DOE_MAX_POINTS, 2 * p, &pts, e))
		return -1;
	sp->points = (int)pts;
	return 0;
}

static int parse_design(json_t *d, struct surr_job *j, struct err *e)
{
	static const char *const keys[] = {"type", "points", "seed", "levels",
					   NULL};
	struct surr_spec *sp = &j->st.sp.sp;
	long seed;
	int t;

	if (only_keys(d, "surrogate.design", keys, e) ||
	    get_name(d, "type", "surrogate.design.type", design_names,
		     SURR_D_OPTIMAL, &t, e))
		return -1;
	sp->design = t;
	if (get_int(d, "seed", "surrogate.design.seed", 0, 0x7fffffffL,
		    (long)j->st.opt.seed, &seed, e) ||
	    parse_levels(json_object_get(d, "levels"), j, e) ||
	    parse_points(d, j, e))
		return -1;
	sp->seed = seed;
	return 0;
}

/* "iterations" (10) and "initial_range_pct" (100) of the sequential
 * strategy; one objective, verified. */
static int parse_sequential(json_t *s, struct surr_job *j, struct err *e)
{
	struct surr_problem *sp = &j->st.sp;
	json_t *v = json_object_get(s, "initial_range_pct");
	long it;

	sp->iterations = 10;
	sp->initial_range = 1;
	if (!sp->sequential) {
		if (json_object_get(s, "iterations") || v)
			return err_field(e, ERR_UNUSABLE, json_object_get(s, "iterations") ?
					 "surrogate.iterations" : "surrogate.initial_range_pct",
					 "'%s' applies to the sequential strategy only",
					 json_object_get(s, "iterations") ? "surrogate.iterations"
					 : "surrogate.initial_range_pct");
		return 0;
	}
	if (get_int(s, "iterations", "surrogate.iterations", 1, 50, 10, &it, e))
		return -1;
	sp->iterations = (int)it;
	if (v) {
		if (!json_is_number(v))
			return err_field(e, ERR_BAD_INPUT, "surrogate.initial_range_pct",
					 "'surrogate.initial_range_pct' must be a number");
		if (!(json_number_value(v) > 0 && json_number_value(v) <= 100))
			return err_field(e, ERR_UNUSABLE, "surrogate.initial_range_pct",
					 "'surrogate.initial_range_pct' must be in (0, 100], "
					 "got %g", json_number_value(v));
		sp->initial_range = json_number_value(v) / 100;
	}
	if (!sp->sp.verify)
		return err_field(e, ERR_UNUSABLE, "surrogate.verify", "the sequential "
				 "strategy verifies every iteration: 'surrogate.verify' "
				 "must be true");
	if ((j->st.opt.n_obj != 1) != !!(j->st.opt.algo->flags & ALGO_FRONT))
		return err_field(e, ERR_UNUSABLE, "objectives", "the sequential "
				 "strategy takes one objective with an algorithm for "
				 "one (sqp, ga, hybrid) or several with a front "
				 "(nsga2)");
	return 0;
}

/* "kriging": {"trend", "correlation", "nugget"} and "rbf": {"kernel"}:
 * the learning surfaces' options (for "kriging" / "rbf" / "auto"). */
static int parse_learn_opts(json_t *s, struct surr_job *j, struct err *e)
{
	static const char *const kkeys[] = {"trend", "correlation", "nugget", NULL};
	static const char *const rkeys[] = {"kernel", NULL};
	static const struct name_val trends[] = {{"constant", SURF_TREND_CONSTANT},
		{"linear", SURF_TREND_LINEAR}, {NULL, 0}};
	static const struct name_val corrs[] = {{"gaussian", SURF_GAUSSIAN},
		{"matern52", SURF_MATERN52}, {NULL, 0}};
	static const struct name_val kernels[] = {{"cubic", SURF_CUBIC},
		{"thin-plate", SURF_THIN_PLATE}, {NULL, 0}};
	struct surr_spec *sp = &j->st.sp.sp;
	json_t *k = json_object_get(s, "kriging"), *r = json_object_get(s, "rbf"), *n;
	int v;

	if ((k || r) && sp->learn != SURF_KRIGING && sp->learn != SURF_RBF &&
	    sp->learn != SURF_AUTO)
		return err_field(e, ERR_UNUSABLE, k ? "surrogate.kriging" : "surrogate.rbf",
				 "'%s' applies to the kriging, rbf and auto surfaces",
				 k ? "surrogate.kriging" : "surrogate.rbf");
	if (only_keys(k, "surrogate.kriging", kkeys, e) ||
	    only_keys(r, "surrogate.rbf", rkeys, e) ||
	    get_name(k, "trend", "surrogate.kriging.trend", trends, SURF_TREND_CONSTANT, &v, e))
		return -1;
	sp->trend = v;
	if (get_name(k, "correlation", "surrogate.kriging.correlation", corrs,
		     SURF_GAUSSIAN, &v, e))
		return -1;
	sp->corr = v;
	if (get_name(r, "kernel", "surrogate.rbf.kernel", kernels, SURF_CUBIC, &v, e))
		return -1;
	sp->kernel = v;
	if ((n = json_object_get(k, "nugget"))) {
		sp->nugget_set = 1;
		if (json_is_string(n) && !strcmp(json_string_value(n), "estimate"))
			sp->nugget = -1;
		else if (json_is_number(n) && json_number_value(n) >= 0 &&
			 json_number_value(n) <= 1)
			sp->nugget = json_number_value(n);
		else
			return err_field(e, json_is_number(n) ? ERR_UNUSABLE : ERR_BAD_INPUT,
					 "surrogate.kriging.nugget", "'surrogate.kriging."
					 "nugget' must be a number in [0, 1] (relative to the "
					 "responses' variance) or \"estimate\"");
	}
	return 0;
}

static int parse_surrogate(json_t *s, struct surr_job *j, struct err *e)
{
	static const char *const keys[] = {"design", "surface", "verify",
					   "iterations", "initial_range_pct", "kriging",
					   "rbf", NULL};
	json_t *v = json_object_get(s, "verify");
	int surf;

	if (only_keys(s, "surrogate", keys, e) ||
	    get_name(s, "surface", "surrogate.surface", learn_names,
		     SURF_QUADRATIC, &surf, e))
		return -1;
	/* the learning surfaces take the quadratic's design */
	j->st.sp.sp.learn = surf;
	j->st.sp.sp.surface = surf == SURF_LINEAR ? DOE_LINEAR : DOE_QUADRATIC;
	if (v && !json_is_boolean(v))
		return err_field(e, ERR_BAD_INPUT, "surrogate.verify", "'surrogate."
				 "verify' must be true or false");
	j->st.sp.sp.verify = v ? json_is_true(v) : 1;
	if (j->st.opt.n_var > DOE_MAX_VAR)
		return err_field(e, ERR_UNUSABLE, "variables", "a surrogate study "
				 "takes at most %d variables", DOE_MAX_VAR);
	if (j->st.opt.n_speed)
		return err_field(e, ERR_UNUSABLE, "speeds_kmh", "'speeds_kmh' does "
				 "not apply to a surrogate study (one speed: "
				 "'speed_kmh')");
	return parse_design(json_object_get(s, "design"), j, e) ||
	       parse_learn_opts(s, j, e) || parse_sequential(s, j, e);
}

/* The scenario part of a study without a model is parsed on this one
 * (its variables are free, the solver runs every point). */
#define STANDIN_MODEL SURR_STANDIN_MODEL

/* ---- "evaluator" ---- */

static int copy_str(json_t *v, const char *field, char *out, size_t n,
		    struct err *e)
{
	if (!json_is_string(v) || !json_string_length(v))
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a "
				 "non-empty string", field);
	if (json_string_length(v) >= n)
		return err_field(e, ERR_UNUSABLE, field, "'%s' is longer than %zu "
				 "bytes", field, n - 1);
	memcpy(out, json_string_value(v), json_string_length(v) + 1);
	return 0;
}

static int parse_command(json_t *c, struct ext_spec *x, struct err *e)
{
	char f[48];

	if (!json_is_array(c) || json_array_size(c) == 0 ||
	    json_array_size(c) > EXT_MAX_ARGS)
		return err_field(e, ERR_BAD_INPUT, "evaluator.command", "'evaluator."
				 "command' must be an array of 1 to %d strings "
				 "(the program, then its arguments)", EXT_MAX_ARGS);
	for (size_t i = 0; i < json_array_size(c); i++) {
		snprintf(f, sizeof(f), "evaluator.command[%zu]", i);
		if (copy_str(json_array_get(c, i), f, x->argv[i], EXT_MAX_ARG, e))
			return -1;
	}
	x->argc = (int)json_array_size(c);
	return 0;
}

/* An external run's stdout: a JSON object, its "metrics" member if it
 * has one, else the object itself; numbers under metric names are kept,
 * anything else under them is an error, other keys are ignored. */
static int parse_response(const char *text, size_t len, double *raw, int nr,
			  char *why, size_t n)
{
	json_error_t je;
	json_t *j = json_loadb(text, len, 0, &je), *m, *v;
	int rc = 0;

	if (!json_is_object(j)) {
		snprintf(why, n, "stdout is not a JSON object (%.100s)",
			 j ? "another JSON value" : je.text);
		json_decref(j);
		return -1;
	}
	m = json_is_object(json_object_get(j, "metrics")) ?
	    json_object_get(j, "metrics") : j;
	for (int k = 0; k < nr; k++) {
		v = json_object_get(m, metric_names[k]);
		if (v && !json_is_number(v) && !rc) {
			snprintf(why, n, "'%s' in the response is not a number",
				 metric_names[k]);
			rc = -1;
		}
		if (json_is_number(v))
			raw[k] = json_number_value(v);
	}
	json_decref(j);
	return rc;
}

int evaluator_parse(json_t *v, struct ext_spec *x, struct err *e)
{
	static const char *const keys[] = {"command", "responses", "timeout_s",
		"keyword_template", "parallel", "workdir", "keep_workdirs", NULL};
	json_t *t = json_object_get(v, "timeout_s");
	json_t *keep = json_object_get(v, "keep_workdirs");
	char dir[EXT_MAX_PATH];
	const char *allow = getenv("CRASHPULSE_ALLOW_EXTERNAL");
	long par;
	int resp;

	if (!v)
		return 0;
	if (only_keys(v, "evaluator", keys, e))
		return -1;
	if (!allow || strcmp(allow, "1"))
		return err_field(e, ERR_UNUSABLE, "evaluator", "'evaluator': external "
				 "solvers are disabled here (set "
				 "CRASHPULSE_ALLOW_EXTERNAL=1 to run commands)");
	memset(x, 0, sizeof(*x));
	if (parse_command(json_object_get(v, "command"), x, e) ||
	    get_name(v, "responses", "evaluator.responses", response_names,
		     EXT_JSON, &resp, e) ||
	    get_int(v, "parallel", "evaluator.parallel", 1, EXT_MAX_PARALLEL, 1,
		    &par, e))
		return -1;
	x->responses = resp;
	x->parallel = (int)par;
	x->parse_json = parse_response;
	if (t && (!json_is_number(t) || !(json_number_value(t) > 0 &&
					  json_number_value(t) <= 1e6)))
		return err_field(e, ERR_BAD_INPUT, "evaluator.timeout_s", "'evaluator."
				 "timeout_s' must be a number in (0, 1e6] s");
	x->timeout_s = t ? json_number_value(t) : 3600;
	if ((json_object_get(v, "keyword_template") &&
	     copy_str(json_object_get(v, "keyword_template"),
		      "evaluator.keyword_template", x->keyword_template,
		      EXT_MAX_PATH, e)) ||
	    (json_object_get(v, "workdir") &&
	     (copy_str(json_object_get(v, "workdir"), "evaluator.workdir",
		       x->root, EXT_MAX_PATH, e) ||
	      ext_workdir_path(x->root, dir, sizeof dir, e))))
		return -1;
	if (keep && !json_is_boolean(keep))
		return err_field(e, ERR_BAD_INPUT, "evaluator.keep_workdirs", "'evaluator."
				 "keep_workdirs' must be true or false");
	x->keep_workdirs = keep && json_is_true(keep);
	return 0;
}

static int parse_evaluator(json_t *v, struct surr_job *j, struct err *e)
{
	if (!v)
		return 0;
	if (evaluator_parse(v, &j->ext, e))
		return -1;
	j->st.sp.ext = &j->ext;
	return 0;
}

json_t *evaluator_canonical(const struct ext_spec *x)
{
	json_t *o = json_object(), *c = json_array();

	for (int i = 0; i < x->argc; i++)
		json_array_append_new(c, json_string(x->argv[i]));
	json_object_set_new(o, "command", c);
	json_object_set_new(o, "responses", json_string(name_of(response_names,
								x->responses)));
	json_object_set_new(o, "timeout_s", json_real(x->timeout_s));
	json_object_set_new(o, "parallel", json_integer(x->parallel));
	if (x->keyword_template[0])
		json_object_set_new(o, "keyword_template",
				    json_string(x->keyword_template));
	if (x->root[0])
		json_object_set_new(o, "workdir", json_string(x->root));
	if (x->keep_workdirs)
		json_object_set_new(o, "keep_workdirs", json_true());
	return o;
}

/* ---- the problem ---- */

int surrogate_requested(json_t *body)
{
	return json_is_object(body) && json_object_get(body, "strategy") != NULL;
}

/* ---- reliability constraints (SPEC 14) ---- */

/* The "probability" of each constraint of b (a copy) taken out into j
 * (the optimisation's own parser knows none). */
static int strip_probabilities(json_t *b, struct surr_job *j, struct err *e)
{
	json_t *c = json_object_get(b, "constraints");
	struct surr_problem *sp = &j->st.sp;

	for (size_t i = 0; json_is_array(c) && i < json_array_size(c); i++) {
		json_t *o = json_array_get(c, i), *v = json_object_get(o, "probability");
		char f[64];
		if (!v)
			continue;
		snprintf(f, sizeof(f), "constraints[%zu].probability", i);
		if (!json_is_number(v))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a number", f);
		if (!(json_number_value(v) > 0 && json_number_value(v) < 1))
			return err_field(e, ERR_UNUSABLE, f, "'%s' must be in (0, 1), got %g",
					 f, json_number_value(v));
		if (sp->n_rel >= OPTIM_MAX_CON)
			return err_field(e, ERR_UNUSABLE, f, "too many reliability constraints");
		sp->rel_con[sp->n_rel] = (int)i;
		sp->rel_prob[sp->n_rel] = json_number_value(v);
		sp->n_rel++;
		json_object_del(o, "probability");
	}
	return 0;
}

/* A scattered field that is not a design variable (speed, mass, a
 * parameter): its distribution resolved around the scenario's value
 * into sp->noise, its 0.1 %..99.9 % range (a uniform's bounds) appended
 * to j->aug's variables, which must lie in the field's range. */
static int noise_field(const char *key, json_t *v, const char *f, struct surr_job *j,
		       struct err *e)
{
	struct surr_problem *sp = &j->st.sp;
	struct opt_problem *a = &j->aug;
	int i = a->n_var, k = i - j->st.opt.n_var;
	struct uq_dist *d = &sp->noise[k];
	struct scenario t = j->st.opt.base;
	struct err e2;
	double x0;

	if (j->st.opt.free_vars || strlen(key) >= sizeof(a->var[0]) ||
	    scenario_get(&j->st.opt.base, key, &x0))
		return err_field(e, ERR_UNUSABLE, f, "'%s': a design variable, or a "
				 "field of the model's scenario (speed_kmh, "
				 "vehicle_mass_kg, a parameter)", f);
	if (i >= OPTIM_MAX_VAR)
		return err_field(e, ERR_UNUSABLE, f, "'%s': the design variables and "
				 "the scattered fields are at most %d together", f,
				 OPTIM_MAX_VAR);
	if (robustness_parse_dist(v, f, d, e) || uq_dist_resolve(d, x0, f, e))
		return -1;
	snprintf(a->var[i], sizeof(a->var[i]), "%s", key);
	a->lo[i] = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 0 : 0.001);
	a->hi[i] = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 1 : 0.999);
	if (scenario_set(&t, key, a->lo[i], &e2) || scenario_set(&t, key, a->hi[i], &e2))
		return err_field(e, ERR_UNUSABLE, f, "'%s': its 0.1 %%..99.9 %% range "
				 "[%g, %g] leaves the field's: %.150s", f, a->lo[i],
				 a->hi[i], e2.msg);
	sp->noise_nominal[k] = x0;
	a->n_var++;
	return 0;
}

/* A design variable's scatter: {"normal_rel": r} around the design. */
static int design_scatter(int vi, json_t *v, const char *f, struct surr_problem *sp,
			  struct err *e)
{
	json_t *r = json_object_get(v, "normal_rel");

	if (!json_is_object(v) || json_object_size(v) != 1 || !json_is_number(r))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be {\"normal_rel\": "
				 "r} (a design variable's scatter is relative)", f);
	if (!(json_number_value(r) > 0 && json_number_value(r) < 1))
		return err_field(e, ERR_UNUSABLE, f, "'%s': the relative deviation "
				 "must be in (0, 1), got %g", f, json_number_value(r));
	sp->scatter_var[sp->n_scatter] = vi;
	sp->scatter_rel[sp->n_scatter] = json_number_value(r);
	sp->n_scatter++;
	return 0;
}

static int by_key(const void *a, const void *b)
{
	return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* "uncertainty" of an optimisation: the relative normal scatter of design
 * variables, and the distributions of other fields of the scenario, the
 * reliability constraints hold under. */
static int parse_reliability(json_t *u, struct surr_job *j, struct err *e)
{
	struct surr_problem *sp = &j->st.sp;
	const struct opt_problem *o = &j->st.opt;
	const char *keys[OPTIM_MAX_VAR + 1], *key;
	json_t *v;
	size_t nk = 0;

	sp->rel_samples = 512;
	sp->rel_verify = 200;
	if (!u && !sp->n_rel)
		return 0;
	if (!u)
		return err_field(e, ERR_UNUSABLE, "uncertainty", "a constraint with a "
				 "'probability' needs the problem's 'uncertainty'");
	if (!sp->n_rel)
		return err_field(e, ERR_UNUSABLE, "uncertainty", "'uncertainty' of an "
				 "optimisation applies to constraints with a 'probability' "
				 "(a robustness study: POST /api/v1/robustness)");
	if (!json_is_object(u) || json_object_size(u) < 1 ||
	    json_object_size(u) > OPTIM_MAX_VAR)
		return err_field(e, ERR_BAD_INPUT, "uncertainty", "'uncertainty' must be an "
				 "object of 1 to %d fields", OPTIM_MAX_VAR);
	if (o->n_obj != 1 || (o->algo->flags & ALGO_FRONT))
		return err_field(e, ERR_UNUSABLE, "objectives", "reliability constraints "
				 "take one objective (sqp, ga, hybrid)");
	j->aug = *o;
	json_object_foreach(u, key, v)
		keys[nk++] = key;
	/* sorted: the appended variables must not depend on the order written */
	qsort(keys, nk, sizeof(keys[0]), by_key);
	for (size_t q = 0; q < nk; q++) {
		char f[96];
		int vi = -1;
		v = json_object_get(u, keys[q]);
		snprintf(f, sizeof(f), "uncertainty.%.60s", keys[q]);
		for (int i = 0; i < o->n_var; i++)
			if (!strcmp(o->var[i], keys[q]))
				vi = i;
		if (vi >= 0 ? design_scatter(vi, v, f, sp, e) : noise_field(keys[q], v, f, j, e))
			return -1;
	}
	if (j->aug.n_var > o->n_var) {
		sp->n_design = o->n_var;
		sp->opt = &j->aug;
	}
	if (!sp->sp.verify)
		return err_field(e, ERR_UNUSABLE, "surrogate.verify", "reliability "
				 "constraints are verified: 'surrogate.verify' must be true");
	return 0;
}

static void reliability_canonical(const struct opt_study *j, json_t *c)
{
	const struct surr_problem *sp = &j->sp;
	json_t *cons = json_object_get(c, "constraints"), *u;

	if (!sp->n_rel)
		return;
	for (int k = 0; k < sp->n_rel; k++)
		json_object_set_new(json_array_get(cons, sp->rel_con[k]), "probability",
				    json_real(sp->rel_prob[k]));
	u = json_object();
	for (int i = 0; i < sp->n_scatter; i++)
		json_object_set_new(u, j->opt.var[sp->scatter_var[i]],
				    json_pack("{sf}", "normal_rel", sp->scatter_rel[i]));
	for (int i = sp->n_design; sp->n_design && i < sp->opt->n_var; i++) {
		const struct uq_dist *d = &sp->noise[i - sp->n_design];
		json_object_set_new(u, sp->opt->var[i], d->kind == UQ_NORMAL_REL ?
				    json_pack("{sf}", "normal_rel", d->b) :
				    json_pack("{s[ff]}", uq_dist_name(d->kind), d->a, d->b));
	}
	json_object_set_new(c, "uncertainty", u);
}

/* Load cases: each point runs every case (the built-in model); an
 * objective or constraint read in one case or as the mean gets a
 * surface of its own.  Not with an external solver (one crash a run),
 * reliability constraints or "adaptive" (each case solved alone). */
static int load_case_limits(json_t *body, const struct opt_problem *o, struct err *e)
{
	if (json_object_get(body, "evaluator"))
		return err_field(e, ERR_UNUSABLE, "load_cases", "'load_cases' runs the "
				 "built-in model: an external solver runs one crash per "
				 "point");
	if (json_object_get(body, "uncertainty"))
		return err_field(e, ERR_UNUSABLE, "load_cases", "'load_cases' does not "
				 "take reliability constraints ('uncertainty') yet");
	if (o->adaptive)
		return err_field(e, ERR_UNUSABLE, "adaptive", "'adaptive' solves each "
				 "load case alone: the direct strategy only");
	return 0;
}

/* With scattered fields beyond the design variables the design spans
 * them too: its size again for the larger problem (a full factorial
 * would need levels for them: refused). */
static int noise_design(json_t *s, struct surr_job *j, struct err *e)
{
	if (!j->st.sp.n_design)
		return 0;
	if (j->st.sp.sp.design == SURR_FULL_FACTORIAL)
		return err_field(e, ERR_UNUSABLE, "surrogate.design.type", "scattered "
				 "fields that are not design variables take a d-optimal "
				 "or latin-hypercube design (it spans them too)");
	if (j->st.sp.opt->n_var > DOE_MAX_VAR)
		return err_field(e, ERR_UNUSABLE, "uncertainty", "the design variables and "
				 "the scattered fields are at most %d together", DOE_MAX_VAR);
	return parse_design(json_object_get(s, "design"), j, e);
}

/* Parse body into j (allocated by the caller).  0, or -1 with e set; on
 * success the caller releases j->st.opt.base. */
static int job_parse(json_t *body, struct surr_job *j, int doe_only,
		     struct err *e)
{
	json_t *b, *st = json_object_get(body, "strategy");
	int rc, free_vars;

	memset(j, 0, sizeof(*j));
	j->st.surrogate = 1;
	if (!json_is_string(st) || (strcmp(json_string_value(st), "surrogate") &&
				    strcmp(json_string_value(st), "sequential")))
		return err_field(e, ERR_BAD_INPUT, "strategy", "'strategy' must be "
				 "\"surrogate\" or \"sequential\" (or left out)");
	j->st.sp.sequential = !doe_only && !strcmp(json_string_value(st), "sequential");
	if (json_object_get(body, "reliability"))
		return err_field(e, ERR_UNUSABLE, "reliability", "'reliability' (samples, "
				 "method, verify) is the direct strategy's: the surrogate "
				 "strategies draw 512 samples on the surfaces and verify "
				 "with 200 runs");
	/* deep: the constraints' "probability" is taken out of the copy */
	b = json_deep_copy(body);
	json_object_del(b, "strategy");
	json_object_del(b, "surrogate");
	json_object_del(b, "evaluator");
	json_object_del(b, "uncertainty");
	if (strip_probabilities(b, j, e)) {
		json_decref(b);
		return -1;
	}
	/* an external solver's study needs no built-in model: a stand-in
	 * carries the scenario part (the speed), the variables are free */
	free_vars = !json_object_get(body, "model") && json_object_get(body, "evaluator");
	if (free_vars)
		json_object_set_new(b, "model", json_string(STANDIN_MODEL));
	rc = free_vars ? optimization_parse_free(b, &j->st.opt, e)
		       : optimization_parse(b, &j->st.opt, e);
	json_decref(b);
	if (rc)
		return -1;
	if (j->st.opt.n_case && (rc = load_case_limits(body, &j->st.opt, e)) != 0) {
		scenario_release(&j->st.opt.base);
		return -1;
	}
	j->st.sp.opt = &j->st.opt;
	j->st.sp.doe_only = doe_only;
	if (parse_surrogate(json_object_get(body, "surrogate"), j, e) ||
	    parse_evaluator(json_object_get(body, "evaluator"), j, e) ||
	    parse_reliability(json_object_get(body, "uncertainty"), j, e) ||
	    noise_design(json_object_get(body, "surrogate"), j, e)) {
		scenario_release(&j->st.opt.base);
		return -1;
	}
	return 0;
}

void drop_standin(const struct scenario *base, json_t *c)
{
	json_t *sc = scenario_canonical(base);
	const char *key;
	json_t *v;

	json_object_foreach(sc, key, v)
		if (strcmp(key, "speed_kmh"))
			json_object_del(c, key);
	json_decref(sc);
}

static json_t *job_canonical(const struct opt_study *j)
{
	const struct surr_spec *sp = &j->sp.sp;
	json_t *c = optimization_canonical(&j->opt), *d, *s, *l;

	if (j->opt.free_vars) {
		drop_standin(&j->opt.base, c);
		json_object_set_new(c, "version", json_string(CRASHPULSE_VERSION));
	}
	d = json_pack("{sssisI}", "type", name_of(design_names, sp->design),
		      "points", sp->points, "seed", (json_int_t)sp->seed);
	if (sp->design == SURR_D_OPTIMAL)
		json_object_set_new(d, "levels", json_integer(sp->levels[0]));
	if (sp->design == SURR_FULL_FACTORIAL) {
		l = json_array();
		for (int i = 0; i < j->opt.n_var; i++)
			json_array_append_new(l, json_integer(sp->levels[i]));
		json_object_set_new(d, "levels", l);
	}
	s = json_pack("{sosssb}", "design", d, "surface",
		      name_of(learn_names, sp->learn), "verify", sp->verify);
	if (sp->trend != SURF_TREND_CONSTANT || sp->corr != SURF_GAUSSIAN || sp->nugget_set) {
		json_t *k = json_object();
		if (sp->trend != SURF_TREND_CONSTANT)
			json_object_set_new(k, "trend", json_string("linear"));
		if (sp->corr != SURF_GAUSSIAN)
			json_object_set_new(k, "correlation", json_string("matern52"));
		if (sp->nugget_set)
			json_object_set_new(k, "nugget", sp->nugget < 0 ? json_string("estimate")
					    : json_real(sp->nugget));
		json_object_set_new(s, "kriging", k);
	}
	if (sp->kernel != SURF_CUBIC)
		json_object_set_new(s, "rbf", json_pack("{ss}", "kernel", "thin-plate"));
	if (j->sp.sequential) {
		json_object_set_new(s, "iterations", json_integer(j->sp.iterations));
		json_object_set_new(s, "initial_range_pct",
				    json_real(100 * j->sp.initial_range));
	}
	reliability_canonical(j, c);
	json_object_set_new(c, "strategy", json_string(j->sp.sequential ?
						       "sequential" : "surrogate"));
	json_object_set_new(c, "surrogate", s);
	if (j->sp.ext)
		json_object_set_new(c, "evaluator", evaluator_canonical(j->sp.ext));
	return c;
}

/* ---- the result ---- */

/* The raw output of a point's validity: after every metric (the
 * outputs that read a load case or the mean follow it). */
static int valid_col(void)
{
	return surr_n_raw() - 1;
}

/* A number, or null where it is not finite (json_real refuses those) or
 * a metric the external solver did not give. */
static json_t *num(double v)
{
	return isfinite(v) && v != EXT_MISSING ? json_real(v) : json_null();
}

static json_t *design_json(const struct opt_problem *s, const double *x)
{
	json_t *d = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(d, s->var[i], json_real(x[i]));
	return d;
}

/* The name of surface j: its metric (with load cases, the worst case),
 * "metric@CASE" for one case, "metric@mean" for the mean. */
static const char *fit_name(const struct opt_problem *s, const struct surr_result *r,
			    int j, char *buf, size_t n)
{
	int ov = r->fit_over[j];

	if (!ov)
		return metric_names[r->fit_metric[j]];
	snprintf(buf, n, "%s@%s", metric_names[r->fit_metric[j]],
		 ov == OPT_OVER_MEAN ? "mean" : s->cases[ov - 1].name);
	return buf;
}

/* The fitted responses of raw, or null for a failed point. */
static json_t *responses_json(const struct opt_problem *s, const struct surr_result *r,
			      const double *raw, int ok)
{
	json_t *o;
	char buf[128];

	if (!ok)
		return json_null();
	o = json_object();
	for (int j = 0; j < r->n_fit; j++)
		json_object_set_new(o, fit_name(s, r, j, buf, sizeof(buf)),
				    num(raw[r->fit_col[j]]));
	return o;
}

static json_t *metrics_json(const double *raw, int ok)
{
	json_t *m;

	if (!ok)
		return json_null();
	m = json_object();
	for (int k = 0; metric_names[k]; k++)
		json_object_set_new(m, metric_names[k], num(raw[k]));
	return m;
}

static json_t *fit_json(const struct opt_problem *s, const struct rsm_fit *f)
{
	const char *var[OPTIM_MAX_VAR];
	json_t *o, *c = json_object(), *t = json_object();
	char name[160];

	for (int i = 0; i < s->n_var; i++)
		var[i] = s->var[i];
	for (int k = 0; k < f->p; k++) {
		doe_term_name(f->model, f->n, k, var, name, sizeof(name));
		json_object_set_new(c, name, json_real(f->coef[k]));
		if (k > 0)
			json_object_set_new(t, name, json_pack("{soso}", "ss",
				num(f->ss_term[k]), "share", num(f->share[k])));
	}
	o = json_pack("{sosososososo}", "r2", num(f->r2), "r2_adj", num(f->r2_adj),
		      "rmse", num(f->rmse), "press", num(f->press), "r2_pred",
		      num(f->r2_pred), "coefficients", c);
	json_object_set_new(o, "contributions", t);
	return o;
}

/* A learning surface's fit (or auto's choice): its kind, the statistics
 * with the k-fold predicted R^2, and its hyperparameters. */
static json_t *learned_fit_json(const struct opt_problem *s,
				const struct surr_result *r, int i)
{
	const struct surface *sf = &r->surf[i];
	json_t *o, *c;

	if (sf->kind == SURF_LINEAR || sf->kind == SURF_QUADRATIC)
		o = fit_json(s, &r->fit[i]);
	else
		o = json_pack("{sosososo}", "r2", num(sf->r2), "rmse", num(sf->rmse),
			      "press", num(sf->press), "r2_pred", num(sf->r2_pred));
	json_object_set_new(o, "surface", json_string(name_of(learn_names, sf->kind)));
	json_object_set_new(o, "r2_kfold", num(sf->r2_kfold));
	json_object_set_new(o, "kfold", json_integer(sf->kfold));
	if (sf->kind == SURF_KRIGING) {
		json_t *t = json_object();
		for (int k = 0; k < s->n_var; k++)
			json_object_set_new(t, s->var[k], num(sf->krig.theta[k]));
		json_object_set_new(o, "theta", t);
		json_object_set_new(o, "nugget", num(sf->krig.nugget));
		json_object_set_new(o, "trend", json_string(sf->krig.trend ==
				    SURF_TREND_LINEAR ? "linear" : "constant"));
		json_object_set_new(o, "correlation", json_string(sf->krig.corr ==
				    SURF_MATERN52 ? "matern52" : "gaussian"));
		if (sf->krig.jitter > 0)
			json_object_set_new(o, "jitter", num(sf->krig.jitter));
	}
	if (sf->kind == SURF_RBF)
		json_object_set_new(o, "kernel", json_string(sf->rbf.kernel ==
				    SURF_THIN_PLATE ? "thin-plate" : "cubic"));
	c = json_object();
	for (int k = 0; k < SURF_AUTO; k++)
		if (!isnan(sf->candidate_r2_pred[k]))
			json_object_set_new(c, name_of(learn_names, k),
					    num(sf->candidate_r2_pred[k]));
	if (json_object_size(c))
		json_object_set_new(o, "candidates_r2_pred", c);
	else
		json_decref(c);
	return o;
}

/* ---- the learning surfaces' predictions for the views ----
 * The web views cannot evaluate a kriging or RBF surface (its state is
 * the design, the Cholesky factor, ...), so a study's result carries
 * what they draw: through the point `at` (the optimum on the surfaces),
 * a cut along each variable over the region (PRED_CUT points) and, in
 * the study's answer, a PRED_GRID x PRED_GRID grid over each pair of the
 * first PRED_GRID_VARS variables (the others at `at`); "sd" kriging's
 * prediction deviation ("at_mean", "at_sd" at the point itself).  Values
 * at 6 significant digits. */
enum { PRED_CUT = 41, PRED_GRID = 21, PRED_GRID_VARS = 6 };

struct pred_at {
	const double *lo, *hi;          /* the region the surfaces are coded over */
	const double *x;                /* the point, the variables' units */
	int grids;
};

static json_t *num6(double v)
{
	char b[32];

	if (!isfinite(v))
		return json_null();
	snprintf(b, sizeof(b), "%.6g", v);
	return json_real(strtod(b, NULL));
}

/* Predict sf at x (real units) into the arrays mean and sd (sd NULL for
 * a surface without a deviation). */
static void pred_add(const struct surface *sf, const struct pred_at *a, int n,
		     const double *x, json_t *mean, json_t *sd)
{
	double u[OPTIM_MAX_VAR], s = NAN, y;

	doe_encode(n, 1, a->lo, a->hi, x, u);
	y = surf_predict(sf, u, &s);
	json_array_append_new(mean, num6(y));
	if (sd)
		json_array_append_new(sd, num6(s));
}

/* {"x", "mean", "sd"} along variable i through a->x. */
static json_t *pred_cut(const struct surface *sf, const struct pred_at *a, int n,
			int i)
{
	double x[OPTIM_MAX_VAR];
	json_t *xs = json_array(), *m = json_array();
	json_t *sd = sf->kind == SURF_KRIGING ? json_array() : NULL;
	json_t *o;

	memcpy(x, a->x, sizeof(double) * n);
	for (int k = 0; k < PRED_CUT; k++) {
		x[i] = a->lo[i] + (a->hi[i] - a->lo[i]) * k / (PRED_CUT - 1);
		json_array_append_new(xs, num6(x[i]));
		pred_add(sf, a, n, x, m, sd);
	}
	o = json_pack("{soso}", "x", xs, "mean", m);
	if (sd)
		json_object_set_new(o, "sd", sd);
	return o;
}

/* {"x": var a, "y": var b, "n", "mean": n*n (b outer), "sd"}. */
static json_t *pred_grid(const struct opt_problem *s, const struct surface *sf,
			 const struct pred_at *a, int ia, int ib)
{
	double x[OPTIM_MAX_VAR];
	json_t *m = json_array(), *sd = sf->kind == SURF_KRIGING ? json_array() : NULL;
	json_t *o;

	memcpy(x, a->x, sizeof(double) * s->n_var);
	for (int j = 0; j < PRED_GRID; j++)
		for (int i = 0; i < PRED_GRID; i++) {
			x[ia] = a->lo[ia] + (a->hi[ia] - a->lo[ia]) * i / (PRED_GRID - 1);
			x[ib] = a->lo[ib] + (a->hi[ib] - a->lo[ib]) * j / (PRED_GRID - 1);
			pred_add(sf, a, s->n_var, x, m, sd);
		}
	o = json_pack("{sssssiso}", "x", s->var[ia], "y", s->var[ib], "n", PRED_GRID,
		      "mean", m);
	if (sd)
		json_object_set_new(o, "sd", sd);
	return o;
}

static json_t *prediction_json(const struct opt_problem *s, const struct surface *sf,
			       const struct pred_at *a)
{
	json_t *o = json_object(), *cuts = json_object();
	int nv = s->n_var < PRED_GRID_VARS ? s->n_var : PRED_GRID_VARS;

	double u[OPTIM_MAX_VAR], sd = NAN, y;

	doe_encode(s->n_var, 1, a->lo, a->hi, a->x, u);
	y = surf_predict(sf, u, &sd);
	json_object_set_new(o, "at", design_json(s, a->x));
	json_object_set_new(o, "at_mean", num6(y));
	if (sf->kind == SURF_KRIGING)
		json_object_set_new(o, "at_sd", num6(sd));
	json_object_set_new(o, "region", json_object());
	for (int i = 0; i < s->n_var; i++) {
		json_object_set_new(json_object_get(o, "region"), s->var[i],
				    json_pack("[ff]", a->lo[i], a->hi[i]));
		json_object_set_new(cuts, s->var[i], pred_cut(sf, a, s->n_var, i));
	}
	json_object_set_new(o, "cuts", cuts);
	if (a->grids) {
		json_t *g = json_array();
		for (int ia = 0; ia < nv; ia++)
			for (int ib = ia + 1; ib < nv; ib++)
				json_array_append_new(g, pred_grid(s, sf, a, ia, ib));
		json_object_set_new(o, "grids", g);
	}
	return o;
}

/* {"design", "responses", "d_efficiency", "fit"}: the doe output; with
 * at, each kriging or RBF fit's "prediction" through at->x. */
static json_t *doe_json(const struct opt_study *j, const struct surr_result *r,
			const struct pred_at *at)
{
	json_t *d = json_array(), *y = json_array(), *fit = json_object();
	char buf[128];
	/* the design's variables: with scattered fields, those too */
	const struct opt_problem *dv = j->sp.opt ? j->sp.opt : &j->opt;

	for (int k = 0; k < r->N; k++) {
		json_array_append_new(d, design_json(dv, r->x + (size_t)k * r->n));
		json_array_append_new(y, responses_json(&j->opt, r, r->raw + (size_t)k * r->nr,
							r->ok[k]));
	}
	for (int i = 0; i < r->n_fit; i++)
		json_object_set_new(fit, fit_name(&j->opt, r, i, buf, sizeof(buf)),
				    j->sp.sp.learn == SURF_LINEAR ||
				    j->sp.sp.learn == SURF_QUADRATIC ?
				    fit_json(dv, &r->fit[i]) :
				    learned_fit_json(dv, r, i));
	/* a prediction through the optimum only where the surfaces span the
	 * design variables alone (not with scattered fields) */
	for (int i = 0; at && dv == &j->opt && i < r->n_fit; i++)
		if (r->surf[i].kind == SURF_KRIGING || r->surf[i].kind == SURF_RBF)
			json_object_set_new(json_object_get(fit, metric_names[r->fit_metric[i]]),
					    "prediction", prediction_json(&j->opt, &r->surf[i], at));
	return json_pack("{sosososo}", "design", d, "responses", y,
			 "d_efficiency", num(r->d_efficiency), "fit", fit);
}

/* A point optimised on the surfaces: design, predicted, and (verified)
 * the real run's metrics and feasibility. */
static json_t *point_json(const struct opt_study *j, const struct surr_result *r,
			  const struct algo_point *pred, const struct algo_point *ver)
{
	json_t *o = json_object();

	json_object_set_new(o, "design", design_json(&j->opt, pred->x));
	/* the built-in model's run of the point (not an external solver's,
	 * which no scenario describes): the daemon links it (href) */
	json_t *sc = j->sp.ext ? NULL :
		     optimization_point_scenario(&j->opt, pred->x, j->opt.base.speed_kmh);
	if (sc)
		json_object_set_new(o, "scenario", sc);
	json_object_set_new(o, "predicted", responses_json(&j->opt, r, pred->raw, 1));
	json_object_set_new(o, "predicted_feasible", json_boolean(pred->feasible));
	if (ver) {
		json_object_set_new(o, "metrics", metrics_json(ver->raw, ver->ok));
		json_object_set_new(o, "feasible", json_boolean(ver->ok &&
								ver->feasible));
		/* the raw outputs end with the run's validity */
		json_object_set_new(o, "valid", json_boolean(ver->ok &&
							     ver->raw[valid_col()] >= 0.5));
	}
	return o;
}

/* The reliability constraints at a best point: P on the surfaces and
 * verified, with its interval and runs. */
static void reliability_json(const struct opt_study *j, const struct surr_result *r,
			     json_t *best)
{
	const struct surr_problem *sp = &j->sp;
	json_t *a;

	if (!sp->n_rel || !best)
		return;
	a = json_array();
	for (int k = 0; k < sp->n_rel; k++) {
		int c = sp->rel_con[k];
		json_t *o = json_pack("{ss}", "metric", metric_names[j->opt.con_metric[c]]);
		if (!isnan(j->opt.con_max[c]))
			json_object_set_new(o, "max", json_real(j->opt.con_max[c]));
		if (!isnan(j->opt.con_min[c]))
			json_object_set_new(o, "min", json_real(j->opt.con_min[c]));
		json_object_set_new(o, "probability", json_real(sp->rel_prob[k]));
		json_object_set_new(o, "p_predicted", num(r->rel_pred_p[k]));
		if (r->rel_runs[k]) {
			json_object_set_new(o, "p", num(r->rel_p[k]));
			json_object_set_new(o, "ci95", json_pack("[oo]", num(r->rel_ci[k][0]),
								  num(r->rel_ci[k][1])));
			json_object_set_new(o, "runs", json_integer(r->rel_runs[k]));
			json_object_set_new(o, "met", json_boolean(r->rel_p[k] >= sp->rel_prob[k]));
		}
		json_array_append_new(a, o);
	}
	json_object_set_new(best, "reliability", a);
}

static void optimum_json(const struct opt_study *j, const struct surr_result *r,
			 json_t *o)
{
	const struct algo_result *a = &r->r;
	int v = r->n_ver > 0;

	if (a->has_front) {
		json_t *f = json_array(), *drop = json_array();
		/* verified: the front is the runs that are ok, feasible and
		 * not dominated by another run; the others are dropped */
		for (int i = 0; i < a->n_front; i++)
			json_array_append_new(v && r->ver_keep && !r->ver_keep[i] ? drop : f,
					      point_json(j, r, &a->front[i],
							 v ? &r->ver[i] : NULL));
		json_object_set_new(o, "front", f);
		if (json_array_size(drop))
			json_object_set_new(o, "front_dropped", drop);
		else
			json_decref(drop);
		json_object_set_new(o, "hypervolume_predicted",
				    r->hv_predicted_untrusted ? json_null() :
				    num(a->hypervolume));
		if (v)
			json_object_set_new(o, "hypervolume", num(r->hv_verified));
	} else if (a->has_best) {
		json_object_set_new(o, "best", point_json(j, r, &a->best,
							  v ? &r->ver[0] : NULL));
		reliability_json(j, r, json_object_get(o, "best"));
	}
	if (r->best_doe >= 0) {
		int k = r->best_doe;
		json_object_set_new(o, "best_design_point", json_pack("{siso}",
			"index", k, "design", design_json(j->sp.opt ? j->sp.opt : &j->opt,
							  r->x + (size_t)k * r->n)));
		json_object_set_new(json_object_get(o, "best_design_point"), "metrics",
				    metrics_json(r->raw + (size_t)k * r->nr, 1));
	}
}

/* Design points and verification runs that ran but are not valid. */
static long invalid_runs(const struct surr_result *r)
{
	long n = 0;

	for (int k = 0; k < r->N; k++)
		n += r->ok[k] && r->raw[(size_t)k * r->nr + valid_col()] < 0.5;
	for (int i = 0; i < r->n_ver; i++)
		n += r->ver[i].ok && r->ver[i].raw[valid_col()] < 0.5;
	return n;
}

/* The fields a study's result opens with: its strategy, algorithm, speed,
 * design type and surface. */
static void study_head_json(const struct opt_study *j, const char *strategy, json_t *o)
{
	json_object_set_new(o, "strategy", json_string(strategy));
	json_object_set_new(o, "algorithm", json_string(j->opt.algo->name));
	json_object_set_new(o, "speed_kmh", json_real(j->opt.base.speed_kmh));
	json_object_set_new(o, "design_type", json_string(name_of(design_names,
							j->sp.sp.design)));
	json_object_set_new(o, "surface", json_string(name_of(learn_names,
							j->sp.sp.learn)));
}

static json_t *result_json(const struct opt_study *j, const struct surr_result *r)
{
	const struct algo_result *a = &r->r;
	struct pred_at at = {j->opt.lo, j->opt.hi, a->has_front && a->n_front ?
			     a->front[0].x : a->has_best ? a->best.x : NULL, 1};
	json_t *o = doe_json(j, r, at.x ? &at : NULL), *failed = json_array();

	for (int k = 0; k < r->N; k++)
		if (!r->ok[k])
			json_array_append_new(failed, json_pack("{siso}", "index", k,
				"reason", json_string(r->why[k] ? r->why[k] :
						      "the simulation failed")));
	study_head_json(j, "surrogate", o);
	json_object_set_new(o, "failed", failed);
	optimum_json(j, r, o);
	if (r->n_warn) {
		json_t *w = json_array();
		for (int k = 0; k < r->n_warn; k++)
			json_array_append_new(w, json_string(r->warn[k]));
		json_object_set_new(o, "warnings", w);
	}
	json_object_set_new(o, "evaluations", json_integer(r->evaluations));
	json_object_set_new(o, "invalid_runs", json_integer(invalid_runs(r)));
	json_object_set_new(o, "wall_s", json_real(r->wall_s));
	return o;
}

static json_t *region_json(const struct opt_problem *s, const double *lo,
			   const double *hi)
{
	json_t *o = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(o, s->var[i], json_pack("[ff]", lo[i], hi[i]));
	return o;
}

static json_t *warnings_json(const struct surr_result *r)
{
	json_t *w = json_array();
	for (int k = 0; k < r->n_warn; k++)
		json_array_append_new(w, json_string(r->warn[k]));
	return w;
}

/* One iteration of the sequential strategy: its region, design, fit,
 * verified optimum (or front, with the hypervolume of the front verified
 * up to it), and how far it moved. */
static json_t *iteration_json(const struct opt_study *j, const struct surr_result *r,
			      int k)
{
	const struct surr_iter *it = &r->iter[k];
	/* the fit's prediction through the iteration's optimum over its region
	 * (the grids only for the best iteration) */
	struct pred_at at = {it->lo, it->hi, it->res.r.has_best ? it->res.r.best.x : NULL,
			     k == r->best_iter};
	json_t *io = doe_json(j, &it->res, at.x ? &at : NULL);

	json_object_set_new(io, "iteration", json_integer(k + 1));
	json_object_set_new(io, "region", region_json(&j->opt, it->lo, it->hi));
	if (it->res.r.has_front) {
		optimum_json(j, &it->res, io);
		json_object_set_new(io, "front_hypervolume", num(-it->objective));
	} else {
		json_object_set_new(io, "best", point_json(j, &it->res, &it->res.r.best,
							   it->res.n_ver ? &it->res.ver[0] : NULL));
		reliability_json(j, &it->res, json_object_get(io, "best"));
	}
	json_object_set_new(io, "design_change", num(it->design_change));
	json_object_set_new(io, "objective_change", num(it->objective_change));
	json_object_set_new(io, "evaluations", json_integer(it->res.evaluations));
	return io;
}

/* The sequential strategy: every iteration, the answer (the best
 * verified design, or the verified front of every iteration filtered
 * for dominance), why it stopped. */
static json_t *sequential_json(const struct opt_study *j, const struct surr_result *r)
{
	json_t *o = json_object(), *its = json_array();

	study_head_json(j, "sequential", o);
	for (int k = 0; k < r->n_iter; k++)
		json_array_append_new(its, iteration_json(j, r, k));
	json_object_set_new(o, "iterations", its);
	if (r->r.has_front) {
		json_t *f = json_array();
		for (int i = 0; i < r->r.n_front; i++) {
			json_t *pt = point_json(j, r, &r->r.front[i], &r->ver[i]);
			json_object_set_new(pt, "iteration", json_integer(r->front_iter[i] + 1));
			json_array_append_new(f, pt);
		}
		json_object_set_new(o, "front", f);
		json_object_set_new(o, "hypervolume", num(r->hv_verified));
	} else {
		json_object_set_new(o, "best", point_json(j, r, &r->r.best, &r->ver[0]));
		reliability_json(j, r, json_object_get(o, "best"));
		json_object_set_new(o, "best_iteration", json_integer(r->best_iter + 1));
	}
	json_object_set_new(o, "stop", json_string(r->stop));
	if (r->n_warn)
		json_object_set_new(o, "warnings", warnings_json(r));
	json_object_set_new(o, "evaluations", json_integer(r->evaluations));
	json_object_set_new(o, "wall_s", json_real(r->wall_s));
	return o;
}

/* ---- the codec's calls (surrogate.h) ---- */

/* doe: the "strategy" is implied */
static json_t *with_strategy(json_t *body)
{
	json_t *b = json_is_object(body) ? json_copy(body) : json_object();

	if (!json_object_get(b, "strategy"))
		json_object_set_new(b, "strategy", json_string("surrogate"));
	return b;
}

json_t *surrogate_validate(json_t *body, int doe_only, struct err *e)
{
	struct surr_job *j;
	json_t *b, *c = NULL;

	if (doe_only && !json_is_object(body))
		return err_field(e, ERR_BAD_INPUT, "", "a surrogate problem must be "
				 "a JSON object"), NULL;
	b = doe_only ? with_strategy(body) : json_incref(body);
	j = xmalloc(sizeof(*j));
	if (job_parse(b, j, doe_only, e) == 0) {
		c = job_canonical(&j->st);
		scenario_release(&j->st.opt.base);
	}
	free(j);
	json_decref(b);
	return c;
}

long surrogate_cost(json_t *canonical, int doe_only)
{
	struct surr_job *j = xmalloc(sizeof(*j));
	struct err e;
	long c = -1;

	if (job_parse(canonical, j, doe_only, &e) == 0) {
		c = surr_cost(&j->st.sp);
		scenario_release(&j->st.opt.base);
	}
	free(j);
	return c;
}

int surrogate_parse(json_t *canonical, int doe_only, struct surr_job *j,
		    struct err *e)
{
	return job_parse(canonical, j, doe_only, e);
}

json_t *surrogate_result_json(const struct opt_study *st, const struct surr_result *r)
{
	if (st->sp.doe_only)
		return doe_json(st, r, NULL);
	return st->sp.sequential ? sequential_json(st, r) : result_json(st, r);
}

/* ---- the problem for an executor's task (api/surrogate_slurm.c) ---- */

struct surr_job *surrogate_problem_new(json_t *canonical, struct err *e)
{
	struct surr_job *j = xmalloc(sizeof(*j));

	if (job_parse(canonical, j, 1, e) == 0)
		return j;
	free(j);
	return NULL;
}

const struct surr_problem *surrogate_problem_of(const struct surr_job *j)
{
	return &j->st.sp;
}

void surrogate_problem_free(struct surr_job *j)
{
	if (!j)
		return;
	scenario_release(&j->st.opt.base);
	free(j);
}
