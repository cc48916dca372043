/*
 * This file contains the reliability constraints of the direct strategy
 * (optimization_rel.h): a constraint {"metric", "max", "probability"}
 * holds with that probability under the problem's "uncertainty" (the
 * relative normal scatter of design variables, any robustness
 * distribution of the speed, the mass or a parameter), estimated at each
 * candidate over "reliability.samples" draws common to every candidate
 * and verified at each result point by "reliability.verify" independent
 * runs (study/optimize.c).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "optimization_rel.h"
#include "surrogate.h"

enum { REL_MAX_SAMPLES = 100000, REL_DEFAULT_SAMPLES = 100, REL_DEFAULT_VERIFY = 200 };

int optimization_rel_constraint(json_t *o, int k, const char *f,
				struct opt_problem *s, struct err *e)
{
	json_t *v = json_object_get(o, "probability");
	char pf[96];

	if (!v)
		return 0;
	snprintf(pf, sizeof(pf), "%s.probability", f);
	if (!json_is_number(v))
		return err_field(e, ERR_BAD_INPUT, pf, "'%s' must be a number", pf);
	if (!(json_number_value(v) > 0 && json_number_value(v) < 1))
		return err_field(e, ERR_UNUSABLE, pf, "'%s' must be in (0, 1), got %g",
				 pf, json_number_value(v));
	if (json_object_get(o, "min") && json_object_get(o, "max"))
		return err_field(e, ERR_UNUSABLE, pf, "'%s': a constraint with a "
				 "probability takes one bound, \"min\" or \"max\"", pf);
	s->rel_con[s->n_rel] = k;
	s->rel_prob[s->n_rel] = json_number_value(v);
	s->n_rel++;
	return 0;
}

static int by_key(const void *a, const void *b)
{
	return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The design variable a key names ("lambda1", "params.k_L"), or -1. */
static int design_var(const struct opt_problem *s, const char *key)
{
	const char *n = key;

	if (strncmp(n, "design.", 7) == 0 || strncmp(n, "params.", 7) == 0)
		n += 7;
	for (int i = 0; i < s->n_var; i++)
		if (strcmp(s->var[i], n) == 0)
			return i;
	return -1;
}

/* Field i of the uncertainty: a design variable's {"normal_rel": r}, or
 * a field of the scenario by any distribution, its 0.1 %..99.9 % range
 * (a uniform's bounds) inside the field's. */
static int parse_scatter(const char *key, json_t *v, int i, struct opt_problem *s,
			 struct err *e)
{
	struct uq_dist *d = &s->unc[i];
	struct scenario t = s->base;
	struct err e2;
	char f[96];
	double x0, lo, hi;

	snprintf(f, sizeof(f), "uncertainty.%.60s", key);
	if (strlen(key) >= sizeof(s->unc_field[0]))
		return err_field(e, ERR_UNUSABLE, f, "'%s': name too long", f);
	snprintf(s->unc_field[i], sizeof(s->unc_field[i]), "%s", key);
	s->unc_var[i] = design_var(s, key);
	if (robustness_parse_dist(v, f, d, e))
		return -1;
	if (s->unc_var[i] >= 0) {
		if (d->kind != UQ_NORMAL_REL)
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be {\"normal_rel\": "
					 "r} (a design variable's scatter is relative)", f);
		if (!(d->b < 1))
			return err_field(e, ERR_UNUSABLE, f, "'%s': the relative deviation "
					 "must be in (0, 1), got %g", f, d->b);
		return 0;
	}
	if (s->free_vars || scenario_get(&s->base, key, &x0))
		return err_field(e, ERR_UNUSABLE, f, "'%s': a design variable, or a "
				 "field of the model's scenario (speed_kmh, "
				 "vehicle_mass_kg, params.NAME)", f);
	if ((s->n_case || s->n_speed) && strcmp(key, "speed_kmh") == 0)
		return err_field(e, ERR_UNUSABLE, f, "'%s': each %s has its own speed", f,
				 s->n_case ? "load case" : "speed of 'speeds_kmh'");
	if (uq_dist_resolve(d, x0, f, e))
		return -1;
	lo = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 0 : 0.001);
	hi = uq_dist_quantile(d, d->kind == UQ_UNIFORM ? 1 : 0.999);
	if (scenario_set(&t, key, lo, &e2) || scenario_set(&t, key, hi, &e2))
		return err_field(e, ERR_UNUSABLE, f, "'%s': its 0.1 %%..99.9 %% range "
				 "[%g, %g] leaves the field's: %.150s", f, lo, hi, e2.msg);
	return 0;
}

static int parse_uncertainty(json_t *u, struct opt_problem *s, struct err *e)
{
	const char *keys[OPTIM_MAX_VAR], *key;
	json_t *v;
	size_t nk = 0;

	if (!json_is_object(u) || json_object_size(u) < 1 ||
	    json_object_size(u) > OPTIM_MAX_VAR)
		return err_field(e, ERR_BAD_INPUT, "uncertainty", "'uncertainty' must be an "
				 "object of 1 to %d fields", OPTIM_MAX_VAR);
	json_object_foreach(u, key, v)
		keys[nk++] = key;
	/* sorted: the draws must not depend on the order written */
	qsort(keys, nk, sizeof(keys[0]), by_key);
	for (size_t q = 0; q < nk; q++)
		if (parse_scatter(keys[q], json_object_get(u, keys[q]), (int)q, s, e))
			return -1;
	s->n_unc = (int)nk;
	return 0;
}

/* An integer field of "reliability" in [lo, hi]. */
static int rel_int(json_t *r, const char *key, int def, int lo, int hi, int *out,
		   struct err *e)
{
	json_t *v = json_object_get(r, key);
	char f[64];

	snprintf(f, sizeof(f), "reliability.%s", key);
	*out = def;
	if (!v)
		return 0;
	if (!json_is_integer(v))
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be an integer", f);
	if (json_integer_value(v) < lo || json_integer_value(v) > hi)
		return err_field(e, ERR_UNUSABLE, f, "'%s' must be in [%d, %d], got %lld",
				 f, lo, hi, (long long)json_integer_value(v));
	*out = (int)json_integer_value(v);
	return 0;
}

/* "reliability": {"samples", "method", "verify"}. */
static int parse_settings(json_t *r, struct opt_problem *s, struct err *e)
{
	const char *key;
	json_t *v, *m;

	if (r && !json_is_object(r))
		return err_field(e, ERR_BAD_INPUT, "reliability", "'reliability' must be "
				 "{\"samples\", \"method\", \"verify\"}");
	json_object_foreach(r, key, v)
		if (strcmp(key, "samples") && strcmp(key, "method") && strcmp(key, "verify"))
			return err_field(e, ERR_BAD_INPUT, "reliability", "'reliability.%.40s' "
					 "is not a field (samples, method, verify)", key);
	if (rel_int(r, "samples", REL_DEFAULT_SAMPLES, 2, REL_MAX_SAMPLES,
		    &s->rel_samples, e) ||
	    rel_int(r, "verify", REL_DEFAULT_VERIFY, 10, REL_MAX_SAMPLES, &s->rel_verify, e))
		return -1;
	m = json_object_get(r, "method");
	s->rel_method = UQ_LATIN_HYPERCUBE;
	if (m && (!json_is_string(m) || (strcmp(json_string_value(m), "latin-hypercube") &&
					 strcmp(json_string_value(m), "monte-carlo"))))
		return err_field(e, ERR_BAD_INPUT, "reliability.method", "'reliability.method' "
				 "must be \"latin-hypercube\" or \"monte-carlo\"");
	if (m && strcmp(json_string_value(m), "monte-carlo") == 0)
		s->rel_method = UQ_MONTE_CARLO;
	return 0;
}

/* The raw outputs the reliability constraints add must fit. */
static int rel_limits(const struct opt_problem *s, struct err *e)
{
	int nm = 0, extra = 0;

	while (metric_names[nm])
		nm++;
	for (int i = 0; s->n_case && i < s->n_obj; i++)
		extra += s->obj_over[i] != 0;
	for (int j = 0; s->n_case && j < s->n_con; j++)
		extra += s->con_over[j] != 0;
	/* a smooth stage's penalised objective; an adaptive solve reads
	 * every objective in one case */
	extra += (s->smoothing > 0) + (s->adaptive ? s->n_obj : 0);
	if (nm + 1 + extra + 2 * s->n_rel > OPTIM_MAX_RAW)
		return err_field(e, ERR_UNUSABLE, "constraints", "'constraints': too many "
				 "constraints with a probability (at most %d with these "
				 "other outputs)", (OPTIM_MAX_RAW - nm - 1 - extra) / 2);
	return 0;
}

int optimization_rel_parse(json_t *b, struct opt_problem *s, struct err *e)
{
	json_t *u = json_object_get(b, "uncertainty"), *r = json_object_get(b, "reliability");

	if (!u && !s->n_rel) {
		if (r)
			return err_field(e, ERR_UNUSABLE, "reliability", "'reliability' applies "
					 "to constraints with a 'probability'");
		return 0;
	}
	if (!u)
		return err_field(e, ERR_UNUSABLE, "uncertainty", "a constraint with a "
				 "'probability' needs the problem's 'uncertainty'");
	if (!s->n_rel)
		return err_field(e, ERR_UNUSABLE, "uncertainty", "'uncertainty' of an "
				 "optimisation applies to constraints with a 'probability' "
				 "(a robustness study: POST /api/v1/robustness)");
	return rel_limits(s, e) || parse_uncertainty(u, s, e) ||
	       parse_settings(r, s, e) ? -1 : 0;
}

const char *optimization_rel_blame(const struct opt_problem *s, long limit)
{
	struct opt_problem *t;
	const char *f = NULL;

	if (!s->n_rel)
		return NULL;
	t = xmalloc(sizeof(*t));
	*t = *s;
	t->n_rel = 0;
	if (opt_problem_cost(t) <= limit)
		f = "reliability.samples";
	free(t);
	return f;
}

void optimization_rel_canonical(const struct opt_problem *s, json_t *c)
{
	json_t *cons = json_object_get(c, "constraints"), *u;

	if (!s->n_rel)
		return;
	for (int k = 0; k < s->n_rel; k++)
		json_object_set_new(json_array_get(cons, s->rel_con[k]), "probability",
				    json_real(s->rel_prob[k]));
	u = json_object();
	for (int i = 0; i < s->n_unc; i++) {
		const struct uq_dist *d = &s->unc[i];
		json_object_set_new(u, s->unc_field[i], d->kind == UQ_NORMAL_REL ?
				    json_pack("{sf}", "normal_rel", d->b) :
				    json_pack("{s[ff]}", uq_dist_name(d->kind), d->a, d->b));
	}
	json_object_set_new(c, "uncertainty", u);
	json_object_set_new(c, "reliability", json_pack("{sisssi}", "samples",
			    s->rel_samples, "method", uq_method_name(s->rel_method),
			    "verify", s->rel_verify));
}

static json_t *num(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

long optimization_rel_runs(const struct opt_problem *s, const struct opt_result *res)
{
	long n = res->computed * opt_runs_per_point(s), c = s->n_case > 0 ? s->n_case : 1;

	/* smooth[0] is speeds[0]'s optimum: its runs are that one's */
	for (int i = 0; i < res->n_speed + res->n_adapt + res->n_smooth; i++) {
		const struct opt_speed *sp = i < res->n_speed ? &res->speeds[i] :
			i < res->n_speed + res->n_adapt ? &res->adapt[i - res->n_speed].sp :
			i > res->n_speed + res->n_adapt ?
			&res->smooth[i - res->n_speed - res->n_adapt] : NULL;
		if (!sp)
			continue;
		for (int k = 0; sp->rel && k < 2 + sp->r.n_front; k++)
			n += (long)sp->rel[(size_t)k * sp->rel_stride + 3] * c;
	}
	return n;
}

json_t *optimization_rel_json(const struct opt_problem *s,
			      const struct algo_point *pt, const double *row)
{
	json_t *a = json_array();

	for (int k = 0; k < s->n_rel; k++) {
		int j = s->rel_con[k], cv = s->n_case ? s->con_over[j] : 0;
		char n[96];
		snprintf(n, sizeof(n), "%s%s%s", metric_names[s->con_metric[j]],
			 cv > 0 ? "@" : "", cv > 0 ? s->cases[cv - 1].name : "");
		json_t *o = json_pack("{sisssf}", "constraint", j, "metric", n,
				      "probability", s->rel_prob[k]);
		if (s->n_case && cv <= 0)
			json_object_set_new(o, "over", json_string(cv == OPT_OVER_MEAN ?
								  "mean" : "max"));
		if (!isnan(s->con_max[j]))
			json_object_set_new(o, "max", json_real(s->con_max[j]));
		else
			json_object_set_new(o, "min", json_real(s->con_min[j]));
		json_object_set_new(o, "quantile", pt->ok ? num(pt->raw[opt_rel_raw(s, k) -
								      s->n_rel]) : json_null());
		json_object_set_new(o, "p_samples", pt->ok ? num(pt->raw[opt_rel_raw(s, k)])
							     : json_null());
		json_object_set_new(o, "samples", json_integer(s->rel_samples));
		if (row && row[k * OPT_REL_STRIDE + 3] > 0) {
			const double *v = row + k * OPT_REL_STRIDE;
			json_object_set_new(o, "p", num(v[0]));
			json_object_set_new(o, "ci95", json_pack("[oo]", num(v[1]), num(v[2])));
			json_object_set_new(o, "runs", json_integer((json_int_t)v[3]));
			json_object_set_new(o, "failed", json_integer((json_int_t)v[4]));
			json_object_set_new(o, "met", json_boolean(v[0] >= s->rel_prob[k]));
		}
		json_array_append_new(a, o);
	}
	return a;
}
