/*
 * This file contains the text plumbing shared by the ISO-MME and CSV
 * readers: encoding detection and conversion, line splitting, header lines
 * and numbers.  Everything works on a (pointer, length) view of a buffer
 * so the readers never depend on a NUL inside the data.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "text.h"
#include "../common/err.h"

/* Length of the UTF-8 sequence at s (0 when invalid). */
static int utf8_seq(const unsigned char *s, size_t left)
{
	int n;
	unsigned cp;

	if (s[0] < 0x80)
		return 1;
	if (s[0] >= 0xc2 && s[0] <= 0xdf)
		n = 2, cp = s[0] & 0x1f;
	else if (s[0] >= 0xe0 && s[0] <= 0xef)
		n = 3, cp = s[0] & 0x0f;
	else if (s[0] >= 0xf0 && s[0] <= 0xf4)
		n = 4, cp = s[0] & 0x07;
	else
		return 0;
	if ((size_t)n > left)
		return 0;
	for (int i = 1; i < n; i++) {
		if ((s[i] & 0xc0) != 0x80)
			return 0;
		cp = cp << 6 | (s[i] & 0x3f);
	}
	if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
	    (cp >= 0xd800 && cp <= 0xdfff))
		return 0;
	return n;
}

/* Windows-1252's characters for the bytes 0x80-0x9f (0: undefined there,
 * read as ISO-8859-1). */
static const unsigned short cp1252[32] = {
	0x20ac, 0, 0x201a, 0x0192, 0x201e, 0x2026, 0x2020, 0x2021,
	0x02c6, 0x2030, 0x0160, 0x2039, 0x0152, 0, 0x017d, 0,
	0, 0x2018, 0x2019, 0x201c, 0x201d, 0x2022, 0x2013, 0x2014,
	0x02dc, 0x2122, 0x0161, 0x203a, 0x0153, 0, 0x017e, 0x0178,
};

int text_is_utf8(const char *buf, size_t len)
{
	const unsigned char *s = (const unsigned char *)buf;
	size_t i = 0;

	while (i < len) {
		int n = utf8_seq(s + i, len - i);
		if (!n)
			return 0;
		i += (size_t)n;
	}
	return 1;
}

char *text_utf8(const char *buf, size_t len, size_t *out_len, int *nul_line)
{
	const unsigned char *s = (const unsigned char *)buf;
	const char *nul = memchr(buf, 0, len);
	char *out;
	size_t o = 0;

	if (nul) {
		int line = 1;
		for (const char *p = buf; p < nul; p++)
			line += *p == '\n';
		*nul_line = line;
		return NULL;
	}
	if (len >= 3 && s[0] == 0xef && s[1] == 0xbb && s[2] == 0xbf) {
		s += 3;
		len -= 3;
	}
	if (text_is_utf8((const char *)s, len)) {
		out = xmalloc(len + 1);
		memcpy(out, s, len);
		o = len;
	} else {
		/* Windows-1252 (ISO-8859-1 but for 0x80-0x9f): every byte is the
		 * code point of the same value, or the one cp1252 gives it */
		out = xmalloc(3 * len + 1);
		for (size_t i = 0; i < len; i++) {
			unsigned cp = s[i];
			if (cp >= 0x80 && cp <= 0x9f && cp1252[cp - 0x80])
				cp = cp1252[cp - 0x80];
			if (cp < 0x80) {
				out[o++] = (char)cp;
			} else if (cp < 0x800) {
				out[o++] = (char)(0xc0 | cp >> 6);
				out[o++] = (char)(0x80 | (cp & 0x3f));
			} else {
				out[o++] = (char)(0xe0 | cp >> 12);
				out[o++] = (char)(0x80 | ((cp >> 6) & 0x3f));
				out[o++] = (char)(0x80 | (cp & 0x3f));
			}
		}
	}
	out[o] = 0;
	*out_len = o;
	return out;
}

char *text_latin1(const char *str)
{
	const unsigned char *s = (const unsigned char *)str;
	size_t len = strlen(str), o = 0, i = 0;
	char *out = xmalloc(len + 1);

	while (i < len) {
		int n = utf8_seq(s + i, len - i);
		if (n == 1) {
			out[o++] = (char)s[i];
		} else if (n == 2 && s[i] <= 0xc3) {
			out[o++] = (char)((s[i] & 0x03) << 6 | (s[i + 1] & 0x3f));
		} else {
			out[o++] = '?';
			if (!n)
				n = 1;
		}
		i += (size_t)n;
	}
	out[o] = 0;
	return out;
}

void text_cursor_init(struct text_cursor *c, const char *buf, size_t len)
{
	c->p = buf;
	c->end = buf + len;
	c->line = 0;
}

int text_next(struct text_cursor *c, struct text_line *l)
{
	const char *nl;

	if (c->p >= c->end)
		return 0;
	nl = memchr(c->p, '\n', (size_t)(c->end - c->p));
	l->p = c->p;
	l->len = (size_t)((nl ? nl : c->end) - c->p);
	if (l->len && l->p[l->len - 1] == '\r')
		l->len--;
	c->p = nl ? nl + 1 : c->end;
	l->no = ++c->line;
	return 1;
}

void text_trim(const char **p, size_t *len)
{
	while (*len && (**p == ' ' || **p == '\t')) {
		(*p)++;
		(*len)--;
	}
	while (*len && ((*p)[*len - 1] == ' ' || (*p)[*len - 1] == '\t' ||
			(*p)[*len - 1] == '\r'))
		(*len)--;
}

int text_key_value(const struct text_line *l, char *key, size_t ksz,
		   const char **val, size_t *vlen)
{
	const char *colon = memchr(l->p, ':', l->len);
	const char *k = l->p;
	size_t klen;

	if (!colon)
		return -1;
	klen = (size_t)(colon - l->p);
	text_trim(&k, &klen);
	if (!klen || klen >= ksz)
		return -1;
	memcpy(key, k, klen);
	key[klen] = 0;
	*val = colon + 1;
	*vlen = l->len - (size_t)(colon + 1 - l->p);
	text_trim(val, vlen);
	return 0;
}

int text_double(const char *p, size_t len, double *out)
{
	char tmp[64], *end;

	text_trim(&p, &len);
	if (!len || len >= sizeof(tmp))
		return -1;
	memcpy(tmp, p, len);
	tmp[len] = 0;
	/* strtod takes "inf", "nan" and hex floats; a sample is decimal */
	for (size_t i = 0; i < len; i++)
		if (!isdigit((unsigned char)tmp[i]) && !strchr("+-.eE", tmp[i]))
			return -1;
	errno = 0;
	*out = strtod(tmp, &end);
	if (end != tmp + len || errno == ERANGE || !isfinite(*out))
		return -1;
	return 0;
}
