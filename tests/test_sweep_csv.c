/*
 * A sweep's CSV export through the streaming row (issue 24:
 * api/sweep_csv.c's sweep_csv_row_line, no jansson tree per line): byte for
 * byte the tree's row (sweep_csv_row_tree over the line parsed, the path every
 * row of GET /api/v1/jobs/ID/result.csv took before), under the columns
 * the daemon takes (those of the first run's line and the error
 * columns).  Over a sweep of every model of the registry (speed, vehicle
 * mass, a design factor, a parameter; the same with a "metrics" list),
 * over load cases, for a failed run's line, and for lines the scanner
 * must read as jansson does or leave to the tree (escapes, non-ASCII
 * text, arrays, nulls, integers and reals, duplicate keys, malformed).
 */
#include <math.h>
#include <string.h>
#include "test.h"
#include "../api/sweep.h"
#include "../api/sweep_csv.h"

static int n_same, n_rows;

/* One line under cols: the two rows the same bytes. */
static void compare_line(json_t *cols, const char *line, const char *what)
{
	struct strbuf a = STRBUF_INIT, b = STRBUF_INIT;
	json_t *v = json_loadb(line, strlen(line), 0, NULL);

	sweep_csv_row_line(&a, cols, line, strlen(line));
	sweep_csv_row_tree(&b, cols, v);
	json_decref(v);
	n_rows++;
	if (a.len == b.len && !memcmp(a.buf, b.buf, a.len))
		n_same++;
	else
		CHECK(0, "%s: %s\n  streamed %s\n  tree     %s", what, line,
		      a.buf ? a.buf : "", b.buf ? b.buf : "");
	strbuf_release(&a);
	strbuf_release(&b);
}

/* Every point of spec (and a failed line): the rows the same. */
static void compare_sweep(json_t *spec, const char *what)
{
	struct sweep sw;
	struct solver *s = solver_new();
	struct sim r;
	struct err e;
	json_t *cols = json_array(), *seen = json_object();
	char **lines;

	err_clear(&e);
	if (sweep_from_json(spec, 1000, &sw, &e)) {
		CHECK(0, "%s: spec parses: %s", what, e.msg);
		solver_free(s);
		return;
	}
	sim_init(&r);
	r.metrics_skip = sw.metrics_skip;
	lines = xcalloc((size_t)sw.total + 1, sizeof *lines);
	for (long i = 0; i < sw.total; i++) {
		struct scenario sc;
		sweep_point(&sw, i, &sc);
		err_clear(&e);
		int ok = sim_run(&sc, s, &r, &e) == 0;
		lines[i] = sweep_line_text(&sw, i, &sc, ok ? &r : NULL, &e);
		json_t *v = json_loads(lines[i], 0, NULL);
		if (!json_array_size(cols) && json_object_get(v, "metrics"))
			sweep_csv_columns_add(v, cols, seen);
		json_decref(v);
	}
	err_field(&e, ERR_BAD_INPUT, "params.k_L", "a \"quoted\", \\ tab\t and \x01 in it");
	struct scenario sc;
	sweep_point(&sw, 0, &sc);
	lines[sw.total] = sweep_line_text(&sw, 7, &sc, NULL, &e);
	const char *errcols[] = {"index", "error", "field"};
	for (int k = 0; k < 3; k++)
		if (!json_object_get(seen, errcols[k]))
			json_array_append_new(cols, json_string(errcols[k]));
	int before = n_same;
	for (long i = 0; i <= sw.total; i++) {
		compare_line(cols, lines[i], what);
		free(lines[i]);
	}
	CHECK(n_same - before == sw.total + 1 && json_array_size(cols) > 10,
	      "%s: %d of %ld rows the same bytes (%zu columns)", what, n_same - before,
	      sw.total + 1, json_array_size(cols));
	free(lines);
	json_decref(cols);
	json_decref(seen);
	sim_release(&r);
	solver_free(s);
	sweep_release(&sw);
}

static void every_model(void)
{
	for (int i = 0; model_table[i]; i++) {
		const struct model *m = model_table[i];
		json_t *spec = json_pack("{s:s, s:f, s:{s:[f, f], s:[f]}}", "model", m->id,
					 "speed_kmh", 50.0, "grid", "speed_kmh", 40.0, 56.5,
					 "vehicle_mass_kg", 1300.0);
		json_t *g = json_object_get(spec, "grid");
		if (m->n_design) {
			const struct model_param *d = &m->design[0];
			json_object_set_new(g, d->name, json_pack("[f, f]", d->def,
				d->min + 0.25 * (d->max - d->min)));
		}
		const struct model_param *p = &m->params[m->n_params - 1];
		json_object_set_new(g, p->name, json_pack("[f]", p->def));
		compare_sweep(spec, m->id);
		json_object_set_new(spec, "metrics", json_pack("[s, s, s]", "rebound_velocity_kmh",
							       "hic15_t1_s", "asi"));
		char what[80];
		snprintf(what, sizeof what, "%s with metrics", m->id);
		compare_sweep(spec, what);
		json_decref(spec);
	}
}

static void load_cases(void)
{
	json_t *spec = json_loads(
		"{\"model\": \"eidv\", \"speed_kmh\": 56, \"grid\": {\"mu2\": [1, 3], \"load_cases\": ["
		"{\"name\": \"FW56\", \"speed_kmh\": 56}, {\"name\": \"MPDB\", "
		"\"speed_kmh\": 50, \"load_case\": {\"type\": \"moving_barrier\", \"mass_kg\": 1400, "
		"\"speed_kmh\": 50, \"face\": \"mpdb\", \"overlap\": 0.5}}]}}", 0, NULL);
	compare_sweep(spec, "eidv over load cases");
	json_decref(spec);
}

/* Lines no sweep writes today: the scanner reads them as jansson does,
 * or leaves them to the tree. */
static void crafted(void)
{
	json_t *cols = json_pack("[s, s, s, s, s, s, s, s, s, s, s, s]", "a", "b.c", "b.d",
				 "s", "n", "t", "f", "value", "x.", "e", "big", "missing");
	static const char *const lines[] = {
		"{\"a\": 1, \"b\": {\"c\": 2.5, \"d\": -0}, \"s\": \"=1+2\", \"n\": null}",
		"{\"a\":1e5,\"b\":{\"c\":1E+2,\"d\":-0.0},\"t\":true,\"f\":false}",
		"{\"a\":50.0,\"b\":{\"c\":0.1,\"d\":123456789012345678},\"e\":[1,{\"a\":2}]}",
		"{\"a\":1.7976931348623157e308,\"b\":{\"c\":5e-324,\"d\":1e-400}}",
		"{\"a\":1e400}",
		"{\"big\":99999999999999999999}",
		"{\"s\":\"tab\\t quote\\\" back\\\\ slash\\/ \\u0041\\u007f\"}",
		"{\"s\":\"caf\xc3\xa9\"}",
		"{\"s\":\"\\u00e9 and \\ud83d\\ude00\"}",
		"{\"s\":\"nul \\u0000 in it\"}",
		"{\"\":1,\"x\":{\"\":2}}",
		"{\"a\":1,\"a\":2}",
		"{\"b\":{\"c\":1},\"b.c\":2}",
		"{\"a\":01}",
		"{\"a\":1,}",
		"{\"a\":1} trailing",
		"[1,2]",
		"42",
		"",
		"{\"a\":tru}",
		"{\"a\":\"unterminated}",
		"  {\"a\" :\t1 ,\n\"b\" : { } }  ",
	};
	for (size_t i = 0; i < sizeof lines / sizeof *lines; i++)
		compare_line(cols, lines[i], "crafted");
	json_decref(cols);
}

/* Reals of every shape (random digit strings with a point and an
 * exponent, doubles printed to 15 and 17 digits, the fast path's
 * limits: 15 and 16 digits, exponents -22, 22, 23) read as jansson
 * reads them. */
static void reals(void)
{
	json_t *cols = json_pack("[s]", "a");
	unsigned long long z = 88172645463325252ull;
	char num[64], line[96];
	static const char *const edge[] = {
		"123456789012345", "1234567890123456", "0.123456789012345",
		"1.23456789012345e22", "1.23456789012345e23", "1e-22", "1e-23", "9e22",
		"0.000000000000000000000001", "100000000000000000000000.0", "-0.0",
		"4.9e-324", "2.2250738585072014e-308", "0.1e1", "1E-0", "1e0000",
		"1e00001", "123.456e-3", "0.30000000000000004", "9007199254740993.0",
	};
	for (size_t i = 0; i < sizeof edge / sizeof *edge; i++) {
		snprintf(line, sizeof line, "{\"a\":%s}", edge[i]);
		compare_line(cols, line, "real");
	}
	for (int i = 0; i < 30000; i++) {
		z ^= z << 13, z ^= z >> 7, z ^= z << 17;
		int kind = (int)(z % 3), nd = 1 + (int)((z >> 8) % 18);
		int pt = (int)((z >> 16) % (unsigned)(nd + 1)), ex = (int)((z >> 24) % 61) - 30;
		double x;
		memcpy(&x, &z, sizeof x);
		if (kind == 0 || !isfinite(x)) {
			int k = 0;
			unsigned long long d = z;
			if (d & 1)
				num[k++] = '-';
			for (int j = 0; j < nd; j++, d /= 10) {
				if (j == pt && j)
					num[k++] = '.';
				num[k++] = (char)('0' + (j == 0 && nd > 1 && pt != 1 ? 1 + d % 9 : d % 10));
			}
			if (pt == 0 && nd > 1)
				num[k++] = '.', num[k++] = '5';
			k += snprintf(num + k, sizeof num - (size_t)k, "e%d", ex);
			num[k] = 0;
		} else {
			snprintf(num, sizeof num, kind == 1 ? "%.15g" : "%.17g", x);
			if (!strpbrk(num, ".e"))
				strcat(num, ".0");
		}
		snprintf(line, sizeof line, "{\"a\":%s}", num);
		compare_line(cols, line, "random real");
	}
	json_decref(cols);
}

int main(void)
{
	reals();
	every_model();
	load_cases();
	crafted();
	CHECK(n_same == n_rows && n_rows > 100, "%d of %d rows the same bytes", n_same, n_rows);
	TEST_MAIN_END();
}
