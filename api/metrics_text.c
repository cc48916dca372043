/*
 * This file contains a run's metrics as the lines of a sweep carry them:
 * the "metrics" list a sweep or an optimisation may limit them to (issue
 * 24), and the streaming writer that puts them straight into text
 * (metrics_write) -- the bytes json_dump_exact gives for the tree
 * metrics_encode_list builds, without the tree: keys in strcmp order,
 * numbers in the one format (json_put_real).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scenario.h"

int metric_list_from_json(json_t *v, const char *field, struct metric_list *l,
			  struct err *e)
{
	size_t i;
	json_t *x;

	memset(l, 0, sizeof(*l));
	if (!v)
		return 0;
	if (!json_is_array(v) || json_array_size(v) == 0)
		return err_field(e, ERR_BAD_INPUT, field, "'%s' must be a non-empty list of "
				 "metric names (GET /api/v1/models lists them)", field);
	json_array_foreach(v, i, x) {
		char f[96];
		const char *name = json_string_value(x);
		const struct metric_def *d = name ? metric_find(name) : NULL;
		snprintf(f, sizeof(f), "%s[%zu]", field, i);
		if (!d)
			return err_field(e, ERR_BAD_INPUT, f, "'%s' must be a metric name of the "
					 "metric table (e.g. hic15, max_deformation_m), got %.60s%s%s",
					 f, name ? "'" : "a non-string", name ? name : "",
					 name ? "'" : "");
		if (metric_list_add(l, (int)(d - metric_table)))
			return err_field(e, ERR_BAD_INPUT, f, "'%s': metric '%s' is listed twice",
					 f, name);
	}
	return 0;
}

json_t *metric_list_canonical(const struct metric_list *l)
{
	json_t *a = json_array();

	for (int k = 0; k < l->n; k++)
		json_array_append_new(a, json_string(metric_table[l->idx[k]].name));
	return a;
}

json_t *metrics_encode_list(const struct model_inst *mi, const struct metrics *mx,
			    const struct metric_list *l)
{
	if (l->n == 0)
		return metrics_encode(mi, mx);
	json_t *o = json_object();
	for (int k = 0; k < l->n; k++) {
		const struct metric_def *d = &metric_table[l->idx[k]];
		json_object_set_new(o, d->name, json_real(metric_value(mx, d)));
	}
	return o;
}

/* ---- the streaming writer ---- */

/* The keys of metrics_encode's object: the metric table's names and the
 * two objects after them (index -1 energy_j, -2 stops_reached). */
enum { KEY_ENERGY = -1, KEY_STOPS = -2, MAX_KEYS = METRIC_LIST_MAX + 2 };

static const char *key_name(int k)
{
	return k == KEY_ENERGY ? "energy_j" : k == KEY_STOPS ? "stops_reached"
		: metric_table[k].name;
}

/* The keys a line writes (l's metrics, or every key for the empty
 * list) in strcmp order into ord, by insertion (a few dozen keys: less
 * than a percent of a line, and no state shared between threads).
 * Returns how many. */
static int key_order(const struct metric_list *l, int *ord)
{
	int n = 0, cand[MAX_KEYS], nc = 0;

	if (l->n) {
		for (int k = 0; k < l->n; k++)
			cand[nc++] = l->idx[k];
	} else {
		for (int i = 0; metric_table[i].name && nc < METRIC_LIST_MAX; i++)
			cand[nc++] = i;
		cand[nc++] = KEY_ENERGY;
		cand[nc++] = KEY_STOPS;
	}
	for (int c = 0; c < nc; c++) {
		const char *name = key_name(cand[c]);
		int k = n;
		while (k > 0 && strcmp(key_name(ord[k - 1]), name) > 0) {
			ord[k] = ord[k - 1];
			k--;
		}
		ord[k] = cand[c];
		n++;
	}
	return n;
}

static void put_key(struct strbuf *b, const char *key)
{
	json_put_string(b, key);
	strbuf_addch(b, ':');
}

static void write_energy(struct strbuf *b, const struct model_inst *mi,
			 const struct metrics *mx)
{
	const struct model *m = mi->m;
	const char *names[MODEL_MAX_ELEMS];
	int ord[MODEL_MAX_ELEMS], ne = m->n_elems;
	double e0 = mx->energy_initial_j;

	for (int k = 0; k < ne; k++)
		names[k] = m->elems[k].name;
	ne = json_key_order(names, ne, ord);
	strbuf_addstr(b, "{\"balance_error\":");
	json_put_real(b, mx->energy_balance_error);
	strbuf_addstr(b, ",\"elements\":{");
	for (int j = 0; j < ne; j++) {
		int k = ord[j];
		if (j)
			strbuf_addch(b, ',');
		put_key(b, names[k]);
		strbuf_addstr(b, "{\"dissipated\":");
		json_put_real(b, mx->elem[k].dissipated_j);
		strbuf_addstr(b, ",\"dissipated_pct\":");
		json_put_real(b, e0 > 0 ? 100 * mx->elem[k].dissipated_j / e0 : 0);
		strbuf_addstr(b, ",\"stored\":");
		json_put_real(b, mx->elem[k].stored_j);
		strbuf_addch(b, '}');
	}
	strbuf_addstr(b, "},\"initial\":");
	json_put_real(b, mx->energy_initial_j);
	strbuf_addstr(b, ",\"kinetic_end\":");
	json_put_real(b, mx->energy_kinetic_end_j);
	strbuf_addch(b, '}');
}

static void write_stops(struct strbuf *b, const struct model_inst *mi,
			const struct metrics *mx)
{
	const struct model *m = mi->m;
	int ord[MODEL_MAX_FLAGS], nf = m->n_flags < MODEL_MAX_FLAGS ? m->n_flags
		: MODEL_MAX_FLAGS;

	nf = json_key_order(m->flag_names, nf, ord);
	strbuf_addch(b, '{');
	for (int j = 0; j < nf; j++) {
		if (j)
			strbuf_addch(b, ',');
		put_key(b, m->flag_names[ord[j]]);
		strbuf_addstr(b, mx->stops_reached & (1u << ord[j]) ? "true" : "false");
	}
	strbuf_addch(b, '}');
}

void metrics_write(struct strbuf *b, const struct model_inst *mi,
		   const struct metrics *mx, const struct metric_list *l)
{
	int ord[MAX_KEYS], n = key_order(l, ord);

	strbuf_addch(b, '{');
	for (int j = 0; j < n; j++) {
		int k = ord[j];
		if (j)
			strbuf_addch(b, ',');
		put_key(b, key_name(k));
		if (k == KEY_ENERGY)
			write_energy(b, mi, mx);
		else if (k == KEY_STOPS)
			write_stops(b, mi, mx);
		else
			json_put_real(b, metric_value(mx, &metric_table[k]));
	}
	strbuf_addch(b, '}');
}
