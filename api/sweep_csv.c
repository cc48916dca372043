/*
 * This file contains a sweep's rows as CSV (sweep_csv.h): the tree's row
 * (jansson, the reference) and the streaming one from a line's text.
 *
 * The streaming row scans the line once into its leaves (dotted name,
 * value) in a fixed arena, indexes the names in a small hash table and
 * writes the cells in the columns' order.  It reproduces what parsing the
 * line with json_loadb and dumping each leaf gives: an integer's text
 * through strtoll and "%lld", a real's through strtod and json_put_real,
 * a string decoded.  What it does not reproduce on its own it leaves to
 * the tree (sweep_csv.h): so the two are the same bytes by construction
 * where the scanner gives up, and tests/test_sweep_csv.c checks the rest.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sweep_csv.h"
#include "scenario.h"
#include "../common/csv.h"

/* ---- the tree's row ---- */

/* Flatten leaves to dotted column names ("metrics.hic15"). */
static void flatten(json_t *v, const char *prefix, json_t *out)
{
	const char *k;
	json_t *m;
	if (json_is_object(v)) {
		json_object_foreach(v, k, m) {
			char name[256];
			snprintf(name, sizeof name, "%s%s%s", prefix, *prefix ? "." : "", k);
			flatten(m, name, out);
		}
	} else if (!json_is_array(v)) {
		json_object_set(out, *prefix ? prefix : "value", v);
	}
}

/* A cell: strings always quoted (a reader must not take an id for a
 * number), numbers and booleans as the JSON has them, null empty. */
static void csv_cell(struct csv *w, json_t *v)
{
	if (!v || json_is_null(v)) {
		csv_empty(w);
		return;
	}
	if (json_is_string(v)) {
		csv_quoted(w, json_string_value(v));
		return;
	}
	char *t = json_dump_exact(v, JSON_ENCODE_ANY);
	csv_raw(w, t);
	free(t);
}

void sweep_csv_columns_add(json_t *v, json_t *cols, json_t *seen)
{
	json_t *flat = json_object(), *x;
	const char *k;
	flatten(v, "", flat);
	json_object_foreach(flat, k, x)
		if (!json_object_get(seen, k)) {
			json_object_set_new(seen, k, json_true());
			json_array_append_new(cols, json_string(k));
		}
	json_decref(flat);
}

void sweep_csv_row_tree(struct strbuf *sb, json_t *cols, json_t *v)
{
	struct csv w;
	json_t *flat = json_object(), *x;
	size_t c;
	csv_init(&w, sb);
	flatten(v, "", flat);
	json_array_foreach(cols, c, x)
		csv_cell(&w, json_object_get(flat, json_string_value(x)));
	csv_end_row(&w);
	json_decref(flat);
}

void sweep_csv_header(struct strbuf *sb, json_t *cols)
{
	struct csv w;
	json_t *x;
	size_t c;
	csv_init(&w, sb);
	json_array_foreach(cols, c, x)
		csv_str(&w, json_string_value(x));
	csv_end_row(&w);
}

/* ---- the streaming row ---- */

enum { SCAN_LEAVES = 256, SCAN_ARENA = 16384, SCAN_HASH = 512, SCAN_DEPTH = 32 };

struct leaf {
	int name;          /* arena offsets, NUL-terminated */
	int str;           /* 's': the decoded string */
	char kind;         /* 's' string, 'i' integer, 'r' real, 't', 'f', 'z' null */
	long long i;
	double r;
};

struct scan {
	const char *p, *end;
	int bad;           /* 1: left to the tree */
	int n, used;
	struct leaf lv[SCAN_LEAVES];
	short slot[SCAN_HASH];  /* leaf index + 1, 0 free */
	char arena[SCAN_ARENA];
};

static unsigned name_hash(const char *s)
{
	unsigned h = 2166136261u;
	for (; *s; s++)
		h = (h ^ (unsigned char)*s) * 16777619u;
	return h;
}

static void skip_ws(struct scan *s)
{
	while (s->p < s->end && (*s->p == ' ' || *s->p == '\t' || *s->p == '\n' ||
				 *s->p == '\r'))
		s->p++;
}

static int arena_put(struct scan *s, char c)
{
	if (s->used >= SCAN_ARENA) {
		s->bad = 1;
		return -1;
	}
	s->arena[s->used++] = c;
	return 0;
}

/* One escape after the backslash (ASCII only, no NUL); -1 to give up. */
static int unescape(struct scan *s)
{
	static const char from[] = "\"\\/bfnrt", to[] = "\"\\/\b\f\n\r\t";
	char c = *s->p++;
	const char *k = strchr(from, c);
	if (c && k)
		return to[k - from];
	if (c != 'u' || s->end - s->p < 4)
		return -1;
	int v = 0;
	for (int j = 0; j < 4; j++) {
		int h = hexval(*s->p++);
		if (h < 0)
			return -1;
		v = v * 16 + h;
	}
	return v > 0 && v < 0x80 ? v : -1;
}

/* A string at s->p (the opening quote), decoded into the arena; its
 * offset, or -1 (s->bad set). */
static int scan_string(struct scan *s)
{
	int at = s->used;

	s->p++;
	while (s->p < s->end && *s->p != '"') {
		unsigned char c = (unsigned char)*s->p;
		int v = c;
		if (c < 0x20 || c >= 0x80) {
			s->bad = 1;  /* control characters rejected, UTF-8 left to jansson */
			return -1;
		}
		s->p++;
		if (c == '\\' && (s->p >= s->end || (v = unescape(s)) < 0)) {
			s->bad = 1;
			return -1;
		}
		if (arena_put(s, (char)v))
			return -1;
	}
	if (s->p >= s->end || arena_put(s, 0)) {
		s->bad = 1;
		return -1;
	}
	s->p++;
	return at;
}

static int digits(struct scan *s)
{
	const char *p0 = s->p;
	while (s->p < s->end && *s->p >= '0' && *s->p <= '9')
		s->p++;
	return s->p > p0;
}

/* A number as jansson's lexer reads it (an integer without '.' or an
 * exponent, else a real); 0, or -1 to give up. */
static int scan_number(struct scan *s, struct leaf *l)
{
	const char *p0 = s->p;
	int real = 0;
	char buf[64];

	if (s->p < s->end && *s->p == '-')
		s->p++;
	if (s->p < s->end && *s->p == '0') {
		s->p++;
		if (s->p < s->end && *s->p >= '0' && *s->p <= '9')
			return -1;
	} else if (!digits(s)) {
		return -1;
	}
	if (s->p < s->end && *s->p == '.') {
		s->p++;
		real = 1;
		if (!digits(s))
			return -1;
	}
	if (s->p < s->end && (*s->p == 'e' || *s->p == 'E')) {
		s->p++;
		real = 1;
		if (s->p < s->end && (*s->p == '+' || *s->p == '-'))
			s->p++;
		if (!digits(s))
			return -1;
	}
	size_t n = (size_t)(s->p - p0);
	if (n >= sizeof buf)
		return -1;
	memcpy(buf, p0, n);
	buf[n] = 0;
	errno = 0;
	if (!real) {
		l->kind = 'i';
		l->i = strtoll(buf, NULL, 10);
		return errno == ERANGE ? -1 : 0;
	}
	l->kind = 'r';
	l->r = strtod(buf, NULL);
	return errno == ERANGE && (l->r == HUGE_VAL || l->r == -HUGE_VAL) ? -1 : 0;
}

/* Record leaf l under the name at arena offset name; a name seen before
 * in the line is left to the tree (which of two values wins is its). */
static void leaf_add(struct scan *s, struct leaf *l, int name)
{
	if (!s->arena[name]) {  /* the tree's name for an empty one */
		name = s->used;
		for (const char *v = "value"; ; v++)
			if (arena_put(s, *v) || !*v)
				break;
	}
	if (s->bad || s->n == SCAN_LEAVES) {
		s->bad = 1;
		return;
	}
	unsigned h = name_hash(s->arena + name) % SCAN_HASH;
	while (s->slot[h]) {
		if (!strcmp(s->arena + s->lv[s->slot[h] - 1].name, s->arena + name)) {
			s->bad = 1;
			return;
		}
		h = (h + 1) % SCAN_HASH;
	}
	l->name = name;
	s->lv[s->n] = *l;
	s->slot[h] = (short)(++s->n);
}

static void scan_value(struct scan *s, int name, int keep, int depth);

/* The dotted name prefix.key, cut at 255 bytes as the tree's
 * snprintf into 256 bytes cuts it; its arena offset or -1. */
static int child_name(struct scan *s, int prefix, int key)
{
	int at = s->used, room = 255;
	const char *parts[3] = {s->arena + prefix, s->arena[prefix] ? "." : "",
				s->arena + key};

	for (int k = 0; k < 3; k++)
		for (const char *c = parts[k]; *c && room > 0; c++, room--)
			if (arena_put(s, *c))
				return -1;
	return arena_put(s, 0) ? -1 : at;
}

static void scan_members(struct scan *s, int name, int keep, int depth, char close)
{
	s->p++;
	skip_ws(s);
	if (s->p < s->end && *s->p == close) {
		s->p++;
		return;
	}
	while (!s->bad) {
		int child = name;
		skip_ws(s);
		if (close == '}') {
			int key = s->p < s->end && *s->p == '"' ? scan_string(s) : -1;
			skip_ws(s);
			if (key < 0 || s->p >= s->end || *s->p++ != ':') {
				s->bad = 1;
				return;
			}
			child = keep ? child_name(s, name, key) : name;
			if (child < 0)
				return;
		}
		scan_value(s, child, keep && close == '}', depth + 1);
		skip_ws(s);
		if (s->bad || s->p >= s->end) {
			s->bad = 1;
			return;
		}
		char c = *s->p++;
		if (c == close)
			return;
		if (c != ',')
			s->bad = 1;
	}
}

static int scan_word(struct scan *s, const char *w)
{
	size_t n = strlen(w);
	if ((size_t)(s->end - s->p) < n || memcmp(s->p, w, n))
		return -1;
	s->p += n;
	return 0;
}

/* One value at s->p; keep: record its leaves (not inside an array). */
static void scan_value(struct scan *s, int name, int keep, int depth)
{
	struct leaf l = {0};

	skip_ws(s);
	if (depth > SCAN_DEPTH || s->p >= s->end) {
		s->bad = 1;
		return;
	}
	char c = *s->p;
	if (c == '{' || c == '[') {
		scan_members(s, name, keep, depth, c == '{' ? '}' : ']');
		return;
	}
	if (c == '"') {
		l.kind = 's';
		l.str = scan_string(s);
	} else if (c == 't' || c == 'f' || c == 'n') {
		l.kind = c == 'n' ? 'z' : c;
		if (scan_word(s, c == 't' ? "true" : c == 'f' ? "false" : "null"))
			s->bad = 1;
	} else if (scan_number(s, &l)) {
		s->bad = 1;
	}
	if (!s->bad && keep)
		leaf_add(s, &l, name);
}

static void leaf_cell(struct csv *w, const struct scan *s, const struct leaf *l)
{
	char t[40];

	switch (l->kind) {
	case 's':
		csv_quoted(w, s->arena + l->str);
		return;
	case 'z':
		csv_empty(w);
		return;
	case 'i':
		snprintf(t, sizeof t, "%" JSON_INTEGER_FORMAT, (json_int_t)l->i);
		break;
	case 'r':
		/* json_put_real's text (a real is finite here) */
		fmt_double_exact(t, sizeof t, l->r);
		if (!strpbrk(t, ".eEn"))
			strcat(t, ".0");
		break;
	default:
		snprintf(t, sizeof t, "%s", l->kind == 't' ? "true" : "false");
	}
	csv_raw(w, t);
}

static const struct leaf *leaf_find(const struct scan *s, const char *name)
{
	unsigned h = name_hash(name) % SCAN_HASH;
	while (s->slot[h]) {
		const struct leaf *l = &s->lv[s->slot[h] - 1];
		if (!strcmp(s->arena + l->name, name))
			return l;
		h = (h + 1) % SCAN_HASH;
	}
	return NULL;
}

void sweep_csv_row_line(struct strbuf *sb, json_t *cols, const char *line, size_t len)
{
	struct scan *s = xmalloc(sizeof *s);
	struct csv w;
	json_t *x;
	size_t c;

	s->p = line;
	s->end = line + len;
	s->bad = s->n = 0;
	s->used = 1;
	s->arena[0] = 0;  /* the empty prefix */
	memset(s->slot, 0, sizeof s->slot);
	skip_ws(s);
	if (s->p < s->end && *s->p == '{')
		scan_value(s, 0, 1, 0);
	else
		s->bad = 1;
	skip_ws(s);
	if (s->bad || s->p != s->end) {
		json_t *v = json_loadb(line, len, 0, NULL);
		sweep_csv_row_tree(sb, cols, v);
		json_decref(v);
		free(s);
		return;
	}
	csv_init(&w, sb);
	json_array_foreach(cols, c, x) {
		const struct leaf *l = leaf_find(s, json_string_value(x));
		if (l)
			leaf_cell(&w, s, l);
		else
			csv_empty(&w);
	}
	csv_end_row(&w);
	free(s);
}
