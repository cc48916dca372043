/*
 * This file contains the JSON helpers every API path shares: a bounded
 * parser (nesting depth checked before jansson sees the text) and an exact
 * dumper (sorted keys, reals in the shortest form that reads back to the
 * same double), so canonical texts -- and the ids hashed from them -- are
 * stable and human-readable.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scenario.h"
#include "../common/strbuf.h"

json_t *json_parse_bounded(const char *text, size_t len, int max_depth,
			   struct err *e)
{
	json_error_t je;
	int depth = 0, in_str = 0;

	for (size_t i = 0; i < len; i++) {
		char c = text[i];
		if (in_str) {
			if (c == '\\')
				i++;
			else if (c == '"')
				in_str = 0;
			continue;
		}
		if (c == '"') {
			in_str = 1;
		} else if (c == '{' || c == '[') {
			if (++depth > max_depth) {
				err_field(e, ERR_BAD_INPUT, "", "document nested deeper than %d levels",
					  max_depth);
				return NULL;
			}
		} else if (c == '}' || c == ']') {
			depth--;
		}
	}
	json_t *j = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
	if (!j) {
		err_field(e, ERR_BAD_INPUT, "", "malformed JSON at line %d, column %d: %s",
			  je.line, je.column, je.text);
		return NULL;
	}
	return j;
}

void json_put_real(struct strbuf *b, double x)
{
	char tmp[40];

	if (!isfinite(x)) {
		strbuf_addstr(b, "null"); /* JSON has no NaN/Inf */
		return;
	}
	fmt_double_exact(tmp, sizeof(tmp), x);
	/* keep it a real when read back: 50 -> 50.0 */
	if (!strpbrk(tmp, ".eEn"))
		strcat(tmp, ".0");
	strbuf_addstr(b, tmp);
}

void json_put_string(struct strbuf *b, const char *s)
{
	static const char hex[] = "0123456789abcdef";

	strbuf_add(b, "\"", 1);
	for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
		char esc[7] = {'\\', 0};
		switch (*p) {
		case '"': esc[1] = '"'; break;
		case '\\': esc[1] = '\\'; break;
		case '\n': esc[1] = 'n'; break;
		case '\r': esc[1] = 'r'; break;
		case '\t': esc[1] = 't'; break;
		case '\b': esc[1] = 'b'; break;
		case '\f': esc[1] = 'f'; break;
		default:
			if (*p < 0x20) {
				esc[1] = 'u';
				esc[2] = esc[3] = '0';
				esc[4] = hex[*p >> 4];
				esc[5] = hex[*p & 15];
				strbuf_add(b, esc, 6);
			} else {
				strbuf_add(b, (const char *)p, 1);
			}
			continue;
		}
		strbuf_add(b, esc, 2);
	}
	strbuf_add(b, "\"", 1);
}

static int cmp_str(const void *a, const void *b)
{
	return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void put_indent(struct strbuf *b, size_t flags, int level)
{
	int ind = (int)(flags & 0x1F);
	if (!ind)
		return;
	strbuf_add(b, "\n", 1);
	for (int i = 0; i < ind * level; i++)
		strbuf_add(b, " ", 1);
}

static void dump(struct strbuf *b, const json_t *j, size_t flags, int level)
{
	char tmp[32];
	const char *sep = (flags & 0x1F) ? ": " : ":";

	switch (json_typeof(j)) {
	case JSON_OBJECT: {
		size_t n = json_object_size(j), k = 0;
		const char **keys = xmalloc(sizeof(char *) * (n ? n : 1));
		const char *key;
		json_t *v;
		json_object_foreach((json_t *)j, key, v)
			keys[k++] = key;
		qsort(keys, n, sizeof(char *), cmp_str);
		strbuf_add(b, "{", 1);
		for (k = 0; k < n; k++) {
			if (k)
				strbuf_add(b, ",", 1);
			put_indent(b, flags, level + 1);
			json_put_string(b, keys[k]);
			strbuf_addstr(b, sep);
			dump(b, json_object_get(j, keys[k]), flags, level + 1);
		}
		if (n)
			put_indent(b, flags, level);
		strbuf_add(b, "}", 1);
		free(keys);
		break;
	}
	case JSON_ARRAY: {
		size_t n = json_array_size(j);
		strbuf_add(b, "[", 1);
		for (size_t i = 0; i < n; i++) {
			if (i)
				strbuf_add(b, ",", 1);
			dump(b, json_array_get(j, i), flags, level + 1);
		}
		strbuf_add(b, "]", 1);
		break;
	}
	case JSON_STRING:
		json_put_string(b, json_string_value(j));
		break;
	case JSON_INTEGER:
		snprintf(tmp, sizeof(tmp), "%" JSON_INTEGER_FORMAT, json_integer_value(j));
		strbuf_addstr(b, tmp);
		break;
	case JSON_REAL:
		json_put_real(b, json_real_value(j));
		break;
	case JSON_TRUE:
		strbuf_addstr(b, "true");
		break;
	case JSON_FALSE:
		strbuf_addstr(b, "false");
		break;
	case JSON_NULL:
		strbuf_addstr(b, "null");
		break;
	}
}

char *json_dump_exact(const json_t *j, size_t flags)
{
	struct strbuf b = STRBUF_INIT;
	dump(&b, j, flags, 0);
	return strbuf_detach(&b, NULL);
}

int json_key_order(const char *const *names, int n, int *ord)
{
	int m = 0;

	for (int i = 0; i < n; i++) {
		int k = m;
		while (k > 0 && strcmp(names[ord[k - 1]], names[i]) > 0)
			k--;
		if (k > 0 && strcmp(names[ord[k - 1]], names[i]) == 0) {
			ord[k - 1] = i;
			continue;
		}
		memmove(ord + k + 1, ord + k, sizeof(int) * (size_t)(m - k));
		ord[k] = i;
		m++;
	}
	return m;
}
