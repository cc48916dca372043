/*
 * This file contains the "optimization" job kind: the problem fields of
 * SPEC 6 parsed and checked into a struct opt_problem (every error names
 * its field), the canonical problem and its planned cost: the direct
 * strategy's codec (the kind itself is api/jobkinds.c's).  Algorithm names,
 * objective counts, the fields each algorithm reads and the cost come
 * from the optimiser table (optim/algo.h); the canonical form, the
 * result's JSON and CSV are api/optimization_encode.c.
 */
#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include "budget.h"
#include "optimization.h"
#include "optimization_rel.h"
#include "scenario.h"
#include "../study/optimize.h"
#include "../optim/sqp.h"

static const char *const opt_keys[] = {
	"algorithm", "variables", "objectives", "front", "constraints",
	"population", "generations", "seed", "starts", "max_iterations",
	"stall_generations", "tolerance", "crossover_fraction", "weights",
	"speeds_kmh", "reference_point", "require_valid", "version",
	"load_cases", "adaptive", "local_method", "schedule_smoothing", "metrics",
	"uncertainty", "reliability", NULL,
};

/* "metrics": named metrics (a point's raw outputs) only, 400 naming
 * the entry otherwise. */
static int parse_metric_list(json_t *v, struct opt_problem *s, struct err *e)
{
	if (metric_list_from_json(v, "metrics", &s->metrics, e))
		return -1;
	for (int k = 0; k < s->metrics.n; k++) {
		const struct metric_def *d = &metric_table[s->metrics.idx[k]];
		if (d->named)
			continue;
		for (size_t i = 0; i < json_array_size(v); i++) {
			if (strcmp(json_string_value(json_array_get(v, i)), d->name))
				continue;
			char f[32];
			snprintf(f, sizeof f, "metrics[%zu]", i);
			return err_field(e, ERR_BAD_INPUT, f, "'%s': '%s' is a time reported "
					 "beside a metric; an optimisation's points report "
					 "named metrics only", f, d->name);
		}
	}
	return 0;
}

static int metric_index(const char *name)
{
	for (int i = 0; metric_names[i]; i++)
		if (strcmp(metric_names[i], name) == 0)
			return i;
	return -1;
}

static long max_evaluations(void)
{
	return budget_get(BUDGET_EVALUATIONS);
}

/* ---- parsing ---- */

/* The integer and number fields: key, range, where they go.  A default
 * of -1 (population, generations) comes from the algorithm's entry. */
struct num_field {
	const char *key;
	int integer;
	double def, lo, hi;
	size_t off;
};

static const struct num_field num_fields[] = {
	{"population", 1, -1, 4, OPTIMIZATION_MAX_POP, offsetof(struct opt_problem, pop)},
	{"generations", 1, -1, 0, 100000, offsetof(struct opt_problem, gens)},
	{"starts", 1, 8, 1, 10000, offsetof(struct opt_problem, starts)},
	{"max_iterations", 1, 100, 1, 100000, offsetof(struct opt_problem, max_iter)},
	{"stall_generations", 1, 30, 1, 100000, offsetof(struct opt_problem, stall)},
	{"tolerance", 0, 1e-6, 0, 1, offsetof(struct opt_problem, tol)},
	{"crossover_fraction", 0, 0.8, 0, 1, offsetof(struct opt_problem, cx)},
};

static int get_field(json_t *obj, const struct num_field *f, double def,
		     struct opt_problem *s, struct err *e)
{
	json_t *v = json_object_get(obj, f->key);
	double d = def;

	if (v && !json_is_number(v))
		return err_field(e, ERR_BAD_INPUT, f->key, "'%s' must be %s", f->key,
				 f->integer ? "an integer" : "a number");
	if (v)
		d = json_number_value(v);
	if (v && f->integer && d != floor(d))
		return err_field(e, ERR_BAD_INPUT, f->key, "'%s' must be an integer, "
				 "got %g", f->key, d);
	if (v && !(d >= f->lo && d <= f->hi))
		return err_field(e, ERR_UNUSABLE, f->key, f->integer ?
				 "'%s' must be in [%.0f, %.0f], got %g" :
				 "'%s' must be in [%g, %g], got %g", f->key, f->lo,
				 f->hi, d);
	if (f->integer)
		*(int *)((char *)s + f->off) = (int)d;
	else
		*(double *)((char *)s + f->off) = d;
	return 0;
}

static int parse_sizes(json_t *b, struct opt_problem *s, struct err *e)
{
	for (size_t i = 0; i < sizeof(num_fields) / sizeof(num_fields[0]); i++) {
		const struct num_field *f = &num_fields[i];
		double def = f->def;
		if (def < 0)
			def = f->off == offsetof(struct opt_problem, pop) ?
			      s->algo->default_pop : s->algo->default_gens;
		if (get_field(b, f, def, s, e))
			return -1;
	}
	s->hv_exact_max = (int)budget_get(BUDGET_EXACT_HV_OBJECTIVES);
	if (!(s->algo->flags & ALGO_POPULATION))
		return 0;
	/* the whole run first: a problem over both is blamed on its length,
	 * as the evaluation budget below does */
	return budget_check(BUDGET_GENERATION_POINTS, "generations",
			    (double)s->pop * (s->gens + 1.0), e) ||
	       budget_check(BUDGET_POPULATION, "population", s->pop, e) ? -1 : 0;
}

struct named {
	const char *name;
	json_t *v;
};

static int by_name(const void *a, const void *b)
{
	return strcmp(((const struct named *)a)->name,
		      ((const struct named *)b)->name);
}

/* The name a variable goes by in the canonical problem: a design factor
 * or parameter without its "design." / "params." prefix. */
static const char *plain_name(const char *n)
{
	if (strncmp(n, "design.", 7) == 0 || strncmp(n, "params.", 7) == 0)
		return n + 7;
	return n;
}

/* A variable's bounds, written [lo, hi] or {"min", "max", "start"?} as a
 * calibration takes them.  The optimisers draw their starts from the
 * seed, so a start is checked (a number inside the bounds) and not used;
 * either form gives the same canonical problem.  0 / -1 with e set. */
static int variable_bounds(json_t *v, const char *f, double *lo, double *hi,
			   struct err *e)
{
	const char *k;
	json_t *x, *st = json_object_get(v, "start");

	if (json_is_array(v) && json_array_size(v) == 2 &&
	    json_is_number(json_array_get(v, 0)) && json_is_number(json_array_get(v, 1))) {
		*lo = json_number_value(json_array_get(v, 0));
		*hi = json_number_value(json_array_get(v, 1));
		return 0;
	}
	if (!json_is_object(v) || !json_is_number(json_object_get(v, "min")) ||
	    !json_is_number(json_object_get(v, "max")) || (st && !json_is_number(st)))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be [lo, hi] or "
				 "{\"min\", \"max\", \"start\"} with numbers", f);
	json_object_foreach(v, k, x)
		if (strcmp(k, "min") && strcmp(k, "max") && strcmp(k, "start"))
			return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' is not a field "
					 "(min, max, start)", f, k);
	*lo = json_number_value(json_object_get(v, "min"));
	*hi = json_number_value(json_object_get(v, "max"));
	if (st && !(json_number_value(st) >= *lo && json_number_value(st) <= *hi))
		return err_field(e, ERR_UNUSABLE, f, "'%s.start' %g outside [%g, %g]", f,
				 json_number_value(st), *lo, *hi);
	return 0;
}

/* A variable of a study without a built-in model: any name the solver
 * reads (a letter or '_', then letters, digits, '_'), finite bounds. */
static int free_variable(const char *key, json_t *v, int i, const char *f,
			 struct opt_problem *s, struct err *e)
{
	double lo = 0, hi = 0;
	int ok = isalpha((unsigned char)key[0]) || key[0] == '_';

	for (const char *c = key; *c; c++)
		ok &= isalnum((unsigned char)*c) || *c == '_';
	if (!ok || strlen(key) >= sizeof(s->var[0]))
		return err_field(e, ERR_UNUSABLE, f, "'%s': a variable of a study "
				 "without a model is a name of 1-%zu letters, digits "
				 "and '_', not starting with a digit", f,
				 sizeof(s->var[0]) - 1);
	for (int j = 0; j < i; j++)
		if (strcmp(s->var[j], key) == 0)
			return err_field(e, ERR_UNUSABLE, f, "'%s' is given twice", f);
	if (variable_bounds(v, f, &lo, &hi, e))
		return -1;
	if (!(lo < hi) || !isfinite(lo) || !isfinite(hi))
		return err_field(e, ERR_UNUSABLE, f, "'%s': bounds [%g, %g] (need "
				 "finite lo < hi)", f, lo, hi);
	snprintf(s->var[i], sizeof(s->var[i]), "%s", key);
	s->lo[i] = lo;
	s->hi[i] = hi;
	return 0;
}

static int parse_variable(const char *key, json_t *v, int i,
			  struct opt_problem *s, struct err *e)
{
	const char *name = plain_name(key);
	double cur, lo = 0, hi = 0;
	struct scenario t;
	struct err e2;
	char f[128];

	snprintf(f, sizeof(f), "variables.%s", key);
	if (s->free_vars)
		return free_variable(key, v, i, f, s, e);
	if (scenario_get(&s->base, key, &cur))
		return err_field(e, ERR_UNUSABLE, f, "'%s': unknown variable '%s' (a "
				 "design factor or parameter of model '%s', speed_kmh, "
				 "vehicle_mass_kg)", f, key, s->base.model->id);
	if (strlen(name) >= sizeof(s->var[0]))
		return err_field(e, ERR_UNUSABLE, f, "'%s': name too long", f);
	for (int j = 0; j < i; j++)
		if (strcmp(s->var[j], name) == 0)
			return err_field(e, ERR_UNUSABLE, f, "'%s' is given twice", f);
	if (variable_bounds(v, f, &lo, &hi, e))
		return -1;
	if (!(lo < hi))
		return err_field(e, ERR_UNUSABLE, f, "'%s': %s bounds [%g, %g] (need "
				 "lo < hi)", f, lo == hi ? "empty" : "inverted", lo, hi);
	memcpy(&t, &s->base, sizeof(t));
	if (scenario_set(&t, key, lo, &e2) || scenario_set(&t, key, hi, &e2))
		return err_field(e, ERR_UNUSABLE, f, "'%s': bounds [%g, %g] outside the "
				 "field's range (%s)", f, lo, hi, e2.msg);
	snprintf(s->var[i], sizeof(s->var[i]), "%s", name);
	s->lo[i] = lo;
	s->hi[i] = hi;
	return 0;
}

static int parse_variables(json_t *vars, struct opt_problem *s, struct err *e)
{
	struct named nv[OPTIM_MAX_VAR];
	const char *key;
	json_t *v;
	size_t n = 0;

	if (!vars || !json_is_object(vars))
		return err_field(e, ERR_BAD_INPUT, "variables", "'variables' %s "
				 "{\"name\": [lo, hi] or {min, max, start}, ...}",
				 vars ? "must be an object"
				 : "is required:");
	if (json_object_size(vars) == 0)
		return err_field(e, ERR_UNUSABLE, "variables", "'variables' must name "
				 "at least one field to vary");
	if (json_object_size(vars) > OPTIM_MAX_VAR)
		return err_field(e, ERR_UNUSABLE, "variables", "'variables': at most %d, "
				 "got %zu", OPTIM_MAX_VAR, json_object_size(vars));
	json_object_foreach(vars, key, v) {
		nv[n].name = key;
		nv[n++].v = v;
	}
	/* sorted: the problem (and its random streams) must not depend on
	 * the order the keys were written in */
	qsort(nv, n, sizeof(nv[0]), by_name);
	for (size_t i = 0; i < n; i++)
		if (parse_variable(nv[i].name, nv[i].v, (int)i, s, e))
			return -1;
	s->n_var = (int)n;
	return 0;
}

/* "name@CASE" (a load case by name) or {"metric": name, "over": "max" |
 * "mean"} into the metric index and *over (optimize.h); name without
 * '@' is the metric itself, or its worst case over the load cases. */
static int metric_over(json_t *v, const char *f, const struct opt_problem *s,
		       int allow_minus, int *minus, int *metric, int *over,
		       struct err *e)
{
	char name[96];
	const char *n, *at;

	*over = 0;
	*minus = 0;
	if (json_is_object(v) && s->n_case) {
		const char *key;
		json_t *x, *o = json_object_get(v, "over");
		json_object_foreach(v, key, x)
			if (strcmp(key, "metric") && strcmp(key, "over") &&
			    strcmp(key, "min") && strcmp(key, "max") &&
			    strcmp(key, "probability"))
				return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' is not a "
						 "field (metric, over, min, max, probability)", f, key);
		const char *ov = json_string_value(o);
		if (o && (!ov || (strcmp(ov, "max") && strcmp(ov, "mean"))))
			return err_field(e, ERR_UNUSABLE, f, "'%s.over' must be \"max\" "
					 "or \"mean\" (over the load cases)", f);
		*over = ov && strcmp(ov, "mean") == 0 ? OPT_OVER_MEAN : 0;
		v = json_object_get(v, "metric");
	}
	if (!json_is_string(v))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a metric name%s", f,
				 s->n_case ? " (name@CASE, or {\"metric\", \"over\"})" : "");
	n = json_string_value(v);
	if (allow_minus && n[0] == '-') {
		*minus = 1;
		n++;
	}
	snprintf(name, sizeof(name), "%s", n);
	if ((at = strchr(n, '@'))) {
		name[at - n] = 0;
		if (*over)
			return err_field(e, ERR_UNUSABLE, f, "'%s': a case and \"over\" "
					 "together", f);
		int c;
		for (c = 0; c < s->n_case; c++)
			if (strcmp(s->cases[c].name, at + 1) == 0)
				break;
		if (c == s->n_case)
			return err_field(e, ERR_UNUSABLE, f, "'%s': unknown load case "
					 "'%.40s'%s", f, at + 1, s->n_case ? ""
					 : " (the problem has no load_cases)");
		*over = c + 1;
	}
	*metric = metric_index(name);
	if (*metric < 0)
		return err_field(e, ERR_UNUSABLE, f, "'%s': unknown metric '%.60s' "
				 "(known: hic15, hic36, peak_vehicle_decel_g, "
				 "peak_occupant_decel_g, max_deformation_m, ...; '-name' "
				 "maximises)", f, name);
	return 0;
}

static int parse_objective(json_t *v, int i, struct opt_problem *s,
			   struct err *e)
{
	char f[64];

	snprintf(f, sizeof(f), "objectives[%d]", i);
	if (metric_over(v, f, s, 1, &s->obj_max[i], &s->obj_metric[i],
			&s->obj_over[i], e))
		return -1;
	for (int j = 0; j < i; j++)
		if (s->obj_metric[j] == s->obj_metric[i] &&
		    s->obj_over[j] == s->obj_over[i])
			return err_field(e, ERR_UNUSABLE, f, "'%s': metric '%s' is "
					 "already an objective", f,
					 metric_names[s->obj_metric[i]]);
	return 0;
}

static int parse_objectives(json_t *obj, struct opt_problem *s, struct err *e)
{
	int rc = 0;

	if (!obj)
		return err_field(e, ERR_BAD_INPUT, "objectives", "'objectives' is "
				 "required: [\"hic15\", \"-addon_energy_ratio\", ...]");
	if (json_is_string(obj)) /* one objective may be given bare */
		obj = json_pack("[O]", obj);
	else
		json_incref(obj);
	if (!json_is_array(obj) || json_array_size(obj) == 0 ||
	    json_array_size(obj) > OPTIM_MAX_OBJ)
		rc = err_field(e, ERR_BAD_INPUT, "objectives", "'objectives' must be an "
			       "array of 1 to %d metric names", OPTIM_MAX_OBJ);
	s->n_obj = rc ? 0 : (int)json_array_size(obj);
	for (int i = 0; !rc && i < s->n_obj; i++)
		rc = parse_objective(json_array_get(obj, i), i, s, e);
	json_decref(obj);
	return rc;
}

/* "load_cases" (SPEC 12; scenario.h's load_cases_from_json). */
static int parse_load_cases(json_t *v, struct opt_problem *s, struct err *e)
{
	s->n_case = 0;
	if (!v)
		return 0;
	if (s->n_speed)
		return err_field(e, ERR_UNUSABLE, "load_cases", "'load_cases' and "
				 "'speeds_kmh' together: each case has its speed");
	return load_cases_from_json(v, "load_cases", s->cases, OPT_MAX_CASES,
				    &s->n_case, e);
}

static int parse_constraint(json_t *o, int k, struct opt_problem *s,
			    struct err *e)
{
	const char *key;
	json_t *v, *m, *lo, *hi;
	char f[64];

	snprintf(f, sizeof(f), "constraints[%d]", k);
	if (!json_is_object(o))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be {\"metric\": name, "
				 "\"max\": value} (or \"min\")", f);
	json_object_foreach(o, key, v) {
		if (strcmp(key, "metric") && strcmp(key, "min") && strcmp(key, "max") &&
		    strcmp(key, "probability") && (strcmp(key, "over") || !s->n_case))
			return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' is not a field "
					 "(metric, min, max, probability%s)", f, key,
					 s->n_case ? ", over" : "");
		if (strcmp(key, "metric") && strcmp(key, "over") && !json_is_number(v))
			return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' must be a number",
					 f, key);
	}
	m = json_object_get(o, "metric");
	if (!json_is_string(m))
		return err_field(e, ERR_BAD_INPUT, f, "'%s.metric' must be a metric "
				 "name", f);
	if (s->n_case) {
		int minus;
		char mf[80];
		snprintf(mf, sizeof(mf), "%s.metric", f);
		if (metric_over(o, mf, s, 0, &minus, &s->con_metric[k],
				&s->con_over[k], e))
			return -1;
	} else {
		s->con_metric[k] = metric_index(json_string_value(m));
		if (s->con_metric[k] < 0)
			return err_field(e, ERR_UNUSABLE, f, "'%s.metric': unknown metric "
					 "'%.60s'", f, json_string_value(m));
	}
	lo = json_object_get(o, "min");
	hi = json_object_get(o, "max");
	s->con_min[k] = lo ? json_number_value(lo) : NAN;
	s->con_max[k] = hi ? json_number_value(hi) : NAN;
	if (!lo && !hi)
		return err_field(e, ERR_UNUSABLE, f, "'%s' needs \"min\" or \"max\"", f);
	if (s->con_min[k] > s->con_max[k])
		return err_field(e, ERR_UNUSABLE, f, "'%s': min %g above max %g", f,
				 s->con_min[k], s->con_max[k]);
	return optimization_rel_constraint(o, k, f, s, e);
}

static int parse_constraints(json_t *c, struct opt_problem *s, struct err *e)
{
	s->n_con = 0;
	s->n_rel = 0;
	if (!c)
		return 0;
	/* one constraint slot is the implicit "the run is valid" */
	if (!json_is_array(c) || json_array_size(c) > OPTIM_MAX_CON - 1)
		return err_field(e, ERR_BAD_INPUT, "constraints", "'constraints' must "
				 "be an array of at most %d {\"metric\", \"min\", "
				 "\"max\"}", OPTIM_MAX_CON - 1);
	for (size_t i = 0; i < json_array_size(c); i++, s->n_con++)
		if (parse_constraint(json_array_get(c, i), (int)i, s, e))
			return -1;
	return 0;
}

/* speeds_kmh, and speed_kmh set to the first when the scenario has none. */
static int parse_speeds(json_t *b, struct opt_problem *s, struct err *e)
{
	json_t *v = json_object_get(b, "speeds_kmh");
	char f[48];

	if (!v)
		return 0;
	if (!json_is_array(v) || json_array_size(v) == 0 ||
	    json_array_size(v) > OPTIMIZATION_MAX_SPEEDS)
		return err_field(e, ERR_BAD_INPUT, "speeds_kmh", "'speeds_kmh' must be "
				 "an array of 1 to %d speeds", OPTIMIZATION_MAX_SPEEDS);
	for (size_t i = 0; i < json_array_size(v); i++) {
		json_t *x = json_array_get(v, i);
		snprintf(f, sizeof(f), "speeds_kmh[%zu]", i);
		if (!json_is_number(x) || !(json_number_value(x) >= 0 &&
		    json_number_value(x) <= SCENARIO_MAX_SPEED_KMH))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a speed in "
					 "[0, %g] km/h", f, SCENARIO_MAX_SPEED_KMH);
		s->speeds[i] = json_number_value(x);
	}
	s->n_speed = (int)json_array_size(v);
	/* the scenario needs a speed; the first stands in */
	if (!json_object_get(b, "speed_kmh"))
		json_object_set_new(b, "speed_kmh", json_real(s->speeds[0]));
	return 0;
}

static const char *const number_words[] = {"no", "one", "two", "three", "four"};

/* The algorithm (named, or the default for the objective count), checked
 * against the objective count from its table entry. */
static int parse_algorithm(json_t *v, struct opt_problem *s, struct err *e)
{
	const struct algo *a;
	char names[128];

	a = v ? algo_find(json_string_value(v)) : algo_default(s->n_obj);
	if (!a) {
		algo_names(names, sizeof(names), ", ", 0, -1);
		return err_field(e, ERR_UNUSABLE, "algorithm", "'algorithm': unknown "
				 "'%.40s' (%s)", json_string_value(v), names);
	}
	s->algo = a;
	algo_names(names, sizeof(names), " or ", 0, s->n_obj);
	if (s->n_obj > a->max_obj && a->max_obj == 1)
		return err_field(e, ERR_UNUSABLE, "objectives", "'objectives': algorithm "
				 "'%s' takes one objective (use %s for %d)", a->name,
				 names, s->n_obj);
	if (s->n_obj > a->max_obj)
		return err_field(e, ERR_UNUSABLE, "objectives", "'objectives': algorithm "
				 "'%s' takes at most %d objectives", a->name, a->max_obj);
	if (s->n_obj < a->min_obj)
		return err_field(e, ERR_UNUSABLE, "objectives", "'objectives': %s needs "
				 "at least %s objectives", a->name,
				 number_words[a->min_obj]);
	return 0;
}

static int parse_weights(json_t *v, struct opt_problem *s, struct err *e)
{
	double sum = 0;

	for (int i = 0; i < s->n_obj; i++)
		s->weights[i] = 1;
	if (!(s->algo->flags & ALGO_WEIGHTS) || !v)
		return 0;
	if (!json_is_array(v) || (int)json_array_size(v) != s->n_obj)
		return err_field(e, ERR_BAD_INPUT, "weights", "'weights' must be an array "
				 "of %d numbers, one per objective", s->n_obj);
	for (int i = 0; i < s->n_obj; i++) {
		json_t *w = json_array_get(v, i);
		if (!json_is_number(w) || !(json_number_value(w) >= 0) ||
		    !isfinite(json_number_value(w)))
			return err_field(e, ERR_UNUSABLE, "weights", "'weights[%d]' must "
					 "be a number >= 0", i);
		s->weights[i] = json_number_value(w);
		sum += s->weights[i];
	}
	if (!(sum > 0))
		return err_field(e, ERR_UNUSABLE, "weights", "'weights' must not all "
				 "be 0");
	return 0;
}

static int parse_front(json_t *v, struct opt_problem *s, struct err *e)
{
	char names[128];

	if (!v)
		return 0;
	if (!json_is_string(v) || (strcmp(json_string_value(v), "pareto") &&
				   strcmp(json_string_value(v), "anti-pareto")))
		return err_field(e, ERR_UNUSABLE, "front", "'front' must be \"pareto\" "
				 "or \"anti-pareto\"");
	s->anti = strcmp(json_string_value(v), "anti-pareto") == 0;
	algo_names(names, sizeof(names), " or ", ALGO_FRONT, -1);
	if (s->anti && !(s->algo->flags & ALGO_FRONT))
		return err_field(e, ERR_UNUSABLE, "front", "'front': \"anti-pareto\" "
				 "needs algorithm %s", names);
	return 0;
}

/* "local_method": the local search of the algorithms that run one
 * (optim/sqp.h); absent or "auto": SLSQP, or COBYLA when an objective or a
 * constraint is a non-smooth metric (the metric table's smooth column). */
static int parse_local(json_t *v, struct opt_problem *s, struct err *e)
{
	char names[128];
	int m;

	if (!v)
		return 0;
	if (!json_is_string(v))
		return err_field(e, ERR_BAD_INPUT, "local_method", "'local_method' "
				 "must be a string: \"auto\", \"slsqp\", \"cobyla\" "
				 "or \"bobyqa\"");
	m = sqp_method_find(json_string_value(v));
	if (m < 0)
		return err_field(e, ERR_UNUSABLE, "local_method", "'local_method' "
				 "must be \"auto\", \"slsqp\", \"cobyla\" or "
				 "\"bobyqa\", got \"%.40s\"", json_string_value(v));
	algo_names(names, sizeof(names), " or ", ALGO_LOCAL, -1);
	if (!(s->algo->flags & ALGO_LOCAL))
		return err_field(e, ERR_UNUSABLE, "local_method", "'local_method' "
				 "needs algorithm %s", names);
	s->local_method = m;
	return 0;
}

/* "schedule_smoothing": w >= 0, dimensionless (study/optimize.h): with
 * speeds_kmh, one objective and an algorithm that takes one, a second,
 * smooth schedule beside the per-speed optima. */
static int parse_smoothing(json_t *v, struct opt_problem *s, struct err *e)
{
	double w;

	if (!v)
		return 0;
	if (!json_is_number(v))
		return err_field(e, ERR_BAD_INPUT, "schedule_smoothing",
				 "'schedule_smoothing' must be a number >= 0 (the "
				 "penalty on a factor's change between neighbouring "
				 "speeds, a fraction of its range, squared, relative "
				 "to the objective)");
	w = json_number_value(v);
	if (!(w >= 0 && w <= 1e6))
		return err_field(e, ERR_UNUSABLE, "schedule_smoothing",
				 "'schedule_smoothing' must be in [0, 1e6], got %g", w);
	if (w > 0 && s->n_speed < 2)
		return err_field(e, ERR_UNUSABLE, "schedule_smoothing",
				 "'schedule_smoothing' needs 'speeds_kmh' with at "
				 "least 2 speeds");
	if (w > 0 && (s->n_obj != 1 || (s->algo->flags & (ALGO_FRONT | ALGO_WEIGHTS))))
		return err_field(e, ERR_UNUSABLE, "schedule_smoothing",
				 "'schedule_smoothing' needs one objective and "
				 "algorithm sqp, ga, hybrid or de");
	s->smoothing = w;
	return 0;
}

static int parse_reference(json_t *v, struct opt_problem *s, struct err *e)
{
	if (!v)
		return 0;
	if (!json_is_array(v) || (int)json_array_size(v) != s->n_obj)
		return err_field(e, ERR_BAD_INPUT, "reference_point", "'reference_point' "
				 "must be an array of %d numbers, one per objective "
				 "(metric units)", s->n_obj);
	for (int i = 0; i < s->n_obj; i++) {
		json_t *r = json_array_get(v, i);
		if (!json_is_number(r))
			return err_field(e, ERR_BAD_INPUT, "reference_point",
					 "'reference_point[%d]' must be a number", i);
		s->ref[i] = json_number_value(r);
	}
	s->has_ref = 1;
	return 0;
}

static int parse_rest(json_t *b, struct opt_problem *s, struct err *e)
{
	json_t *v;

	if (parse_variables(json_object_get(b, "variables"), s, e) ||
	    parse_constraints(json_object_get(b, "constraints"), s, e))
		return -1;
	for (int i = 0; i < s->n_var; i++)
		if (s->n_case && strcmp(s->var[i], "speed_kmh") == 0)
			return err_field(e, ERR_UNUSABLE, "variables.speed_kmh",
					 "'variables.speed_kmh' cannot be varied "
					 "together with 'load_cases'");
	for (int i = 0; i < s->n_var; i++)
		if (s->n_speed && strcmp(s->var[i], "speed_kmh") == 0)
			return err_field(e, ERR_UNUSABLE, "variables.speed_kmh",
					 "'variables.speed_kmh' cannot be varied "
					 "together with 'speeds_kmh'");
	if (parse_weights(json_object_get(b, "weights"), s, e) ||
	    parse_front(json_object_get(b, "front"), s, e) ||
	    parse_local(json_object_get(b, "local_method"), s, e) ||
	    parse_smoothing(json_object_get(b, "schedule_smoothing"), s, e) ||
	    parse_reference(json_object_get(b, "reference_point"), s, e) ||
	    parse_sizes(b, s, e))
		return -1;
	if (s->n_case) {
		/* the raw outputs: every metric, the validity, one per objective
		 * or constraint read in one case or as the mean (optimize.h) */
		int nm = 0, extra = 0;
		while (metric_names[nm])
			nm++;
		for (int i = 0; i < s->n_obj; i++)
			extra += s->obj_over[i] != 0;
		for (int j = 0; j < s->n_con; j++)
			extra += s->con_over[j] != 0;
		if (nm + 1 + extra > OPTIM_MAX_RAW)
			return err_field(e, ERR_UNUSABLE, "constraints", "'constraints': "
					 "at most %d objectives and constraints may read a "
					 "single load case or the mean", OPTIM_MAX_RAW - nm - 1);
	}
	v = json_object_get(b, "adaptive");
	if (v && !json_is_boolean(v))
		return err_field(e, ERR_BAD_INPUT, "adaptive", "'adaptive' must be true "
				 "or false");
	s->adaptive = v && json_is_true(v);
	if (s->adaptive && !s->n_case)
		return err_field(e, ERR_UNUSABLE, "adaptive", "'adaptive' needs "
				 "'load_cases' (each case is then solved alone too)");
	if (s->adaptive && s->n_obj != 1)
		return err_field(e, ERR_UNUSABLE, "adaptive", "'adaptive' takes one "
				 "objective (got %d)", s->n_obj);
	if (parse_metric_list(json_object_get(b, "metrics"), s, e))
		return -1;
	v = json_object_get(b, "require_valid");
	if (v && !json_is_boolean(v))
		return err_field(e, ERR_BAD_INPUT, "require_valid", "'require_valid' "
				 "must be true or false");
	s->require_valid = !v || json_is_true(v);
	v = json_object_get(b, "seed");
	s->seed = 1;
	if (v && (!json_is_integer(v) || json_integer_value(v) < 0))
		return err_field(e, ERR_BAD_INPUT, "seed", "'seed' must be an integer "
				 ">= 0");
	if (v)
		s->seed = json_integer_value(v);
	if (optimization_rel_parse(b, s, e))
		return -1;
	if (opt_problem_cost(s) > max_evaluations()) {
		const char *f = optimization_rel_blame(s, max_evaluations());
		return err_field(e, ERR_TOO_LARGE, f ? f : s->algo->flags & ALGO_STARTS ?
				 "starts" : "generations", "the problem plans %ld "
				 "evaluations%s, more than the limit of %ld",
				 opt_problem_cost(s), f ? " (model runs: each candidate "
				 "at every reliability sample, each result point verified)"
				 : "", max_evaluations());
	}
	return 0;
}

/* Parse a problem body (or a canonical problem) into s; free_vars: the
 * variables are free names (optimize.h).  0 / -1; on success the caller
 * releases s->base (scenario_release). */
static int problem_parse(json_t *body, int free_vars, struct opt_problem *s,
			 struct err *e)
{
	json_t *b = NULL, *v;
	int rc = -1;

	opt_problem_init(s);
	s->free_vars = free_vars;
	if (!json_is_object(body))
		return err_field(e, ERR_BAD_INPUT, "", "an optimisation problem must "
				 "be a JSON object");
	b = json_copy(body);
	if (parse_speeds(b, s, e) || scenario_from_json(b, opt_keys, &s->base, e))
		goto out;
	s->base.pulse = 0;
	v = json_object_get(b, "algorithm");
	if (v && !json_is_string(v)) {
		err_field(e, ERR_BAD_INPUT, "algorithm", "'algorithm' must be a string");
		goto out;
	}
	if (parse_load_cases(json_object_get(b, "load_cases"), s, e) ||
	    parse_objectives(json_object_get(b, "objectives"), s, e) ||
	    parse_algorithm(v, s, e) || parse_rest(b, s, e))
		goto out;
	rc = 0;
out:
	json_decref(b);
	if (rc)
		scenario_release(&s->base);
	return rc;
}

int optimization_parse(json_t *body, struct opt_problem *s, struct err *e)
{
	return problem_parse(body, 0, s, e);
}

int optimization_parse_free(json_t *body, struct opt_problem *s, struct err *e)
{
	return problem_parse(body, 1, s, e);
}

json_t *optimization_validate(json_t *body, struct err *e)
{
	struct opt_problem *s = xmalloc(sizeof(*s));
	json_t *c = NULL;

	if (problem_parse(body, 0, s, e) == 0) {
		c = optimization_canonical(s);
		scenario_release(&s->base);
	}
	free(s);
	return c;
}

long optimization_cost(json_t *canonical)
{
	struct opt_problem *s = xmalloc(sizeof(*s));
	struct err e;
	long c = -1;

	if (problem_parse(canonical, 0, s, &e) == 0) {
		c = opt_problem_cost(s);
		scenario_release(&s->base);
	}
	free(s);
	return c;
}
