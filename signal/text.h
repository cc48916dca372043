/*
 * text.h - the text plumbing of the test readers: bytes to UTF-8 (a UTF-8
 * byte-order mark dropped; text that is not valid UTF-8 read as
 * Windows-1252), lines with LF or CRLF ends, "Key :value" header lines and
 * whole-token numbers.
 */
#ifndef CRASHPULSE_TEXT_H
#define CRASHPULSE_TEXT_H

#include <stddef.h>

/* The bytes buf[0..len) as UTF-8 text: malloc'd, NUL-terminated, length in
 * *out_len.  Valid UTF-8 is copied (without a leading BOM); anything else
 * is taken as Windows-1252 (ISO-8859-1 with printable characters at
 * 0x80-0x9f: the euro sign, curly quotes, dashes) and each byte above
 * 0x7f becomes two or three UTF-8 bytes.  Returns NULL when the bytes hold a NUL (binary data, not text);
 * *nul_line then gets the line of the first NUL. */
char *text_utf8(const char *buf, size_t len, size_t *out_len, int *nul_line);

/* Whether buf[0..len) is valid UTF-8 (no overlong forms, no surrogates). */
int text_is_utf8(const char *buf, size_t len);

/* The UTF-8 string s as ISO-8859-1 (characters outside it become '?'):
 * malloc'd, NUL-terminated. */
char *text_latin1(const char *s);

struct text_cursor {
	const char *p, *end;
	int line;  /* number of the last line returned, 1-based */
};

struct text_line {
	const char *p;
	size_t len;  /* without the line end ("\n" or "\r\n") */
	int no;
};

void text_cursor_init(struct text_cursor *c, const char *buf, size_t len);
/* The next line into *l: 1, or 0 at the end of the text. */
int text_next(struct text_cursor *c, struct text_line *l);

/* Split a "Key :value" line at its first ':' with both sides trimmed of
 * blanks; the key (at most ksz - 1 bytes) is copied into key.  Returns 0,
 * or -1 when the line has no ':', an empty key or a key too long. */
int text_key_value(const struct text_line *l, char *key, size_t ksz,
		   const char **val, size_t *vlen);

/* Parse p[0..len), trimmed of blanks, as one finite decimal number: 0 and
 * *out, -1 when it is empty, not a number, or not finite. */
int text_double(const char *p, size_t len, double *out);

/* p[0..len) trimmed of blanks (spaces, tabs) on both sides. */
void text_trim(const char **p, size_t *len);

#endif
