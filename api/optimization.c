/*
 * This file contains the "optimization" job kind: the problem fields of
 * SPEC 6 parsed and checked (every error names its field), the canonical
 * problem, its planned cost, the binding of a scenario to an optim/
 * problem (variables set with scenario_set on a copy of the prepared base
 * scenario, raw outputs = every scalar metric of metric_names[]), the run
 * per speed with progress, cancellation and checkpoints, and the result.
 *
 * Checkpoints hold the current population (its points and raw outputs),
 * the generation and the counters, plus the results of the speeds already
 * solved; a resumed job seeds the evaluator's cache with the population
 * and continues with the generation's own random stream, so it ends with
 * the same result as a run that was never interrupted.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "optimization.h"
#include "scenario.h"
#include "../optim/front.h"
#include "../optim/ga.h"
#include "../optim/nsga2.h"
#include "../optim/problem.h"
#include "../optim/sqp.h"
#include "../common/clock.h"

enum { ALG_SQP, ALG_GA, ALG_HYBRID, ALG_WEIGHTED, ALG_NSGA2, ALG_N };

static const char *const alg_names[ALG_N] = {"sqp", "ga", "hybrid",
					     "weighted", "nsga2"};

#define CHECKPOINT_VERSION 1

struct spec {
	struct scenario base;
	int alg;
	int n_var;
	char var[OPTIM_MAX_VAR][64];
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];
	int n_obj;
	int obj_metric[OPTIM_MAX_OBJ];
	int obj_max[OPTIM_MAX_OBJ];       /* 1: "-name", maximised */
	double weights[OPTIM_MAX_OBJ];
	int anti;                         /* front: "anti-pareto" */
	int n_con;
	int con_metric[OPTIM_MAX_CON];
	double con_min[OPTIM_MAX_CON], con_max[OPTIM_MAX_CON]; /* NAN: none */
	int pop, gens, starts, max_iter, stall;
	double tol, cx;
	long long seed;
	int n_speed;                      /* 0: the scenario's speed only */
	double speeds[OPTIMIZATION_MAX_SPEEDS];
	int has_ref;
	double ref[OPTIM_MAX_OBJ];        /* in metric units */
};

static const char *const opt_keys[] = {
	"algorithm", "variables", "objectives", "front", "constraints",
	"population", "generations", "seed", "starts", "max_iterations",
	"stall_generations", "tolerance", "crossover_fraction", "weights",
	"speeds_kmh", "reference_point", "version", NULL,
};

static int n_metrics(void)
{
	int n = 0;
	while (metric_names[n])
		n++;
	return n;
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
	const char *s = getenv("CRASHPULSE_MAX_EVALUATIONS");
	long v = s ? strtol(s, NULL, 10) : 0;
	return v > 0 ? v : OPTIMIZATION_MAX_EVALUATIONS;
}

/* ---- parsing ---- */

static int get_int(json_t *obj, const char *key, int def, int lo, int hi,
		   int *out, struct err *e)
{
	json_t *v = json_object_get(obj, key);
	double d;

	if (!v) {
		*out = def;
		return 0;
	}
	if (!json_is_number(v))
		return err_field(e, 400, key, "'%s' must be an integer", key);
	d = json_number_value(v);
	if (d != floor(d))
		return err_field(e, 400, key, "'%s' must be an integer, got %g", key, d);
	if (!(d >= lo && d <= hi))
		return err_field(e, 422, key, "'%s' must be in [%d, %d], got %g", key,
				 lo, hi, d);
	*out = (int)d;
	return 0;
}

static int get_num(json_t *obj, const char *key, double def, double lo,
		   double hi, double *out, struct err *e)
{
	json_t *v = json_object_get(obj, key);
	if (!v) {
		*out = def;
		return 0;
	}
	if (!json_is_number(v))
		return err_field(e, 400, key, "'%s' must be a number", key);
	*out = json_number_value(v);
	if (!(*out >= lo && *out <= hi))
		return err_field(e, 422, key, "'%s' must be in [%g, %g], got %g", key,
				 lo, hi, *out);
	return 0;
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

static int parse_variables(json_t *vars, struct spec *s, struct err *e)
{
	struct named nv[OPTIM_MAX_VAR];
	const char *key;
	json_t *v;
	size_t n = 0;
	char f[128];

	if (!vars)
		return err_field(e, 400, "variables", "'variables' is required: "
				 "{\"name\": [lo, hi], ...}");
	if (!json_is_object(vars))
		return err_field(e, 400, "variables", "'variables' must be an object "
				 "{\"name\": [lo, hi], ...}");
	if (json_object_size(vars) == 0)
		return err_field(e, 422, "variables", "'variables' must name at least "
				 "one field to vary");
	if (json_object_size(vars) > OPTIM_MAX_VAR)
		return err_field(e, 422, "variables", "'variables': at most %d, got %zu",
				 OPTIM_MAX_VAR, json_object_size(vars));
	json_object_foreach(vars, key, v) {
		nv[n].name = key;
		nv[n].v = v;
		n++;
	}
	/* sorted: the problem (and its random streams) must not depend on
	 * the order the keys were written in */
	qsort(nv, n, sizeof(nv[0]), by_name);
	for (size_t i = 0; i < n; i++) {
		const char *name = plain_name(nv[i].name);
		double cur, lo, hi;
		struct scenario t;
		struct err e2;

		snprintf(f, sizeof(f), "variables.%s", nv[i].name);
		if (scenario_get(&s->base, nv[i].name, &cur))
			return err_field(e, 422, f, "'%s': unknown variable '%s' (a design "
					 "factor or parameter of model '%s', speed_kmh, "
					 "vehicle_mass_kg)", f, nv[i].name, s->base.model->id);
		if (strlen(name) >= sizeof(s->var[0]))
			return err_field(e, 422, f, "'%s': name too long", f);
		for (size_t j = 0; j < i; j++)
			if (strcmp(s->var[j], name) == 0)
				return err_field(e, 422, f, "'%s' is given twice", f);
		if (!json_is_array(nv[i].v) || json_array_size(nv[i].v) != 2 ||
		    !json_is_number(json_array_get(nv[i].v, 0)) ||
		    !json_is_number(json_array_get(nv[i].v, 1)))
			return err_field(e, 400, f, "'%s' must be [lo, hi]", f);
		lo = json_number_value(json_array_get(nv[i].v, 0));
		hi = json_number_value(json_array_get(nv[i].v, 1));
		if (!(lo < hi))
			return err_field(e, 422, f, "'%s': %s bounds [%g, %g] (need lo < hi)",
					 f, lo == hi ? "empty" : "inverted", lo, hi);
		memcpy(&t, &s->base, sizeof(t));
		if (scenario_set(&t, nv[i].name, lo, &e2) ||
		    scenario_set(&t, nv[i].name, hi, &e2))
			return err_field(e, 422, f, "'%s': bounds [%g, %g] outside the "
					 "field's range (%s)", f, lo, hi, e2.msg);
		snprintf(s->var[i], sizeof(s->var[i]), "%s", name);
		s->lo[i] = lo;
		s->hi[i] = hi;
	}
	s->n_var = (int)n;
	return 0;
}

static int parse_objectives(json_t *obj, struct spec *s, struct err *e)
{
	char f[64];

	if (!obj)
		return err_field(e, 400, "objectives", "'objectives' is required: "
				 "[\"hic15\", \"-addon_energy_ratio\", ...]");
	if (json_is_string(obj)) /* one objective may be given bare */
		obj = json_pack("[O]", obj);
	else
		json_incref(obj);
	if (!json_is_array(obj) || json_array_size(obj) == 0 ||
	    json_array_size(obj) > OPTIM_MAX_OBJ) {
		json_decref(obj);
		return err_field(e, 400, "objectives", "'objectives' must be an array "
				 "of 1 to %d metric names", OPTIM_MAX_OBJ);
	}
	s->n_obj = (int)json_array_size(obj);
	for (int i = 0; i < s->n_obj; i++) {
		json_t *v = json_array_get(obj, i);
		const char *n;
		snprintf(f, sizeof(f), "objectives[%d]", i);
		if (!json_is_string(v)) {
			json_decref(obj);
			return err_field(e, 400, f, "'%s' must be a metric name", f);
		}
		n = json_string_value(v);
		s->obj_max[i] = n[0] == '-';
		s->obj_metric[i] = metric_index(n + s->obj_max[i]);
		if (s->obj_metric[i] < 0) {
			int r = err_field(e, 422, f, "'%s': unknown metric '%.60s' (known: "
					  "hic15, hic36, peak_vehicle_decel_g, "
					  "peak_occupant_decel_g, max_deformation_m, ...; "
					  "'-name' maximises)", f, n);
			json_decref(obj);
			return r;
		}
		for (int j = 0; j < i; j++)
			if (s->obj_metric[j] == s->obj_metric[i]) {
				json_decref(obj);
				return err_field(e, 422, f, "'%s': metric '%s' is already an "
						 "objective", f, n);
			}
	}
	json_decref(obj);
	return 0;
}

static int parse_constraints(json_t *c, struct spec *s, struct err *e)
{
	char f[64];
	const char *key;
	json_t *v;

	s->n_con = 0;
	if (!c)
		return 0;
	if (!json_is_array(c) || json_array_size(c) > OPTIM_MAX_CON)
		return err_field(e, 400, "constraints", "'constraints' must be an "
				 "array of at most %d {\"metric\", \"min\", \"max\"}",
				 OPTIM_MAX_CON);
	for (size_t i = 0; i < json_array_size(c); i++) {
		json_t *o = json_array_get(c, i), *m;
		int k = s->n_con;
		snprintf(f, sizeof(f), "constraints[%zu]", i);
		if (!json_is_object(o))
			return err_field(e, 400, f, "'%s' must be {\"metric\": name, "
					 "\"max\": value} (or \"min\")", f);
		json_object_foreach(o, key, v) {
			if (strcmp(key, "metric") && strcmp(key, "min") && strcmp(key, "max"))
				return err_field(e, 400, f, "'%s.%s' is not a field (metric, "
						 "min, max)", f, key);
			if (strcmp(key, "metric") && !json_is_number(v))
				return err_field(e, 400, f, "'%s.%s' must be a number", f, key);
		}
		m = json_object_get(o, "metric");
		if (!json_is_string(m))
			return err_field(e, 400, f, "'%s.metric' must be a metric name", f);
		s->con_metric[k] = metric_index(json_string_value(m));
		if (s->con_metric[k] < 0)
			return err_field(e, 422, f, "'%s.metric': unknown metric '%.60s'", f,
					 json_string_value(m));
		s->con_min[k] = json_object_get(o, "min") ?
			json_number_value(json_object_get(o, "min")) : NAN;
		s->con_max[k] = json_object_get(o, "max") ?
			json_number_value(json_object_get(o, "max")) : NAN;
		if (isnan(s->con_min[k]) && isnan(s->con_max[k]))
			return err_field(e, 422, f, "'%s' needs \"min\" or \"max\"", f);
		if (s->con_min[k] > s->con_max[k])
			return err_field(e, 422, f, "'%s': min %g above max %g", f,
					 s->con_min[k], s->con_max[k]);
		s->n_con++;
	}
	return 0;
}

static long spec_cost(const struct spec *s)
{
	long ga = (long)s->pop * (s->gens + 1);
	long local = (long)s->max_iter * (2 * s->n_var + 1);
	long per;
	switch (s->alg) {
	case ALG_SQP: per = (long)s->starts * local; break;
	case ALG_GA: per = ga; break;
	case ALG_NSGA2: per = ga; break;
	default: per = ga + local + 1; break;
	}
	return per * (s->n_speed > 0 ? s->n_speed : 1);
}

/* Parse a problem body (or a canonical problem) into s.  0 / -1. */
static int spec_parse(json_t *body, struct spec *s, struct err *e)
{
	json_t *b = NULL, *v;
	int rc = -1, defpop;

	memset(s, 0, sizeof(*s));
	scenario_init(&s->base);
	if (!json_is_object(body)) {
		err_field(e, 400, "", "an optimisation problem must be a JSON object");
		goto out;
	}
	b = json_copy(body);
	v = json_object_get(b, "speeds_kmh");
	if (v) {
		if (!json_is_array(v) || json_array_size(v) == 0 ||
		    json_array_size(v) > OPTIMIZATION_MAX_SPEEDS) {
			err_field(e, 400, "speeds_kmh", "'speeds_kmh' must be an array of "
				  "1 to %d speeds", OPTIMIZATION_MAX_SPEEDS);
			goto out;
		}
		for (size_t i = 0; i < json_array_size(v); i++) {
			json_t *x = json_array_get(v, i);
			char f[48];
			snprintf(f, sizeof(f), "speeds_kmh[%zu]", i);
			if (!json_is_number(x) || !(json_number_value(x) >= 0 &&
			    json_number_value(x) <= SCENARIO_MAX_SPEED_KMH)) {
				err_field(e, 400, f, "'%s' must be a speed in [0, %g] km/h",
					  f, SCENARIO_MAX_SPEED_KMH);
				goto out;
			}
			s->speeds[i] = json_number_value(x);
		}
		s->n_speed = (int)json_array_size(v);
		/* the scenario needs a speed; the first stands in */
		if (!json_object_get(b, "speed_kmh"))
			json_object_set_new(b, "speed_kmh", json_real(s->speeds[0]));
	}
	if (scenario_from_json(b, opt_keys, &s->base, e))
		goto out;
	s->base.pulse = 0;

	v = json_object_get(b, "algorithm");
	if (v && !json_is_string(v)) {
		err_field(e, 400, "algorithm", "'algorithm' must be a string");
		goto out;
	}
	if (parse_objectives(json_object_get(b, "objectives"), s, e))
		goto out;
	s->alg = -1;
	if (!v) {
		s->alg = s->n_obj > 1 ? ALG_NSGA2 : ALG_HYBRID;
	} else {
		for (int i = 0; i < ALG_N; i++)
			if (strcmp(json_string_value(v), alg_names[i]) == 0)
				s->alg = i;
		if (s->alg < 0) {
			err_field(e, 422, "algorithm", "'algorithm': unknown '%.40s' (sqp, "
				  "ga, hybrid, weighted, nsga2)", json_string_value(v));
			goto out;
		}
	}
	if ((s->alg == ALG_SQP || s->alg == ALG_GA || s->alg == ALG_HYBRID) &&
	    s->n_obj != 1) {
		err_field(e, 422, "objectives", "'objectives': algorithm '%s' takes one "
			  "objective (use weighted or nsga2 for %d)", alg_names[s->alg],
			  s->n_obj);
		goto out;
	}
	if (s->alg == ALG_NSGA2 && s->n_obj < 2) {
		err_field(e, 422, "objectives", "'objectives': nsga2 needs at least "
			  "two objectives");
		goto out;
	}
	if (parse_variables(json_object_get(b, "variables"), s, e) ||
	    parse_constraints(json_object_get(b, "constraints"), s, e))
		goto out;
	for (int i = 0; i < s->n_var; i++)
		if (s->n_speed && strcmp(s->var[i], "speed_kmh") == 0) {
			err_field(e, 422, "variables.speed_kmh", "'variables.speed_kmh' "
				  "cannot be varied together with 'speeds_kmh'");
			goto out;
		}

	v = json_object_get(b, "weights");
	for (int i = 0; i < s->n_obj; i++)
		s->weights[i] = 1;
	if (s->alg == ALG_WEIGHTED && v) {
		double sum = 0;
		if (!json_is_array(v) || (int)json_array_size(v) != s->n_obj) {
			err_field(e, 400, "weights", "'weights' must be an array of %d "
				  "numbers, one per objective", s->n_obj);
			goto out;
		}
		for (int i = 0; i < s->n_obj; i++) {
			json_t *w = json_array_get(v, i);
			if (!json_is_number(w) || !(json_number_value(w) >= 0) ||
			    !isfinite(json_number_value(w))) {
				err_field(e, 422, "weights", "'weights[%d]' must be a number "
					  ">= 0", i);
				goto out;
			}
			s->weights[i] = json_number_value(w);
			sum += s->weights[i];
		}
		if (!(sum > 0)) {
			err_field(e, 422, "weights", "'weights' must not all be 0");
			goto out;
		}
	}
	v = json_object_get(b, "front");
	if (v) {
		if (!json_is_string(v) || (strcmp(json_string_value(v), "pareto") &&
		    strcmp(json_string_value(v), "anti-pareto"))) {
			err_field(e, 422, "front", "'front' must be \"pareto\" or "
				  "\"anti-pareto\"");
			goto out;
		}
		s->anti = strcmp(json_string_value(v), "anti-pareto") == 0;
		if (s->anti && s->alg != ALG_NSGA2) {
			err_field(e, 422, "front", "'front': \"anti-pareto\" needs "
				  "algorithm nsga2");
			goto out;
		}
	}
	v = json_object_get(b, "reference_point");
	if (v) {
		if (!json_is_array(v) || (int)json_array_size(v) != s->n_obj) {
			err_field(e, 400, "reference_point", "'reference_point' must be an "
				  "array of %d numbers, one per objective (metric units)",
				  s->n_obj);
			goto out;
		}
		for (int i = 0; i < s->n_obj; i++) {
			json_t *r = json_array_get(v, i);
			if (!json_is_number(r)) {
				err_field(e, 400, "reference_point", "'reference_point[%d]' "
					  "must be a number", i);
				goto out;
			}
			s->ref[i] = json_number_value(r);
		}
		s->has_ref = 1;
	}
	defpop = s->alg == ALG_NSGA2 ? 100 : 50;
	if (get_int(b, "population", defpop, 4, OPTIMIZATION_MAX_POP, &s->pop, e) ||
	    get_int(b, "generations", 100, 0, 100000, &s->gens, e) ||
	    get_int(b, "starts", 8, 1, 10000, &s->starts, e) ||
	    get_int(b, "max_iterations", 100, 1, 100000, &s->max_iter, e) ||
	    get_int(b, "stall_generations", 30, 1, 100000, &s->stall, e) ||
	    get_num(b, "tolerance", 1e-6, 0, 1, &s->tol, e) ||
	    get_num(b, "crossover_fraction", 0.8, 0, 1, &s->cx, e))
		goto out;
	v = json_object_get(b, "seed");
	s->seed = 1;
	if (v) {
		if (!json_is_integer(v) || json_integer_value(v) < 0) {
			err_field(e, 400, "seed", "'seed' must be an integer >= 0");
			goto out;
		}
		s->seed = json_integer_value(v);
	}
	if (spec_cost(s) > max_evaluations()) {
		err_field(e, 413, s->alg == ALG_SQP ? "starts" : "generations",
			  "the problem plans %ld evaluations, more than the limit of %ld",
			  spec_cost(s), max_evaluations());
		goto out;
	}
	rc = 0;
out:
	json_decref(b);
	if (rc)
		scenario_release(&s->base);
	return rc;
}

static json_t *spec_canonical(const struct spec *s)
{
	json_t *c = scenario_canonical(&s->base), *v, *p, *d;
	const struct model *m = s->base.model;
	char ver[96];

	/* a default target follows each speed; only a user's own is kept */
	if (!s->base.target_set)
		json_object_del(c, "target");
	/* only the parameters the user set: the others follow the model's
	 * defaults and vehicle mass scaling (which a variable may change) */
	p = json_object_get(c, "params");
	for (int i = 0; p && i < m->n_params; i++)
		if (!s->base.params_set[i])
			json_object_del(p, m->params[i].name);
	d = json_object_get(c, "design");
	for (int i = 0; i < s->n_var; i++) {
		if (d)
			json_object_del(d, s->var[i]);
		if (p)
			json_object_del(p, s->var[i]);
	}
	if (p && json_object_size(p) == 0)
		json_object_del(c, "params");
	if (s->n_speed) {
		json_object_del(c, "speed_kmh");
		v = json_array();
		for (int i = 0; i < s->n_speed; i++)
			json_array_append_new(v, json_real(s->speeds[i]));
		json_object_set_new(c, "speeds_kmh", v);
	}
	json_object_del(c, "pulse");
	snprintf(ver, sizeof(ver), "%s/%s", CRASHPULSE_VERSION, m->version);
	json_object_set_new(c, "version", json_string(ver));
	json_object_set_new(c, "algorithm", json_string(alg_names[s->alg]));
	v = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(v, s->var[i], json_pack("[ff]", s->lo[i], s->hi[i]));
	json_object_set_new(c, "variables", v);
	v = json_array();
	for (int i = 0; i < s->n_obj; i++) {
		char n[80];
		snprintf(n, sizeof(n), "%s%s", s->obj_max[i] ? "-" : "",
			 metric_names[s->obj_metric[i]]);
		json_array_append_new(v, json_string(n));
	}
	json_object_set_new(c, "objectives", v);
	v = json_array();
	for (int j = 0; j < s->n_con; j++) {
		json_t *o = json_pack("{ss}", "metric", metric_names[s->con_metric[j]]);
		if (!isnan(s->con_min[j]))
			json_object_set_new(o, "min", json_real(s->con_min[j]));
		if (!isnan(s->con_max[j]))
			json_object_set_new(o, "max", json_real(s->con_max[j]));
		json_array_append_new(v, o);
	}
	json_object_set_new(c, "constraints", v);
	json_object_set_new(c, "seed", json_integer(s->seed));
	if (s->alg == ALG_SQP) {
		json_object_set_new(c, "starts", json_integer(s->starts));
	}
	if (s->alg != ALG_NSGA2 && s->alg != ALG_GA)
		json_object_set_new(c, "max_iterations", json_integer(s->max_iter));
	if (s->alg != ALG_SQP) {
		json_object_set_new(c, "population", json_integer(s->pop));
		json_object_set_new(c, "generations", json_integer(s->gens));
	}
	if (s->alg == ALG_GA || s->alg == ALG_HYBRID || s->alg == ALG_WEIGHTED) {
		json_object_set_new(c, "stall_generations", json_integer(s->stall));
		json_object_set_new(c, "tolerance", json_real(s->tol));
		json_object_set_new(c, "crossover_fraction", json_real(s->cx));
	}
	if (s->alg == ALG_WEIGHTED) {
		v = json_array();
		for (int i = 0; i < s->n_obj; i++)
			json_array_append_new(v, json_real(s->weights[i]));
		json_object_set_new(c, "weights", v);
	}
	if (s->alg == ALG_NSGA2)
		json_object_set_new(c, "front", json_string(s->anti ? "anti-pareto"
								     : "pareto"));
	if (s->has_ref) {
		v = json_array();
		for (int i = 0; i < s->n_obj; i++)
			json_array_append_new(v, json_real(s->ref[i]));
		json_object_set_new(c, "reference_point", v);
	}
	return c;
}

static json_t *opt_validate(json_t *body, struct err *e)
{
	struct spec *s = xmalloc(sizeof(*s));
	json_t *c = NULL;

	if (spec_parse(body, s, e) == 0) {
		c = spec_canonical(s);
		scenario_release(&s->base);
	}
	free(s);
	return c;
}

static long opt_cost(json_t *canonical)
{
	struct spec *s = xmalloc(sizeof(*s));
	struct err e;
	long c = -1;

	if (spec_parse(canonical, s, &e) == 0) {
		c = spec_cost(s);
		scenario_release(&s->base);
	}
	free(s);
	return c;
}

/* ---- binding a scenario to an optim problem ---- */

struct bind {
	const struct spec *s;
	struct scenario sc;    /* the base at this speed (shares model data) */
};

struct bind_thread {
	struct solver *solver;
	struct sim sim;
};

static void *bind_tctx_new(void *ud)
{
	struct bind_thread *t = xmalloc(sizeof(*t));
	(void)ud;
	t->solver = solver_new();
	sim_init(&t->sim);
	return t;
}

static void bind_tctx_free(void *ud, void *tctx)
{
	struct bind_thread *t = tctx;
	(void)ud;
	sim_release(&t->sim);
	solver_free(t->solver);
	free(t);
}

static int bind_eval(void *ud, void *tctx, const double *x, double *raw)
{
	const struct bind *b = ud;
	struct bind_thread *t = tctx;
	struct scenario sc;
	struct err e;

	/* a shallow copy: scenario_set only writes plain fields, and the
	 * model data is shared read-only (as sweep_point does) */
	memcpy(&sc, &b->sc, sizeof(sc));
	for (int i = 0; i < b->s->n_var; i++)
		if (scenario_set(&sc, b->s->var[i], x[i], &e))
			return -1;
	if (sim_run(&sc, t->solver, &t->sim, &e))
		return -1;
	for (int k = 0; metric_names[k]; k++)
		if (metric_get(&t->sim.mx, metric_names[k], &raw[k]))
			return -1;
	return 0;
}

static void bind_problem(const struct spec *s, struct bind *b,
			 struct optim_problem *p)
{
	memset(p, 0, sizeof(*p));
	p->n_var = s->n_var;
	for (int i = 0; i < s->n_var; i++) {
		p->lo[i] = s->lo[i];
		p->hi[i] = s->hi[i];
	}
	p->n_raw = n_metrics();
	p->n_obj = s->n_obj;
	for (int i = 0; i < s->n_obj; i++) {
		p->obj_raw[i] = s->obj_metric[i];
		p->obj_sign[i] = (s->obj_max[i] ? -1 : 1) * (s->anti ? -1 : 1);
		p->obj_weight[i] = s->weights[i];
		p->obj_scale[i] = 1;
	}
	p->weighted = s->alg == ALG_WEIGHTED;
	p->n_con = s->n_con;
	for (int j = 0; j < s->n_con; j++) {
		p->con_raw[j] = s->con_metric[j];
		p->con_lo[j] = s->con_min[j];
		p->con_hi[j] = s->con_max[j];
	}
	p->eval = bind_eval;
	p->tctx_new = bind_tctx_new;
	p->tctx_free = bind_tctx_free;
	p->ud = b;
}

/* ---- the run ---- */

struct run {
	const struct spec *s;
	struct job_ctx *ctx;
	struct optim_eval *ev;
	double t0, wall_before, last_progress;
	long planned;
	long req_before, comp_before;  /* counters of the speeds done */
	long done_at_start;            /* evaluations before this session */
	int speed_index;
	int generation;
	json_t *snapshot;              /* owned */
	json_t *done;                  /* per-speed results so far, owned */
	int cancelled;
};

static json_t *design_json(const struct spec *s, const double *x)
{
	json_t *d = json_object();
	for (int i = 0; i < s->n_var; i++)
		json_object_set_new(d, s->var[i], json_real(x[i]));
	return d;
}

static json_t *metrics_json(const double *raw)
{
	json_t *m = json_object();
	for (int k = 0; metric_names[k]; k++)
		json_object_set_new(m, metric_names[k], json_real(raw[k]));
	return m;
}

/* {design, metrics} of an evaluated point (from the cache). */
static json_t *point_json(struct run *r, const double *x)
{
	double raw[OPTIM_MAX_RAW];
	int ok = 0;
	json_t *o = json_object();

	json_object_set_new(o, "design", design_json(r->s, x));
	if (optim_eval_lookup(r->ev, x, raw, &ok) && ok)
		json_object_set_new(o, "metrics", metrics_json(raw));
	else
		json_object_set_new(o, "metrics", json_null());
	return o;
}

static void report(struct run *r, int force)
{
	struct job_progress pr;
	double now = clock_mono_s();

	if (!r->ctx->progress || (!force && now - r->last_progress < 1.0))
		return;
	r->last_progress = now;
	memset(&pr, 0, sizeof(pr));
	pr.done = r->req_before + (r->ev ? optim_eval_requested(r->ev) : 0);
	pr.planned = r->planned;
	pr.generation = r->generation;
	pr.elapsed_s = r->wall_before + now - r->t0;
	{
		/* rate of this session only: a resumed job's earlier work
		 * took no time here */
		long here = pr.done - r->done_at_start;
		double el = now - r->t0;
		pr.eta_s = pr.done >= pr.planned ? 0 :
			here > 0 && el > 0 ? (pr.planned - pr.done) * el / here : -1;
	}
	pr.snapshot = r->snapshot;
	r->ctx->progress(r->ctx, &pr);
}

static int tick(void *ud)
{
	struct run *r = ud;
	if (r->ctx->cancelled && r->ctx->cancelled(r->ctx)) {
		r->cancelled = 1;
		return 1;
	}
	report(r, 0);
	return 0;
}

static void set_snapshot(struct run *r, json_t *snap)
{
	json_decref(r->snapshot);
	r->snapshot = snap;
}

static json_t *rows_json(const double *v, int n, int w)
{
	json_t *a = json_array();
	for (int i = 0; i < n; i++) {
		json_t *row = json_array();
		for (int k = 0; k < w; k++)
			json_array_append_new(row, json_real(v[(size_t)i * w + k]));
		json_array_append_new(a, row);
	}
	return a;
}

/* A population for a checkpoint: points and their raw outputs. */
static json_t *population_json(struct run *r, const double *x, int n)
{
	const struct optim_problem *p = optim_eval_problem(r->ev);
	double *raw = xcalloc((size_t)n * p->n_raw, sizeof(double));
	json_t *o = json_object(), *ok = json_array();

	for (int i = 0; i < n; i++) {
		int good = 0;
		if (!optim_eval_lookup(r->ev, x + (size_t)i * p->n_var,
				       raw + (size_t)i * p->n_raw, &good))
			good = 0;
		if (!good)
			memset(raw + (size_t)i * p->n_raw, 0, p->n_raw * sizeof(double));
		json_array_append_new(ok, json_boolean(good));
	}
	json_object_set_new(o, "x", rows_json(x, n, p->n_var));
	json_object_set_new(o, "raw", rows_json(raw, n, p->n_raw));
	json_object_set_new(o, "ok", ok);
	free(raw);
	return o;
}

/* Read a checkpointed population back, seeding the cache.  Returns the
 * points (n rows, malloc'd) or NULL when the state does not fit. */
static double *population_load(struct run *r, json_t *o, int n)
{
	const struct optim_problem *p = optim_eval_problem(r->ev);
	json_t *X = json_object_get(o, "x"), *R = json_object_get(o, "raw");
	json_t *OK = json_object_get(o, "ok");
	double *x, raw[OPTIM_MAX_RAW];

	if (!json_is_array(X) || !json_is_array(R) || !json_is_array(OK) ||
	    (int)json_array_size(X) != n || (int)json_array_size(R) != n ||
	    (int)json_array_size(OK) != n)
		return NULL;
	x = xmalloc((size_t)n * p->n_var * sizeof(double));
	for (int i = 0; i < n; i++) {
		json_t *xr = json_array_get(X, i), *rr = json_array_get(R, i);
		if ((int)json_array_size(xr) != p->n_var ||
		    (int)json_array_size(rr) != p->n_raw) {
			free(x);
			return NULL;
		}
		for (int k = 0; k < p->n_var; k++)
			x[(size_t)i * p->n_var + k] = json_number_value(json_array_get(xr, k));
		for (int k = 0; k < p->n_raw; k++)
			raw[k] = json_number_value(json_array_get(rr, k));
		optim_eval_seed(r->ev, x + (size_t)i * p->n_var, raw,
				json_is_true(json_array_get(OK, i)));
	}
	return x;
}

/* Cancellation is also polled at every generation (and SQP start), not
 * only from the evaluator's timed tick, so a cancel lands at the next
 * boundary whatever the speed of the machine. */
static void poll_cancel(struct run *r)
{
	if (r->ctx->cancelled && r->ctx->cancelled(r->ctx)) {
		r->cancelled = 1;
		optim_eval_stop(r->ev);
	}
}

static void checkpoint(struct run *r, json_t *algo)
{
	json_t *st;

	if (!r->ctx->checkpoint) {
		json_decref(algo);
		poll_cancel(r);
		return;
	}
	st = json_object();
	json_object_set_new(st, "checkpoint", json_integer(CHECKPOINT_VERSION));
	json_object_set_new(st, "speed_index", json_integer(r->speed_index));
	json_object_set(st, "done", r->done);
	json_object_set_new(st, "requested", json_integer(r->req_before +
		optim_eval_requested(r->ev)));
	json_object_set_new(st, "computed", json_integer(r->comp_before +
		optim_eval_computed(r->ev)));
	json_object_set_new(st, "wall_s", json_real(r->wall_before + clock_mono_s() - r->t0));
	json_object_set_new(st, "algo", algo);
	r->ctx->checkpoint(r->ctx, st);
	json_decref(st);
	poll_cancel(r);
}

/* The algorithm state of the checkpoint being resumed, if it is for
 * this speed and phase. */
static json_t *resume_algo(struct run *r, const char *phase)
{
	json_t *st = r->ctx->resume, *a;
	if (!st || json_integer_value(json_object_get(st, "speed_index")) !=
	    r->speed_index)
		return NULL;
	a = json_object_get(st, "algo");
	if (!json_is_object(a) || !json_is_string(json_object_get(a, "phase")) ||
	    strcmp(json_string_value(json_object_get(a, "phase")), phase))
		return NULL;
	return a;
}

/* Counters as the checkpoint had them, relative to this speed. */
static void resume_counts(struct run *r)
{
	json_t *st = r->ctx->resume;
	long req = json_integer_value(json_object_get(st, "requested"));
	long comp = json_integer_value(json_object_get(st, "computed"));
	optim_eval_set_counts(r->ev, req - r->req_before, comp - r->comp_before);
}

static double metric_of(const struct spec *s, int i, const double *f)
{
	/* internal minimised value back to the metric */
	return f[i] * (s->obj_max[i] ? -1 : 1) * (s->anti ? -1 : 1);
}

static json_t *best_json(struct run *r, const double *x, double cv)
{
	json_t *o = point_json(r, x);
	json_object_set_new(o, "feasible", json_boolean(cv <= 0));
	return o;
}

/* ---- GA (also the first phase of hybrid and weighted) ---- */

static int run_ga(struct run *r, double *best_x, double *best_f,
		  double *best_cv, json_t *out)
{
	const struct spec *s = r->s;
	struct ga_opts o;
	struct ga g;
	json_t *a;
	int b;

	ga_opts_default(&o);
	o.pop = s->pop;
	o.generations = s->gens;
	o.stall_generations = s->stall;
	o.tolerance = s->tol;
	o.crossover_fraction = s->cx;
	o.seed = (uint64_t)s->seed;
	o.stream = (uint64_t)r->speed_index;
	ga_init(&g, r->ev, &o);
	a = resume_algo(r, "ga");
	double *x0 = a ? population_load(r, json_object_get(a, "population"), g.n) : NULL;
	if (x0) {
		ga_restore(&g, (int)json_integer_value(json_object_get(a, "generation")),
			   x0, (int)json_integer_value(json_object_get(a, "stall")),
			   json_number_value(json_object_get(a, "ref_f")),
			   json_number_value(json_object_get(a, "ref_cv")));
		resume_counts(r);
		free(x0);
	} else {
		ga_start(&g);
	}
	for (;;) {
		b = ga_best(&g);
		r->generation = g.gen;
		set_snapshot(r, json_pack("{so}", "best", best_json(r, g.x + (size_t)b * g.nv,
								   g.cv[b])));
		if (!optim_eval_stopped(r->ev)) {
			a = json_pack("{sssisisfsf}", "phase", "ga", "generation", g.gen,
				      "stall", g.stall, "ref_f", g.ref_f, "ref_cv", g.ref_cv);
			json_object_set_new(a, "population", population_json(r, g.x, g.n));
			checkpoint(r, a);
		}
		report(r, 0);
		if (ga_done(&g))
			break;
		ga_step(&g);
	}
	b = ga_best(&g);
	memcpy(best_x, g.x + (size_t)b * g.nv, g.nv * sizeof(double));
	*best_f = g.f[b];
	*best_cv = g.cv[b];
	json_object_set_new(out, "generations", json_integer(g.gen));
	json_object_set_new(out, "stop", json_string(ga_state_name(g.state)));
	ga_release(&g);
	return optim_eval_stopped(r->ev) ? -1 : 0;
}

static json_t *sqp_point_json(struct run *r, const struct sqp_point *pt)
{
	json_t *o = json_object();
	json_object_set_new(o, "start", design_json(r->s, pt->x0));
	json_object_set_new(o, "design", design_json(r->s, pt->x));
	json_object_set_new(o, "objective", json_real(r->s->alg == ALG_WEIGHTED ?
		pt->f : metric_of(r->s, 0, &pt->f)));
	json_object_set_new(o, "feasible", json_boolean(pt->cv <= 0));
	json_object_set_new(o, "status", json_string(sqp_status_name(pt->status)));
	json_object_set_new(o, "iterations", json_integer(pt->iterations));
	return o;
}

static void sqp_opts_of(const struct run *r, struct sqp_opts *o)
{
	sqp_opts_default(o);
	o->starts = r->s->starts;
	o->max_iter = r->s->max_iter;
	o->seed = (uint64_t)r->s->seed;
	o->stream = (uint64_t)r->speed_index;
}

static int run_sqp(struct run *r, json_t *out)
{
	const struct optim_problem *p = optim_eval_problem(r->ev);
	struct sqp_opts o;
	struct sqp_point *pts;
	json_t *starts = json_array(), *a;
	int k0 = 0, b = -1, rc = 0;

	sqp_opts_of(r, &o);
	pts = xcalloc(o.starts, sizeof(*pts));
	a = resume_algo(r, "sqp");
	if (a && json_is_array(json_object_get(a, "points"))) {
		/* the end points of the starts done, as numbers */
		json_t *pa = json_object_get(a, "points");
		int nv = p->n_var;
		for (size_t i = 0; i < json_array_size(pa) && (int)i < o.starts; i++) {
			json_t *row = json_array_get(pa, i);
			if ((int)json_array_size(row) != 2 * nv + 4)
				break;
			for (int k = 0; k < nv; k++) {
				pts[i].x0[k] = json_number_value(json_array_get(row, k));
				pts[i].x[k] = json_number_value(json_array_get(row, nv + k));
			}
			pts[i].f = json_number_value(json_array_get(row, 2 * nv));
			pts[i].cv = json_number_value(json_array_get(row, 2 * nv + 1));
			pts[i].status = (int)json_number_value(json_array_get(row, 2 * nv + 2));
			pts[i].iterations = (int)json_number_value(json_array_get(row, 2 * nv + 3));
			k0 = (int)i + 1;
		}
		resume_counts(r);
		/* the end points' outputs, for the result */
		for (int i = 0; i < k0; i++) {
			double f, cv;
			if (!optim_eval_lookup(r->ev, pts[i].x, NULL, NULL)) {
				long q = optim_eval_requested(r->ev);
				long c = optim_eval_computed(r->ev);
				optim_eval_points(r->ev, 1, pts[i].x, NULL, &f, NULL, &cv);
				optim_eval_set_counts(r->ev, q, c);
			}
		}
	}
	for (int k = k0; k < o.starts; k++) {
		double x0[OPTIM_MAX_VAR];
		sqp_start_point(p, &o, k, x0);
		sqp_local(r->ev, &o, x0, &pts[k]);
		if (optim_eval_stopped(r->ev)) {
			rc = -1;
			goto out;
		}
		r->generation = k + 1;
		b = sqp_best(pts, k + 1);
		set_snapshot(r, json_pack("{so}", "best", best_json(r, pts[b].x, pts[b].cv)));
		json_t *rows = json_array();
		for (int i = 0; i <= k; i++) {
			json_t *row = json_array();
			for (int j = 0; j < p->n_var; j++)
				json_array_append_new(row, json_real(pts[i].x0[j]));
			for (int j = 0; j < p->n_var; j++)
				json_array_append_new(row, json_real(pts[i].x[j]));
			json_array_append_new(row, json_real(pts[i].f));
			json_array_append_new(row, json_real(pts[i].cv));
			json_array_append_new(row, json_integer(pts[i].status));
			json_array_append_new(row, json_integer(pts[i].iterations));
			json_array_append_new(rows, row);
		}
		checkpoint(r, json_pack("{ssso}", "phase", "sqp", "points", rows));
		report(r, 0);
	}
	b = sqp_best(pts, o.starts);
	for (int k = 0; k < o.starts; k++)
		json_array_append_new(starts, sqp_point_json(r, &pts[k]));
	json_object_set_new(out, "best", best_json(r, pts[b].x, pts[b].cv));
	json_object_set_new(out, "starts", starts);
	starts = NULL;
out:
	json_decref(starts);
	free(pts);
	return rc;
}

static int run_hybrid(struct run *r, json_t *out)
{
	const struct optim_problem *p = optim_eval_problem(r->ev);
	double x[OPTIM_MAX_VAR], f, cv;
	struct sqp_opts o;
	struct sqp_point pt;
	json_t *ga = json_object();

	if (run_ga(r, x, &f, &cv, ga)) {
		json_decref(ga);
		return -1;
	}
	json_object_set_new(ga, "best", best_json(r, x, cv));
	json_object_set_new(out, "ga", ga);
	sqp_opts_of(r, &o);
	sqp_local(r->ev, &o, x, &pt);
	if (optim_eval_stopped(r->ev))
		return -1;
	json_object_set_new(out, "sqp", sqp_point_json(r, &pt));
	/* SLSQP starts at the GA's best and keeps the best point it saw */
	if (optim_better(f, cv, pt.f, pt.cv) < 0) {
		memcpy(pt.x, x, p->n_var * sizeof(double));
		pt.cv = cv;
	}
	json_object_set_new(out, "best", best_json(r, pt.x, pt.cv));
	return 0;
}

/* Reference point in the internal (minimised) space: the stated one, or
 * per objective a constraint bound on the worse side of the metric, or
 * the worst value on the front plus a tenth of the front's span. */
static void reference(const struct spec *s, const double *F, int n, int nf,
		      double *ref)
{
	for (int i = 0; i < nf; i++) {
		double sign = (s->obj_max[i] ? -1 : 1) * (s->anti ? -1 : 1);
		double lo = INFINITY, hi = -INFINITY;
		int found = 0;
		if (s->has_ref) {
			ref[i] = sign * s->ref[i];
			continue;
		}
		for (int j = 0; j < s->n_con; j++) {
			double bound;
			if (s->con_metric[j] != s->obj_metric[i])
				continue;
			bound = sign > 0 ? s->con_max[j] : s->con_min[j];
			if (!isnan(bound)) {
				ref[i] = sign * bound;
				found = 1;
			}
		}
		if (found)
			continue;
		for (int k = 0; k < n; k++) {
			lo = F[(size_t)k * nf + i] < lo ? F[(size_t)k * nf + i] : lo;
			hi = F[(size_t)k * nf + i] > hi ? F[(size_t)k * nf + i] : hi;
		}
		if (n == 0) {
			ref[i] = 0;
			continue;
		}
		double span = hi - lo > 0 ? hi - lo : (fabs(hi) > 0 ? fabs(hi) : 1);
		ref[i] = hi + 0.1 * span;
	}
}

struct fp {
	double key;
	int i;
};

static int fp_cmp(const void *a, const void *b)
{
	const struct fp *x = a, *y = b;
	if (x->key < y->key)
		return -1;
	if (x->key > y->key)
		return 1;
	return x->i - y->i;
}

static int run_nsga2(struct run *r, json_t *out)
{
	const struct spec *s = r->s;
	struct nsga2_opts o;
	struct nsga2 g;
	json_t *a, *front = NULL;
	int rc = 0;

	nsga2_opts_default(&o);
	o.pop = s->pop;
	o.generations = s->gens;
	o.seed = (uint64_t)s->seed;
	o.stream = (uint64_t)r->speed_index;
	nsga2_init(&g, r->ev, &o);
	a = resume_algo(r, "nsga2");
	double *x0 = a ? population_load(r, json_object_get(a, "population"), g.n) : NULL;
	if (x0) {
		nsga2_restore(&g, (int)json_integer_value(json_object_get(a, "generation")), x0);
		resume_counts(r);
		free(x0);
	} else {
		nsga2_start(&g);
	}
	for (;;) {
		r->generation = g.gen;
		if (!optim_eval_stopped(r->ev)) {
			a = json_pack("{sssi}", "phase", "nsga2", "generation", g.gen);
			json_object_set_new(a, "population", population_json(r, g.x, g.n));
			checkpoint(r, a);
		}
		/* the current first front as the progress snapshot, at most
		 * about once a second (building it costs JSON) */
		if (r->ctx->progress && clock_mono_s() - r->last_progress >= 1.0) {
			json_t *cur = json_array();
			for (int i = 0; i < g.n; i++)
				if (g.rank[i] == 0 && g.cv[i] <= 0)
					json_array_append_new(cur, point_json(r, g.x + (size_t)i * g.nv));
			set_snapshot(r, json_pack("{so}", "front", cur));
			report(r, 1);
		}
		if (nsga2_done(&g))
			break;
		nsga2_step(&g);
	}
	if (optim_eval_stopped(r->ev)) {
		rc = -1;
		goto out;
	}
	{
		int n = g.n, nf = g.nf, k = 0, *keep = xmalloc(n * sizeof(int));
		int *idx = xmalloc(n * sizeof(int));
		double *F = xmalloc((size_t)n * nf * sizeof(double));
		struct fp *ord = xmalloc(n * sizeof(*ord));
		double ref[OPTIM_MAX_OBJ];
		json_t *refj = json_object();

		for (int i = 0; i < n; i++)
			if (g.cv[i] <= 0) {
				memcpy(F + (size_t)k * nf, g.f + (size_t)i * nf,
				       nf * sizeof(double));
				idx[k++] = i;
			}
		front_filter(F, k, nf, keep);
		int m = 0;
		for (int j = 0; j < k; j++)
			if (keep[j]) {
				/* drop repeated designs (same objectives, same x) */
				memcpy(F + (size_t)m * nf, F + (size_t)j * nf,
				       nf * sizeof(double));
				idx[m++] = idx[j];
			}
		reference(s, F, m, nf, ref);
		double hv = front_hypervolume(F, m, nf, ref);
		for (int j = 0; j < m; j++) {
			ord[j].key = metric_of(s, 0, F + (size_t)j * nf);
			ord[j].i = idx[j];
		}
		qsort(ord, m, sizeof(*ord), fp_cmp);
		front = json_array();
		for (int j = 0; j < m; j++)
			json_array_append_new(front, point_json(r, g.x + (size_t)ord[j].i * g.nv));
		for (int i = 0; i < nf; i++) {
			char n2[80];
			snprintf(n2, sizeof(n2), "%s%s", s->obj_max[i] ? "-" : "",
				 metric_names[s->obj_metric[i]]);
			json_object_set_new(refj, n2, json_real(metric_of(s, i, ref)));
		}
		json_object_set_new(out, "front", front);
		json_object_set_new(out, "hypervolume", json_real(hv));
		json_object_set_new(out, "reference_point", refj);
		json_object_set_new(out, "generations", json_integer(g.gen));
		free(keep);
		free(idx);
		free(F);
		free(ord);
	}
out:
	nsga2_release(&g);
	return rc;
}

/* Normalising scales of a weighted problem: |objective| at the centre of
 * the box (1 where that is 0), evaluated once. */
static void weighted_scales(struct run *r, struct optim_problem *p,
			    const struct bind *b, json_t *out)
{
	double x[OPTIM_MAX_VAR], raw[OPTIM_MAX_RAW];
	struct bind_thread *t = bind_tctx_new(NULL);
	json_t *sc = json_array();

	for (int i = 0; i < p->n_var; i++)
		x[i] = 0.5 * (p->lo[i] + p->hi[i]);
	int ok = bind_eval((void *)b, t, x, raw) == 0;
	for (int i = 0; i < p->n_obj; i++) {
		double v = ok ? fabs(raw[p->obj_raw[i]]) : 0;
		p->obj_scale[i] = v > 1e-12 ? v : 1;
		json_array_append_new(sc, json_real(p->obj_scale[i]));
	}
	bind_tctx_free(NULL, t);
	json_object_set_new(out, "scales", sc);
	(void)r;
}

static json_t *solve_speed(struct run *r, double speed, struct err *e)
{
	const struct spec *s = r->s;
	struct bind b;
	struct optim_problem p;
	json_t *out = json_object();
	int rc;

	b.s = s;
	memcpy(&b.sc, &s->base, sizeof(b.sc));
	if (s->n_speed && scenario_set(&b.sc, "speed_kmh", speed, e)) {
		json_decref(out);
		return NULL;
	}
	bind_problem(s, &b, &p);
	json_object_set_new(out, "speed_kmh", json_real(speed));
	if (s->alg == ALG_WEIGHTED)
		weighted_scales(r, &p, &b, out);
	r->ev = optim_eval_new(&p, r->ctx->workers > 0 ? r->ctx->workers : 1);
	optim_eval_set_tick(r->ev, tick, r, 0.25);
	switch (s->alg) {
	case ALG_SQP: rc = run_sqp(r, out); break;
	case ALG_GA: {
		double x[OPTIM_MAX_VAR], f, cv;
		rc = run_ga(r, x, &f, &cv, out);
		if (!rc)
			json_object_set_new(out, "best", best_json(r, x, cv));
		break;
	}
	case ALG_NSGA2: rc = run_nsga2(r, out); break;
	default: rc = run_hybrid(r, out); break;
	}
	json_object_set_new(out, "evaluations", json_integer(optim_eval_requested(r->ev)));
	json_object_set_new(out, "simulations", json_integer(optim_eval_computed(r->ev)));
	r->req_before += optim_eval_requested(r->ev);
	r->comp_before += optim_eval_computed(r->ev);
	optim_eval_free(r->ev);
	r->ev = NULL;
	if (rc) {
		json_decref(out);
		if (r->cancelled)
			err_set(e, 499, "optimisation cancelled");
		else
			err_set(e, 500, "optimisation stopped");
		return NULL;
	}
	return out;
}

static json_t *opt_run(json_t *canonical, struct job_ctx *c, struct err *e)
{
	struct spec *s = xmalloc(sizeof(*s));
	struct run r;
	json_t *res = NULL, *st;
	int n_speed, start = 0;

	memset(&r, 0, sizeof(r));
	if (spec_parse(canonical, s, e)) {
		free(s);
		return NULL;
	}
	r.s = s;
	r.ctx = c;
	r.t0 = clock_mono_s();
	r.last_progress = r.t0 - 1; /* report the first generation at once */
	r.planned = spec_cost(s);
	r.done = json_array();
	n_speed = s->n_speed ? s->n_speed : 1;
	st = c->resume;
	if (st && json_integer_value(json_object_get(st, "checkpoint")) == CHECKPOINT_VERSION &&
	    json_is_array(json_object_get(st, "done")) &&
	    (int)json_array_size(json_object_get(st, "done")) ==
	    json_integer_value(json_object_get(st, "speed_index")) &&
	    json_integer_value(json_object_get(st, "speed_index")) < n_speed) {
		json_t *d = json_object_get(st, "done");
		start = (int)json_array_size(d);
		for (int i = 0; i < start; i++) {
			json_t *one = json_array_get(d, i);
			json_array_append(r.done, one);
			r.req_before += json_integer_value(json_object_get(one, "evaluations"));
			r.comp_before += json_integer_value(json_object_get(one, "simulations"));
		}
		r.wall_before = json_number_value(json_object_get(st, "wall_s"));
		r.done_at_start = json_integer_value(json_object_get(st, "requested"));
	} else {
		c->resume = NULL; /* not ours, or stale: start afresh */
	}
	for (int i = start; i < n_speed; i++) {
		json_t *one;
		r.speed_index = i;
		one = solve_speed(&r, s->n_speed ? s->speeds[i] : s->base.speed_kmh, e);
		if (!one)
			goto out;
		json_array_append_new(r.done, one);
		c->resume = NULL; /* consumed by the first speed solved */
	}
	if (s->n_speed) {
		res = json_object();
		json_object_set(res, "speeds", r.done);
	} else {
		res = json_deep_copy(json_array_get(r.done, 0));
	}
	json_object_set_new(res, "algorithm", json_string(alg_names[s->alg]));
	json_object_set_new(res, "evaluations", json_integer(r.req_before));
	json_object_set_new(res, "simulations", json_integer(r.comp_before));
	json_object_set_new(res, "wall_s", json_real(r.wall_before + clock_mono_s() - r.t0));
	set_snapshot(&r, NULL);
	/* a GA may stop on stall before its plan: the last report says done */
	r.planned = r.req_before;
	report(&r, 1);
out:
	json_decref(r.snapshot);
	json_decref(r.done);
	scenario_release(&s->base);
	free(s);
	return res;
}

const struct job_kind job_kind_optimization = {
	"optimization", opt_validate, opt_cost, opt_run,
};

/* ---- CSV ---- */

/* The shortest of %.15g..%.17g that reads back exactly. */
static void fmt_exact(char *out, size_t n, double v)
{
	for (int prec = 15; prec <= 17; prec++) {
		snprintf(out, n, "%.*g", prec, v);
		if (strtod(out, NULL) == v)
			return;
	}
}

static void csv_points(char **buf, size_t *len, size_t *cap, json_t *pts,
		       json_t *speed, const char *const *vars, int nv)
{
	for (size_t i = 0; i < json_array_size(pts); i++) {
		json_t *p = json_array_get(pts, i);
		json_t *d = json_object_get(p, "design"), *m = json_object_get(p, "metrics");
		char cell[64];
		size_t need = 64 * (nv + 16);
		if (*len + need >= *cap) {
			*cap = (*cap + need) * 2;
			*buf = xrealloc(*buf, *cap);
		}
		fmt_exact(cell, sizeof(cell), speed ? json_number_value(speed) : NAN);
		*len += snprintf(*buf + *len, *cap - *len, "%s", cell);
		for (int k = 0; k < nv; k++) {
			fmt_exact(cell, sizeof(cell),
				  json_number_value(json_object_get(d, vars[k])));
			*len += snprintf(*buf + *len, *cap - *len, ",%s", cell);
		}
		for (int k = 0; metric_names[k]; k++) {
			json_t *v = m ? json_object_get(m, metric_names[k]) : NULL;
			cell[0] = 0;
			if (v)
				fmt_exact(cell, sizeof(cell), json_number_value(v));
			*len += snprintf(*buf + *len, *cap - *len, ",%s", cell);
		}
		*len += snprintf(*buf + *len, *cap - *len, "\n");
	}
}

char *optimization_result_csv(json_t *result)
{
	json_t *speeds = json_object_get(result, "speeds"), *one, *pts;
	const char *vars[OPTIM_MAX_VAR];
	const char *key;
	json_t *v;
	int nv = 0;
	size_t cap = 4096, len = 0;
	char *buf = xmalloc(cap);

	one = speeds ? json_array_get(speeds, 0) : result;
	pts = json_object_get(one, "front");
	if (!pts)
		pts = json_pack("[O]", json_object_get(one, "best"));
	else
		json_incref(pts);
	json_t *d = json_object_get(json_array_get(pts, 0), "design");
	json_object_foreach(d, key, v) {
		if (nv < OPTIM_MAX_VAR)
			vars[nv++] = key;
	}
	len += snprintf(buf + len, cap - len, "speed_kmh");
	for (int k = 0; k < nv; k++)
		len += snprintf(buf + len, cap - len, ",%s", vars[k]);
	for (int k = 0; metric_names[k]; k++) {
		if (len + 128 >= cap) {
			cap *= 2;
			buf = xrealloc(buf, cap);
		}
		len += snprintf(buf + len, cap - len, ",%s", metric_names[k]);
	}
	len += snprintf(buf + len, cap - len, "\n");
	if (!speeds) {
		csv_points(&buf, &len, &cap, pts, json_object_get(result, "speed_kmh"),
			   vars, nv);
	} else {
		for (size_t i = 0; i < json_array_size(speeds); i++) {
			json_t *si = json_array_get(speeds, i);
			json_t *p = json_object_get(si, "front");
			if (p)
				json_incref(p);
			else
				p = json_pack("[O]", json_object_get(si, "best"));
			csv_points(&buf, &len, &cap, p, json_object_get(si, "speed_kmh"),
				   vars, nv);
			json_decref(p);
		}
	}
	json_decref(pts);
	return buf;
}
