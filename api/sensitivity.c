/*
 * This file contains the JSON side of the sensitivity job (`crashpulse
 * sensitivity`, job kind "sensitivity", issue 6 / SPEC 7): the study
 * parsed into a struct sens_problem (study/sensitivity.h, which runs it),
 * its canonical form and cost, and every run of the result encoded in
 * study order: a row, a CSV line (common/csv.h) and plot data.  Each factor of a design is
 * varied one at a time by -range..+range percent in steps of step percent
 * around the scenario's value, every scalar metric per step.
 *
 * Study: a scenario plus
 *   "factors": ["mu1", ...]   fields scenario_set takes (default: every
 *                             design factor of the model),
 *   "range_pct": 15, "step_pct": 5,
 *   "speeds_kmh": [35, 48, 56] (default: the scenario's speed).
 * Result: {"rows": [{"speed_kmh", "factor", "step_pct", "value",
 * "metrics"}], "table_csv", "plot": {speed: {factor: {"step_pct": [..],
 * METRIC: [..]}}}, "base": {speed: metrics}}.  A step outside a factor's
 * allowed range is reported as a row with "error" and skipped in the plot.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scenario.h"
#include "job.h"
#include "model_data.h"
#include "../common/csv.h"
#include "../study/quantity.h"
#include "../study/sensitivity.h"

static const char *const sens_keys[] = {"factors", "range_pct", "step_pct",
	"speeds_kmh", "note", NULL};

/* "factors": field names (default: every design factor of the model). */
static int parse_factors(json_t *v, struct sens_problem *s, struct err *e)
{
	const struct model *m = s->base.model;

	if (!v) {
		if (m->n_design == 0)
			return err_field(e, ERR_BAD_INPUT, "factors", "model '%s' has no design "
					 "factors: list the 'factors' (parameters) to vary",
					 m->id);
		for (int i = 0; i < m->n_design && i < SENS_MAX_FACTORS; i++)
			snprintf(s->factor[s->n_f++], 64, "%s", m->design[i].name);
		return 0;
	}
	if (!json_is_array(v) || json_array_size(v) < 1 ||
	    json_array_size(v) > SENS_MAX_FACTORS)
		return err_field(e, ERR_BAD_INPUT, "factors", "'factors' must be an array "
				 "of 1 to %d field names", SENS_MAX_FACTORS);
	for (size_t i = 0; i < json_array_size(v); i++) {
		const char *n = json_string_value(json_array_get(v, i));
		double x;
		char f[32];
		snprintf(f, sizeof(f), "factors[%zu]", i);
		if (!n || strlen(n) >= 64 || scenario_get(&s->base, n, &x))
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must name a design factor "
					 "or parameter of model '%s'", f, m->id);
		snprintf(s->factor[s->n_f++], 64, "%s", n);
	}
	return 0;
}

/* "range_pct" (15) and "step_pct" (5): each in its range alone, the step
 * at most the range (together), at most SENS_MAX_STEPS steps (a size). */
static int parse_steps(json_t *body, struct sens_problem *s, struct err *e)
{
	json_t *v;

	s->range_pct = 15;
	s->step_pct = 5;
	if ((v = json_object_get(body, "range_pct"))) {
		if (!json_is_number(v) || !(json_number_value(v) > 0) ||
		    json_number_value(v) > 90)
			return err_field(e, ERR_BAD_INPUT, "range_pct", "'range_pct' must be in (0, 90]");
		s->range_pct = json_number_value(v);
	}
	if ((v = json_object_get(body, "step_pct"))) {
		if (!json_is_number(v) || !(json_number_value(v) > 0) ||
		    json_number_value(v) > s->range_pct)
			return err_field(e, json_is_number(v) && json_number_value(v) > 0
					 ? ERR_UNUSABLE : ERR_BAD_INPUT, "step_pct",
					 "'step_pct' must be in (0, range_pct]");
		s->step_pct = json_number_value(v);
	}
	double half = floor(s->range_pct / s->step_pct + 1e-9);
	if (2 * half + 1 > SENS_MAX_STEPS)
		return err_field(e, ERR_TOO_LARGE, "step_pct", "at most %d steps per "
				 "factor", SENS_MAX_STEPS);
	s->n_steps = (int)(2 * half + 1);
	return 0;
}

/* "speeds_kmh" (default: the scenario's speed). */
static int parse_speeds(json_t *v, struct sens_problem *s, struct err *e)
{
	if (!v) {
		s->speed[s->n_speeds++] = s->base.speed_kmh;
		return 0;
	}
	if (!json_is_array(v) || json_array_size(v) < 1 ||
	    json_array_size(v) > SENS_MAX_SPEEDS)
		return err_field(e, ERR_BAD_INPUT, "speeds_kmh", "'speeds_kmh' must be an "
				 "array of 1 to %d speeds", SENS_MAX_SPEEDS);
	for (size_t i = 0; i < json_array_size(v); i++) {
		json_t *x = json_array_get(v, i);
		if (!json_is_number(x) || json_number_value(x) < 0 ||
		    json_number_value(x) > SCENARIO_MAX_SPEED_KMH)
			return err_field(e, ERR_BAD_INPUT, "speeds_kmh", "'speeds_kmh[%zu]' must "
					 "be in [0, %g]", i, SCENARIO_MAX_SPEED_KMH);
		s->speed[s->n_speeds++] = json_number_value(x);
	}
	return 0;
}

/* Parse a body (or a canonical study) into s; the caller releases
 * s->base either way. */
static int sens_parse(json_t *body, struct sens_problem *s, struct err *e)
{
	memset(s, 0, sizeof(*s));
	if (scenario_from_json(body, sens_keys, &s->base, e))
		return -1;
	if (parse_factors(json_object_get(body, "factors"), s, e) ||
	    parse_steps(body, s, e) ||
	    parse_speeds(json_object_get(body, "speeds_kmh"), s, e))
		return -1;
	return 0;
}

static json_t *sens_validate(json_t *body, struct err *e)
{
	struct sens_problem *s = xmalloc(sizeof(*s));
	json_t *out = NULL;

	if (sens_parse(body, s, e))
		goto out;
	out = scenario_canonical(&s->base);
	json_t *f = json_array(), *sp = json_array();
	for (int i = 0; i < s->n_f; i++)
		json_array_append_new(f, json_string(s->factor[i]));
	for (int i = 0; i < s->n_speeds; i++)
		json_array_append_new(sp, json_real(s->speed[i]));
	json_object_set_new(out, "factors", f);
	json_object_set_new(out, "speeds_kmh", sp);
	json_object_set_new(out, "range_pct", json_real(s->range_pct));
	json_object_set_new(out, "step_pct", json_real(s->step_pct));
out:
	scenario_release(&s->base);
	free(s);
	return out;
}

static long sens_cost(json_t *c)
{
	double r = json_number_value(json_object_get(c, "range_pct"));
	double st = json_number_value(json_object_get(c, "step_pct"));
	long steps = st > 0 ? 2 * (long)floor(r / st + 1e-9) + 1 : 1;
	return steps * (long)json_array_size(json_object_get(c, "factors")) *
	       (long)json_array_size(json_object_get(c, "speeds_kmh"));
}

/* ---- encoding the runs ---- */

struct sens_out {
	const struct sens_problem *p;
	json_t *rows, *plot, *base;
	json_t *ps, *pf, *xs;            /* plot of this speed, of this factor */
	int fi;                          /* the factor of pf, -1 none yet */
	struct strbuf sb;
	struct csv csv;
	int header;
	long invalid;                    /* runs that were not valid */
	struct model_inst mi;            /* the model, for metrics_encode */
};

/* Metrics of one run plus, for the models with data (kamal), the share
 * of the initial kinetic energy each element absorbs. */
static json_t *run_metrics(const struct sens_out *o, const struct sens_row *r)
{
	const struct model *m = o->mi.m;
	json_t *mx = metrics_encode(&o->mi, &r->mx);

	if (!model_data_hooks(m))
		return mx;
	for (int k = 0; k < m->n_elems; k++) {
		char n[96];
		snprintf(n, sizeof(n), "energy_absorbed_pct.%s", m->elems[k].name);
		if (r->absorbed_ok[k])
			json_object_set_new(mx, n, json_real(r->absorbed_pct[k]));
	}
	return mx;
}

/* The CSV header (first run) and one line: the step, then the scalar
 * metrics (numbers at the top level of mx), in mx's order.  Cells keep
 * the table's own number formats (%g, %.10g). */
static void csv_line(struct sens_out *o, const struct sens_point *pt, json_t *mx)
{
	static const char *const first[] = {"speed_kmh", "factor", "step_pct", "value"};
	const char *k;
	json_t *v;
	char cell[64];

	if (!o->header) {
		for (int i = 0; i < 4; i++)
			csv_str(&o->csv, first[i]);
		json_object_foreach(mx, k, v) {
			if (json_is_number(v))
				csv_str(&o->csv, k);
		}
		csv_end_row(&o->csv);
		o->header = 1;
	}
	snprintf(cell, sizeof(cell), "%g", pt->speed_kmh);
	csv_raw(&o->csv, cell);
	csv_str(&o->csv, o->p->factor[pt->factor_i]);
	snprintf(cell, sizeof(cell), "%g", pt->step_pct);
	csv_raw(&o->csv, cell);
	snprintf(cell, sizeof(cell), "%.10g", pt->value);
	csv_raw(&o->csv, cell);
	json_object_foreach(mx, k, v) {
		if (!json_is_number(v))
			continue;
		snprintf(cell, sizeof(cell), "%.10g", json_number_value(v));
		csv_raw(&o->csv, cell);
	}
	csv_end_row(&o->csv);
}

/* Plot data of the factor: the step and every scalar metric appended. */
static void plot_step(struct sens_out *o, const struct sens_point *pt, json_t *mx)
{
	const char *k;
	json_t *v;

	json_array_append_new(o->xs, json_real(pt->step_pct));
	json_object_foreach(mx, k, v) {
		if (!json_is_number(v))
			continue;
		json_t *arr = json_object_get(o->pf, k);
		if (!arr) {
			arr = json_array();
			json_object_set_new(o->pf, k, arr);
		}
		json_array_append(arr, v);
	}
}

static void sens_row_json(struct sens_out *o, const struct sens_row *r)
{
	const struct sens_point *pt = &r->pt;
	const char *factor = pt->factor_i >= 0 ? o->p->factor[pt->factor_i] : NULL;
	char skey[32];

	if (!factor) {
		snprintf(skey, sizeof(skey), "%g", pt->speed_kmh);
		o->ps = json_object();
		json_object_set_new(o->plot, skey, o->ps);
		json_object_set_new(o->base, skey, run_metrics(o, r));
		o->fi = -1;
		return;
	}
	if (pt->factor_i != o->fi) {
		o->pf = json_object();
		o->xs = json_array();
		json_object_set_new(o->ps, factor, o->pf);
		json_object_set_new(o->pf, "step_pct", o->xs);
		o->fi = pt->factor_i;
	}
	json_t *row = json_pack("{s:f, s:s, s:f, s:f}", "speed_kmh", pt->speed_kmh,
				"factor", factor, "step_pct", pt->step_pct,
				"value", pt->value);
	if (pt->error) {
		json_object_set_new(row, "error", json_string(pt->error));
		json_array_append_new(o->rows, row);
		return;
	}
	json_t *mx = run_metrics(o, r);
	csv_line(o, pt, mx);
	plot_step(o, pt, mx);
	json_object_set_new(row, "metrics", mx);
	json_object_set_new(row, "valid", json_boolean(r->valid));
	o->invalid += !r->valid;
	json_array_append_new(o->rows, row);
}

static json_t *sens_encode(const void *problem, void *result, struct err *e)
{
	const struct sens_problem *s = problem;
	const struct sens_result *res = result;
	struct sens_out *o = xcalloc(1, sizeof *o);
	json_t *out;

	(void)e;
	o->p = s;
	o->fi = -1;
	o->sb = (struct strbuf)STRBUF_INIT;
	o->mi.m = s->base.model;
	o->rows = json_array();
	o->plot = json_object();
	o->base = json_object();
	csv_init(&o->csv, &o->sb);
	for (long i = 0; i < res->n_rows; i++)
		sens_row_json(o, &res->rows[i]);
	out = json_object();
	json_object_set_new(out, "model", json_string(s->base.model->id));
	json_object_set_new(out, "base", o->base);
	json_object_set_new(out, "rows", o->rows);
	json_object_set_new(out, "table_csv", json_string(o->sb.buf));
	json_object_set_new(out, "plot", o->plot);
	json_object_set_new(out, "runs", json_integer(res->runs));
	json_object_set_new(out, "invalid_runs", json_integer(o->invalid));
	strbuf_release(&o->sb);
	free(o);
	return out;
}

static void *sens_decode(json_t *canonical, struct err *e)
{
	struct sens_problem *s = xmalloc(sizeof(*s));

	if (sens_parse(canonical, s, e) == 0)
		return s;
	scenario_release(&s->base);
	free(s);
	return NULL;
}

static void sens_free(void *problem, void *result)
{
	struct sens_problem *s = problem;

	sens_result_free(result);
	if (s) {
		scenario_release(&s->base);
		free(s);
	}
}

const struct job_kind job_kind_sensitivity = {
	.kind = "sensitivity",
	.validate = sens_validate,
	.cost = sens_cost,
	.decode = sens_decode,
	.run = sens_study_run,
	.encode = sens_encode,
	.free = sens_free,
};
