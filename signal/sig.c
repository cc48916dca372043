/*
 * This file contains the in-memory test (header, channels), its
 * allocation and release, and reading a named file whole.  The one entry
 * point that reads a test from a path of any form is in open.c (it calls
 * the readers, which call this file).
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include "sig.h"
#include "../common/file.h"
#include "units.h"
#include "text.h"

void sig_header_add(struct sig_header *h, const char *key, const char *value,
		    size_t vlen)
{
	struct sig_kv *kv;

	if (h->n == h->alloc) {
		h->alloc = h->alloc ? 2 * h->alloc : 16;
		h->kv = xrealloc(h->kv, sizeof(*h->kv) * (size_t)h->alloc);
	}
	kv = &h->kv[h->n++];
	kv->key = xstrdup(key);
	kv->value = NULL;
	if (value && !(vlen == 7 && !memcmp(value, "NOVALUE", 7))) {
		kv->value = xmalloc(vlen + 1);
		memcpy(kv->value, value, vlen);
		kv->value[vlen] = 0;
	}
}

const char *sig_header_get(const struct sig_header *h, const char *key)
{
	for (int i = 0; i < h->n; i++)
		if (!strcasecmp(h->kv[i].key, key))
			return h->kv[i].value;
	return NULL;
}

void sig_header_release(struct sig_header *h)
{
	for (int i = 0; i < h->n; i++) {
		free(h->kv[i].key);
		free(h->kv[i].value);
	}
	free(h->kv);
	memset(h, 0, sizeof(*h));
}

void sig_test_init(struct sig_test *t)
{
	memset(t, 0, sizeof(*t));
}

void sig_test_release(struct sig_test *t)
{
	for (int i = 0; i < t->n_ch; i++) {
		free(t->ch[i].name);
		free(t->ch[i].values);
		sig_header_release(&t->ch[i].hdr);
	}
	free(t->ch);
	free(t->name);
	for (int i = 0; i < t->n_warnings; i++)
		free(t->warnings[i]);
	free(t->warnings);
	sig_header_release(&t->hdr);
	sig_test_init(t);
}

void sig_test_warn(struct sig_test *t, const char *fmt, ...)
{
	char buf[512];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	if (t->n_warnings == t->alloc_warnings) {
		t->alloc_warnings = t->alloc_warnings ? 2 * t->alloc_warnings : 4;
		t->warnings = xrealloc(t->warnings, sizeof(char *) * (size_t)t->alloc_warnings);
	}
	t->warnings[t->n_warnings++] = xstrdup(buf);
}

struct sig_channel *sig_test_add(struct sig_test *t)
{
	struct sig_channel *c;

	if (t->n_ch == t->alloc) {
		t->alloc = t->alloc ? 2 * t->alloc : 8;
		t->ch = xrealloc(t->ch, sizeof(*t->ch) * (size_t)t->alloc);
	}
	c = &t->ch[t->n_ch++];
	memset(c, 0, sizeof(*c));
	c->name = xstrdup("");
	sig_channel_set_unit(c, "", 0);
	return c;
}

void sig_channel_set_unit(struct sig_channel *c, const char *raw, size_t len)
{
	const struct unit *u;

	text_trim(&raw, &len);
	if (len >= sizeof(c->raw_unit))
		len = sizeof(c->raw_unit) - 1;
	memcpy(c->raw_unit, raw, len);
	c->raw_unit[len] = 0;
	u = units_lookup(c->raw_unit);
	c->unit_known = u != NULL;
	snprintf(c->unit, sizeof(c->unit), "%s", u ? u->si : c->raw_unit);
	c->scale = u ? u->factor : 1;
}

double sig_time(const struct sig_channel *c, int i)
{
	return c->t0_s + i * c->dt_s;
}

/* A speed value with an optional unit into km/h (default_kmh: whether a
 * bare number is km/h, else m/s). */
static int parse_speed(const char *key, const char *v, int default_kmh, double *kmh,
		       struct err *e)
{
	char *end;
	const char *rest;
	size_t len;
	double x = strtod(v, &end);
	int is_kmh = default_kmh;

	rest = end;
	len = strlen(rest);
	text_trim(&rest, &len);
	if (len == 4 && !strncasecmp(rest, "km/h", 4))
		is_kmh = 1;
	else if (len == 3 && !strncasecmp(rest, "m/s", 3))
		is_kmh = 0;
	else if (len)
		end = (char *)v;
	*kmh = is_kmh ? x : 3.6 * x;
	if (end == v || !(*kmh >= 0 && *kmh <= 300))
		return err_set(e, ERR_BAD_INPUT, "test header '%s' must be a speed in [0, 300] km/h, got '%.40s'",
			       key, v);
	return 0;
}

int sig_impact_speed(const struct sig_test *t, char object, double *kmh, struct err *e)
{
	char key[64];
	const char *v = sig_header_get(&t->hdr, "Impact velocity");

	if (v)
		return parse_speed("Impact velocity", v, 1, kmh, e);
	snprintf(key, sizeof(key), "Velocity test object %c", object ? object : '1');
	v = sig_header_get(&t->hdr, key);
	if (v)
		return parse_speed(key, v, 0, kmh, e);
	return 1;
}

char *sig_read_file(const char *path, const char *shown, size_t max,
		    size_t *len, struct err *e)
{
	struct stat st;
	const char *why = "";
	FILE *f = file_open_regular(path, &why);
	char *buf;

	if (!f && (!strcmp(why, FILE_NOT_REGULAR) || !strcmp(why, "is a folder"))) {
		err_set(e, ERR_BAD_INPUT, "%s: not a regular file", shown);
		return NULL;
	}
	if (!f) {
		err_set(e, ERR_BAD_INPUT, "%s: cannot open: %s", shown, why);
		return NULL;
	}
	if (fstat(fileno(f), &st)) {
		fclose(f);
		err_set(e, ERR_BAD_INPUT, "%s: cannot open: %s", shown, strerror(errno));
		return NULL;
	}
	if ((unsigned long long)st.st_size > max) {
		fclose(f);
		err_set(e, ERR_TOO_LARGE, "%s: %lld bytes, more than the %zu a test may hold",
			shown, (long long)st.st_size, max);
		return NULL;
	}
	buf = xmalloc((size_t)st.st_size + 1);
	*len = fread(buf, 1, (size_t)st.st_size, f);
	if (ferror(f) || *len != (size_t)st.st_size) {
		fclose(f);
		free(buf);
		err_set(e, ERR_BAD_INPUT, "%s: cannot read", shown);
		return NULL;
	}
	fclose(f);
	buf[*len] = 0;
	return buf;
}
