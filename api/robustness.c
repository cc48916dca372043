/*
 * This file contains the JSON side of the robustness job (`crashpulse
 * robustness`, POST /api/v1/robustness, job kind "robustness", SPEC 14):
 * the problem parsed into a struct rob_problem (study/robustness.h, which
 * runs it), its canonical form and cost, and the result encoded.
 *
 * Problem: a scenario plus
 *   "uncertainty": {FIELD: {"normal": [mean, sd]} | {"uniform": [lo, hi]}
 *                  | {"lognormal": [mean, sd]} | {"normal_rel": r}, ...}
 *       FIELD a field scenario_set takes (speed_kmh, vehicle_mass_kg,
 *       params.NAME, a design factor); at most 16; a relative normal is
 *       around the scenario's own value;
 *   "samples": N (default 1000; 512 with sobol: N (d + 2) runs),
 *   "method": "monte-carlo" (default) | "latin-hypercube" | "sobol",
 *   "seed": 1, "limits": [{"metric": "hic15", "max": 350}, ...].
 * A scattered vehicle_mass_kg scales the parameters the model derives
 * from the mass (those the canonical scenario lists at their derived
 * value), as a change of the scenario's own mass would.
 * Inputs are kept sorted by field name, so the canonical problem fixes
 * which coordinate of the sample each takes.
 *   "surface": "kriging" | "rbf" | "quadratic" | "linear" | "auto",
 *   "surface_points": P (default max(2 p, 10 d)): sample a surface fitted
 *       to P runs of the model instead of the model (the runs: a maximin
 *       Latin hypercube over each input's 0.1 %..99.9 % quantiles).
 * Result: {"metrics": {m: {"mean", "std", "quantiles": {"p05", "p50",
 * "p95"}}}, "probabilities": [{"metric", "max", "p", "ci95"}], "sobol":
 * {m: {field: {"first", "total", "first_ci95", "total_ci95"}}} (sobol),
 * "evaluations", "failed", "invalid_runs", "wall_s"}; on a surface also
 * "surface", "surface_points", "surface_fit": {m: {"surface", "r2_pred"}},
 * "samples_on_surface", and "warnings" where it is not to be believed;
 * with "sample_metrics" [NAME, ...] (at most 8, at most 20000 samples)
 * "sample_values": {"rows", "inputs": {field: [...]}, "metrics": {m:
 * [...]}}, each sample's inputs and those metrics (the statistics' rows:
 * A and B of a Saltelli design; on a surface its predictions there, and
 * "on_surface": true).
 *   "evaluator": every run by an external solver (as a surrogate study's,
 *       api/surrogate.c; the inputs in its design file); without "model"
 *       the inputs are the solver's own names (no normal_rel) and the
 *       canonical problem and the result carry no model.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scenario.h"
#include "surrogate.h"
#include "job.h"
#include "../study/robustness.h"

static const char *const rob_keys[] = {"uncertainty", "samples", "method",
	"seed", "limits", "surface", "surface_points", "sample_metrics", "note", "evaluator", NULL};

static int cmp_input(const void *a, const void *b)
{
	return strcmp(((const struct rob_input *)a)->field,
		      ((const struct rob_input *)b)->field);
}

/* An input of a study without a model (an external solver's): any name
 * the solver reads, a distribution that needs no scenario value. */
static int free_input(const char *key, json_t *v, const char *f, struct rob_input *in,
		      struct err *e)
{
	int ok = isalpha((unsigned char)key[0]) || key[0] == '_';

	for (const char *c = key; *c; c++)
		ok &= isalnum((unsigned char)*c) || *c == '_';
	if (!ok || strlen(key) >= sizeof(in->field))
		return err_field(e, ERR_BAD_INPUT, f, "'%s': an input of a study without "
				 "a model is a name of 1-%zu letters, digits and '_', not "
				 "starting with a digit", f, sizeof(in->field) - 1);
	snprintf(in->field, sizeof(in->field), "%s", key);
	if (robustness_parse_dist(v, f, &in->d, e))
		return -1;
	if (in->d.kind == UQ_NORMAL_REL)
		return err_field(e, ERR_UNUSABLE, f, "'%s': a relative normal is around "
				 "the scenario's value, which a study without a model has "
				 "not (give {\"normal\": [mean, sd]})", f);
	return 0;
}

static int parse_uncertainty(json_t *u, struct rob_problem *p, struct err *e)
{
	const char *key;
	json_t *v;

	if (!json_is_object(u) || json_object_size(u) < 1 ||
	    json_object_size(u) > ROB_MAX_INPUTS)
		return err_field(e, ERR_BAD_INPUT, "uncertainty", "'uncertainty' "
				 "must be an object of 1 to %d fields, each with its "
				 "distribution", ROB_MAX_INPUTS);
	json_object_foreach(u, key, v) {
		struct rob_input *in = &p->in[p->n_in];
		char f[96];
		double x0;
		snprintf(f, sizeof(f), "uncertainty.%.60s", key);
		if (p->free_inputs) {
			if (free_input(key, v, f, in, e))
				return -1;
			p->n_in++;
			continue;
		}
		if (strlen(key) >= sizeof(in->field) || scenario_get(&p->base, key, &x0))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must name speed_kmh, "
					 "vehicle_mass_kg, a parameter or a design "
					 "factor of model '%s'", f, p->base.model->id);
		snprintf(in->field, sizeof(in->field), "%s", key);
		if (robustness_parse_dist(v, f, &in->d, e) || uq_dist_resolve(&in->d, x0, f, e))
			return -1;
		if (in->d.kind == UQ_UNIFORM) {
			struct scenario sc = p->base;
			struct err e2;
			if (scenario_set(&sc, key, in->d.a, &e2) ||
			    scenario_set(&sc, key, in->d.b, &e2))
				return err_field(e, ERR_UNUSABLE, f, "'%s': the bounds "
						 "must lie in the field's range: %.150s",
						 f, e2.msg);
		}
		p->n_in++;
	}
	qsort(p->in, p->n_in, sizeof(p->in[0]), cmp_input);
	return 0;
}

static int parse_limits(json_t *l, struct rob_problem *p, struct err *e)
{
	if (!l)
		return 0;
	if (!json_is_array(l) || json_array_size(l) > ROB_MAX_LIMITS)
		return err_field(e, ERR_BAD_INPUT, "limits", "'limits' must be an "
				 "array of at most %d {\"metric\", \"max\"}", ROB_MAX_LIMITS);
	for (size_t i = 0; i < json_array_size(l); i++) {
		json_t *o = json_array_get(l, i), *m = json_object_get(o, "metric");
		json_t *mx = json_object_get(o, "max");
		char f[48];
		int k = -1;
		snprintf(f, sizeof(f), "limits[%zu]", i);
		if (!json_is_object(o) || json_object_size(o) != 2 || !json_is_string(m) ||
		    !json_is_number(mx))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be {\"metric\": "
					 "NAME, \"max\": NUMBER}", f);
		for (int j = 0; metric_names[j]; j++)
			if (!strcmp(metric_names[j], json_string_value(m)))
				k = j;
		snprintf(f, sizeof(f), "limits[%zu].metric", i);
		if (k < 0)
			return err_field(e, ERR_UNUSABLE, f, "'%s': '%.60s' is not a "
					 "metric", f, json_string_value(m));
		p->lim[p->n_lim].metric = k;
		p->lim[p->n_lim].max = json_number_value(mx);
		p->n_lim++;
	}
	return 0;
}

/* "sample_metrics": [NAME, ...], at most ROB_MAX_KEEP, no repeats: the
 * metrics whose value at each sample the result lists (with the inputs'
 * values; on a surface its predictions), at most ROB_MAX_KEPT_ROWS of
 * them (the statistics' rows). */
static int parse_keep(json_t *l, struct rob_problem *p, struct err *e)
{
	long rows = p->method == UQ_SOBOL ? 2L * p->samples : p->samples;

	if (!l)
		return 0;
	if (!json_is_array(l) || !json_array_size(l) || json_array_size(l) > ROB_MAX_KEEP)
		return err_field(e, ERR_BAD_INPUT, "sample_metrics", "'sample_metrics' "
				 "must be an array of 1 to %d metric names", ROB_MAX_KEEP);
	if (rows > ROB_MAX_KEPT_ROWS)
		return err_field(e, ERR_UNUSABLE, "sample_metrics", "'sample_metrics' "
				 "lists at most %d samples; this problem has %ld (reduce "
				 "'samples')", ROB_MAX_KEPT_ROWS, rows);
	for (size_t i = 0; i < json_array_size(l); i++) {
		const char *name = json_string_value(json_array_get(l, i));
		char f[48];
		int k = -1;
		snprintf(f, sizeof(f), "sample_metrics[%zu]", i);
		for (int j = 0; name && metric_names[j]; j++)
			if (!strcmp(metric_names[j], name))
				k = j;
		if (k < 0)
			return err_field(e, ERR_UNUSABLE, f, "'%s' must name a metric", f);
		for (int j = 0; j < p->n_keep; j++)
			if (p->keep[j] == k)
				return err_field(e, ERR_UNUSABLE, f, "'%s': '%s' is listed "
						 "twice", f, name);
		p->keep[p->n_keep++] = k;
	}
	return 0;
}

/* A canonical scenario lists every parameter, as the user had set them
 * all; a parameter that equals the value the model derives from the
 * vehicle mass is taken as that default again, so a scattered
 * vehicle_mass_kg scales it as it would scale the user's own scenario. */
static void unset_mass_defaults(struct scenario *sc)
{
	struct scenario s0 = *sc;
	struct model_inst *mi = xmalloc(sizeof(*mi));

	memset(s0.params_set, 0, sizeof(s0.params_set));
	scenario_prepare(&s0, mi);
	for (int i = 0; i < sc->model->n_params; i++)
		if (sc->params_set[i] &&
		    fabs(sc->params[i] - mi->p[i]) <= 1e-12 * fabs(mi->p[i]))
			sc->params_set[i] = 0;
	free(mi);
}

/* "surface" (a surface kind: sample it instead of the model) and
 * "surface_points" (its design; default max(2 p, 10 d), p the quadratic's
 * terms). */
static int parse_surface(json_t *body, struct rob_problem *p, struct err *e)
{
	json_t *v = json_object_get(body, "surface"), *n = json_object_get(body, "surface_points");
	int d = p->n_in, pq = 1 + 2 * d + d * (d - 1) / 2, k, need;

	if (!v) {
		if (n)
			return err_field(e, ERR_UNUSABLE, "surface_points", "'surface_points' "
					 "applies only with 'surface'");
		return 0;
	}
	if (!json_is_string(v) || (k = surf_kind_find(json_string_value(v))) < 0)
		return err_field(e, ERR_BAD_INPUT, "surface", "'surface' must be one of "
				 "\"linear\", \"quadratic\", \"kriging\", \"rbf\", \"auto\"");
	p->on_surface = 1;
	p->surface = k;
	p->surface_points = 2 * pq > 10 * d ? 2 * pq : 10 * d;
	need = k == SURF_LINEAR ? d + 1 : k == SURF_QUADRATIC ? pq : d + 2;
	if (n) {
		if (!json_is_integer(n))
			return err_field(e, ERR_BAD_INPUT, "surface_points", "'surface_points' "
					 "must be an integer");
		if (json_integer_value(n) < need || json_integer_value(n) > DOE_MAX_POINTS)
			return err_field(e, ERR_UNUSABLE, "surface_points", "'surface_points' "
					 "must be in [%d, %d] for a %s surface over %d inputs, "
					 "got %lld", need, DOE_MAX_POINTS, surf_kind_name(k), d,
					 (long long)json_integer_value(n));
		p->surface_points = (int)json_integer_value(n);
	}
	return 0;
}

/* Parse a body (or a canonical problem) into p; the caller releases
 * p->base either way. */
static int rob_parse(json_t *body, struct rob_problem *p, struct err *e)
{
	json_t *v, *b = body;
	int k, rc, free_in = !json_object_get(body, "model") &&
			     json_object_get(body, "evaluator");

	memset(p, 0, sizeof(*p));
	/* an external solver's study needs no model: a stand-in parses the
	 * scenario part, the inputs are free names */
	if (free_in) {
		b = json_copy(body);
		json_object_set_new(b, "model", json_string(SURR_STANDIN_MODEL));
	}
	rc = scenario_from_json(b, rob_keys, &p->base, e);
	if (free_in)
		json_decref(b);
	if (rc)
		return -1;
	p->free_inputs = free_in;
	p->has_ext = json_object_get(body, "evaluator") != NULL;
	if (evaluator_parse(json_object_get(body, "evaluator"), &p->ext, e))
		return -1;
	p->method = UQ_MONTE_CARLO;
	if ((v = json_object_get(body, "method"))) {
		if (!json_is_string(v))
			return err_field(e, ERR_BAD_INPUT, "method", "'method' must be "
					 "a string");
		if ((k = uq_method_find(json_string_value(v))) < 0)
			return err_field(e, ERR_UNUSABLE, "method", "'method' must be "
					 "one of \"monte-carlo\", \"latin-hypercube\", "
					 "\"sobol\"");
		p->method = k;
	}
	p->seed = 1;
	if ((v = json_object_get(body, "seed"))) {
		if (!json_is_integer(v) || json_integer_value(v) < 0 ||
		    json_integer_value(v) > 0x7fffffff)
			return err_field(e, ERR_BAD_INPUT, "seed", "'seed' must be an "
					 "integer in [0, 2147483647]");
		p->seed = (uint64_t)json_integer_value(v);
	}
	if (!free_in && json_is_object(json_object_get(body, "uncertainty")) &&
	    json_object_get(json_object_get(body, "uncertainty"), "vehicle_mass_kg"))
		unset_mass_defaults(&p->base);
	if (parse_uncertainty(json_object_get(body, "uncertainty"), p, e) ||
	    parse_limits(json_object_get(body, "limits"), p, e))
		return -1;
	p->samples = p->method == UQ_SOBOL ? 512 : 1000;
	if ((v = json_object_get(body, "samples"))) {
		if (!json_is_integer(v))
			return err_field(e, ERR_BAD_INPUT, "samples", "'samples' must "
					 "be an integer");
		if (json_integer_value(v) < 2 || json_integer_value(v) > ROB_MAX_RUNS)
			return err_field(e, ERR_UNUSABLE, "samples", "'samples' must "
					 "be in [2, %d], got %lld", ROB_MAX_RUNS,
					 (long long)json_integer_value(v));
		p->samples = (int)json_integer_value(v);
	}
	if (parse_surface(body, p, e) ||
	    parse_keep(json_object_get(body, "sample_metrics"), p, e))
		return -1;
	if (p->on_surface ? (long)p->samples * (p->method == UQ_SOBOL ? p->n_in + 2 : 1) >
			    ROB_MAX_RUNS : rob_planned(p) > ROB_MAX_RUNS)
		return err_field(e, ERR_TOO_LARGE, "samples", "'samples' %d with %d "
				 "inputs makes %ld sobol runs, more than %d",
				 p->samples, p->n_in, rob_planned(p), ROB_MAX_RUNS);
	return 0;
}

static json_t *dist_json(const struct rob_input *in)
{
	const struct uq_dist *d = &in->d;

	if (d->kind == UQ_NORMAL_REL)
		return json_pack("{sf}", "normal_rel", d->b);
	return json_pack("{s[ff]}", uq_dist_name(d->kind), d->a, d->b);
}

static json_t *rob_validate(json_t *body, struct err *e)
{
	struct rob_problem *p = xmalloc(sizeof(*p));
	json_t *out = NULL, *u, *l;

	if (rob_parse(body, p, e))
		goto out;
	out = scenario_canonical(&p->base);
	if (p->free_inputs)
		drop_standin(&p->base, out);
	if (p->has_ext)
		json_object_set_new(out, "evaluator", evaluator_canonical(&p->ext));
	u = json_object();
	for (int i = 0; i < p->n_in; i++)
		json_object_set_new(u, p->in[i].field, dist_json(&p->in[i]));
	json_object_set_new(out, "uncertainty", u);
	json_object_set_new(out, "samples", json_integer(p->samples));
	json_object_set_new(out, "method", json_string(uq_method_name(p->method)));
	json_object_set_new(out, "seed", json_integer((json_int_t)p->seed));
	if (p->on_surface) {
		json_object_set_new(out, "surface", json_string(surf_kind_name(p->surface)));
		json_object_set_new(out, "surface_points", json_integer(p->surface_points));
	}
	if (p->n_keep) {
		l = json_array();
		for (int i = 0; i < p->n_keep; i++)
			json_array_append_new(l, json_string(metric_names[p->keep[i]]));
		json_object_set_new(out, "sample_metrics", l);
	}
	if (p->n_lim) {
		l = json_array();
		for (int i = 0; i < p->n_lim; i++)
			json_array_append_new(l, json_pack("{sssf}", "metric",
				metric_names[p->lim[i].metric], "max", p->lim[i].max));
		json_object_set_new(out, "limits", l);
	}
out:
	scenario_release(&p->base);
	free(p);
	return out;
}

static long rob_cost(json_t *c)
{
	long n = (long)json_integer_value(json_object_get(c, "samples"));
	const char *m = json_string_value(json_object_get(c, "method"));

	if (json_object_get(c, "surface_points"))
		return (long)json_integer_value(json_object_get(c, "surface_points"));
	if (m && !strcmp(m, "sobol"))
		n *= (long)json_object_size(json_object_get(c, "uncertainty")) + 2;
	return n;
}

/* A number, or null where it is not finite. */
static json_t *num(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

static json_t *pair(const double *v)
{
	return json_pack("[oo]", num(v[0]), num(v[1]));
}

/* "sample_values": {"rows", "inputs": {field: [...]}, "metrics": {m: [...]}},
 * the statistics' rows (A and B of a Saltelli design), null where a run
 * failed; on a surface the samples it was asked at and its predictions
 * (with "on_surface": true). */
static json_t *samples_json(const struct rob_problem *p, const struct rob_result *r)
{
	int surf = p->on_surface;
	int rows = p->method == UQ_SOBOL ? 2 * p->samples : surf ? r->n_samples : r->n_rows;
	const double *x = surf ? r->surf_x : r->x, *raw = surf ? r->surf_y : r->raw;
	json_t *in = json_object(), *ms = json_object(), *o;

	for (int i = 0; i < p->n_in; i++) {
		json_t *a = json_array();
		for (int k = 0; k < rows; k++)
			json_array_append_new(a, num(x[(size_t)k * p->n_in + i]));
		json_object_set_new(in, p->in[i].field, a);
	}
	for (int j = 0; j < p->n_keep; j++) {
		json_t *a = json_array();
		for (int k = 0; k < rows; k++)
			json_array_append_new(a, num(raw[(size_t)k * r->n_metrics + p->keep[j]]));
		json_object_set_new(ms, metric_names[p->keep[j]], a);
	}
	o = json_pack("{sisoso}", "rows", rows, "inputs", in, "metrics", ms);
	if (surf)
		json_object_set_new(o, "on_surface", json_true());
	return o;
}

static json_t *rob_encode(const void *problem, void *result, struct err *e)
{
	const struct rob_problem *p = problem;
	const struct rob_result *r = result;
	json_t *out = json_object(), *ms = json_object(), *pr = json_array();

	(void)e;
	for (int m = 0; m < r->n_metrics; m++) {
		const struct uq_stats *s = &r->stats[m];
		json_object_set_new(ms, metric_names[m], json_pack("{sososo}",
			"mean", num(s->mean), "std", num(s->std), "quantiles",
			json_pack("{sososo}", "p05", num(s->p05), "p50", num(s->p50),
				  "p95", num(s->p95))));
	}
	if (!p->free_inputs)
		json_object_set_new(out, "model", json_string(p->base.model->id));
	json_object_set_new(out, "method", json_string(uq_method_name(p->method)));
	json_object_set_new(out, "samples", json_integer(p->samples));
	json_object_set_new(out, "metrics", ms);
	for (int l = 0; l < p->n_lim; l++)
		json_array_append_new(pr, json_pack("{sssosososi}", "metric",
			metric_names[p->lim[l].metric], "max", num(p->lim[l].max),
			"p", num(r->prob[l].p), "ci95", pair(r->prob[l].ci),
			"runs", r->prob[l].n));
	json_object_set_new(out, "probabilities", pr);
	if (r->has_sobol) {
		json_t *so = json_object();
		for (int m = 0; m < r->n_metrics; m++) {
			json_t *vm = json_object();
			for (int i = 0; i < p->n_in; i++) {
				const struct uq_sobol *s = &r->sobol[(size_t)m * p->n_in + i];
				json_object_set_new(vm, p->in[i].field, json_pack("{sosososo}",
					"first", num(s->first), "total", num(s->total),
					"first_ci95", pair(s->first_ci),
					"total_ci95", pair(s->total_ci)));
			}
			json_object_set_new(so, metric_names[m], vm);
		}
		json_object_set_new(out, "sobol", so);
		json_object_set_new(out, "sobol_rows", json_integer(r->sobol_rows));
	}
	if (p->on_surface) {
		json_t *sf = json_object();
		for (int m = 0; m < r->n_metrics; m++)
			json_object_set_new(sf, metric_names[m], json_pack("{soso}",
				"surface", r->fit_kind[m] >= 0 ?
				json_string(surf_kind_name(r->fit_kind[m])) : json_null(),
				"r2_pred", num(r->fit_r2_pred[m])));
		json_object_set_new(out, "surface", json_string(surf_kind_name(p->surface)));
		json_object_set_new(out, "surface_points", json_integer(p->surface_points));
		json_object_set_new(out, "surface_fit", sf);
		json_object_set_new(out, "samples_on_surface", json_integer(r->n_samples));
	}
	if (r->n_warn) {
		json_t *w = json_array();
		for (int k = 0; k < r->n_warn; k++)
			json_array_append_new(w, json_string(r->warn[k]));
		json_object_set_new(out, "warnings", w);
	}
	if (p->n_keep && (p->on_surface ? r->surf_x != NULL : r->x != NULL))
		json_object_set_new(out, "sample_values", samples_json(p, r));
	json_object_set_new(out, "evaluations", json_integer(r->evaluations));
	json_object_set_new(out, "failed", json_integer(r->n_failed));
	if (r->first_failure)
		json_object_set_new(out, "first_failure", json_string(r->first_failure));
	json_object_set_new(out, "invalid_runs", json_integer(r->n_invalid));
	json_object_set_new(out, "wall_s", json_real(r->wall_s));
	return out;
}

static void *rob_decode(json_t *canonical, struct err *e)
{
	struct rob_problem *p = xmalloc(sizeof(*p));

	if (rob_parse(canonical, p, e) == 0)
		return p;
	scenario_release(&p->base);
	free(p);
	return NULL;
}

static void rob_free(void *problem, void *result)
{
	struct rob_problem *p = problem;

	rob_result_free(result);
	if (p) {
		scenario_release(&p->base);
		free(p);
	}
}

const struct job_kind job_kind_robustness = {
	.kind = "robustness",
	.validate = rob_validate,
	.cost = rob_cost,
	.decode = rob_decode,
	.run = rob_study_run,
	.encode = rob_encode,
	.free = rob_free,
};
