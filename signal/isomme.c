/*
 * This file contains the ISO-MME reader and writer.  Each file is read
 * whole (after its size is checked against what is left of the test's
 * byte budget), decoded to UTF-8 and parsed line by line; every error
 * names the file relative to the test folder, the line and the field.
 */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include "isomme.h"
#include "../common/file.h"
#include "text.h"
#include "../common/strbuf.h"

enum { KEY_MAX = 128, PATH_MAX_LEN = 4096 };

/* What a reader is in the middle of: where the test lives and how many
 * bytes it may still read. */
struct reader {
	char base[PATH_MAX_LEN];  /* folder of the .mme file */
	char name[256];           /* NAME of NAME.mme */
	char chdir[16];           /* "Channel" or "channel" */
	char chn[256];            /* NAME of Channel/NAME.chn */
	size_t budget;
	const struct isomme_file *files;  /* NULL: the files under base */
	int n_files;
};

int isomme_parse_header(const char *buf, size_t len, const char *shown,
			struct sig_header *h, struct err *e)
{
	struct text_cursor c;
	struct text_line l;
	int nul_line = 0;
	size_t ulen;
	char *u = text_utf8(buf, len, &ulen, &nul_line), key[KEY_MAX];

	if (!u)
		return err_set(e, ERR_BAD_INPUT, "%s line %d: binary data (a NUL byte), not text",
			       shown, nul_line);
	text_cursor_init(&c, u, ulen);
	while (text_next(&c, &l)) {
		const char *v;
		size_t vlen;
		const char *p = l.p;
		size_t n = l.len;

		text_trim(&p, &n);
		if (!n)
			continue;
		if (text_key_value(&l, key, sizeof(key), &v, &vlen)) {
			err_set(e, ERR_BAD_INPUT, "%s line %d: '%.*s' is not a 'Key :value' line",
				shown, l.no, (int)(n > 40 ? 40 : n), p);
			free(u);
			return -1;
		}
		sig_header_add(h, key, v, vlen);
	}
	free(u);
	return 0;
}

/* What the parse of one channel file has seen so far. */
struct chan_parse {
	const char *shown;
	int have_dt, have_n;
	long announced;
};

/* The value of one interpreted header field: the field's own key, the
 * value (trimmed, not NOVALUE) and its line. */
struct field_value {
	const char *key;
	const char *v;
	size_t len;
	int line;
};

static int valid_code(const char *v, size_t len)
{
	if (len != SIG_CODE_LEN)
		return 0;
	for (size_t i = 0; i < len; i++)
		if (!isalnum((unsigned char)v[i]))
			return 0;
	return 1;
}

static int bad_value(struct chan_parse *cp, const struct field_value *f, const char *want,
		     struct err *e)
{
	return err_set(e, ERR_BAD_INPUT, "%s line %d: '%s' %s, got '%.*s'", cp->shown, f->line,
		       f->key, want, (int)(f->len > 40 ? 40 : f->len), f->v);
}

static int set_code(struct chan_parse *cp, struct sig_channel *c,
		    const struct field_value *f, struct err *e)
{
	if (!valid_code(f->v, f->len))
		return bad_value(cp, f, "must be a 16-character ISO-MME code", e);
	for (int i = 0; i < SIG_CODE_LEN; i++)
		c->code[i] = (char)toupper((unsigned char)f->v[i]);
	c->code[SIG_CODE_LEN] = 0;
	return 0;
}

static int set_name(struct chan_parse *cp, struct sig_channel *c,
		    const struct field_value *f, struct err *e)
{
	(void)cp, (void)e;
	free(c->name);
	c->name = xmalloc(f->len + 1);
	memcpy(c->name, f->v, f->len);
	c->name[f->len] = 0;
	return 0;
}

static int set_unit(struct chan_parse *cp, struct sig_channel *c,
		    const struct field_value *f, struct err *e)
{
	(void)cp, (void)e;
	sig_channel_set_unit(c, f->v, f->len);
	return 0;
}

static int set_dt(struct chan_parse *cp, struct sig_channel *c,
		  const struct field_value *f, struct err *e)
{
	cp->have_dt = 1;
	if (text_double(f->v, f->len, &c->dt_s) || !(c->dt_s >= 1e-9 && c->dt_s <= 1))
		return bad_value(cp, f, "must be a number in [1e-09, 1] s", e);
	return 0;
}

static int set_t0(struct chan_parse *cp, struct sig_channel *c,
		  const struct field_value *f, struct err *e)
{
	if (text_double(f->v, f->len, &c->t0_s) || !(fabs(c->t0_s) <= 1e3))
		return bad_value(cp, f, "must be a number in [-1000, 1000] s", e);
	c->t0_given = 1;
	return 0;
}

static int set_count(struct chan_parse *cp, struct sig_channel *c,
		     const struct field_value *f, struct err *e)
{
	double d;

	(void)c;
	if (text_double(f->v, f->len, &d) || d != floor(d) || d < 0)
		return bad_value(cp, f, "must be a whole number", e);
	if (d > SIG_MAX_SAMPLES)
		return err_set(e, ERR_TOO_LARGE, "%s line %d: 'Number of samples' %.10g is more than %d",
			       cp->shown, f->line, d, SIG_MAX_SAMPLES);
	cp->announced = (long)d;
	cp->have_n = 1;
	return 0;
}

/* The channel header fields the reader interprets; the others are only
 * kept. */
static const struct {
	const char *key;
	int (*set)(struct chan_parse *cp, struct sig_channel *c,
		   const struct field_value *f, struct err *e);
} chan_fields[] = {
	{"Channel code", set_code},
	{"Name of the channel", set_name},
	{"Unit", set_unit},
	{"Sampling interval", set_dt},
	{"Time of first sample", set_t0},
	{"Number of samples", set_count},
};

/* One header line of a channel file: kept in c->hdr and, when it is one
 * of chan_fields (and not NOVALUE), interpreted. */
static int channel_header_line(struct chan_parse *cp, struct sig_channel *c,
			       const struct text_line *l, struct err *e)
{
	char key[KEY_MAX];
	const char *v;
	size_t vlen;

	if (text_key_value(l, key, sizeof(key), &v, &vlen))
		return err_set(e, ERR_BAD_INPUT, "%s line %d: header key missing or too long",
			       cp->shown, l->no);
	sig_header_add(&c->hdr, key, v, vlen);
	if (vlen == 7 && !memcmp(v, "NOVALUE", 7))
		return 0;
	for (size_t i = 0; i < sizeof(chan_fields) / sizeof(*chan_fields); i++) {
		struct field_value f = {chan_fields[i].key, v, vlen, l->no};
		if (!strcasecmp(key, chan_fields[i].key))
			return chan_fields[i].set(cp, c, &f, e);
	}
	return 0;
}

/* The samples from the cursor on; blank lines may only end the file. */
static int channel_samples(struct chan_parse *cp, struct sig_channel *c,
			   struct text_cursor *cur, const struct text_line *first,
			   struct err *e)
{
	struct text_line l = *first;
	long cap = 1, blank_at = 0;

	for (const char *p = first->p; p < cur->end; p++)
		cap += *p == '\n';
	if (cap > SIG_MAX_SAMPLES + 1)
		return err_set(e, ERR_TOO_LARGE, "%s: %ld sample lines, more than %d",
			       cp->shown, cap, SIG_MAX_SAMPLES);
	c->values = xmalloc(sizeof(double) * (size_t)cap);
	do {
		const char *p = l.p;
		size_t n = l.len;
		text_trim(&p, &n);
		if (!n) {
			blank_at = blank_at ? blank_at : l.no;
			continue;
		}
		if (blank_at)
			return err_set(e, ERR_BAD_INPUT, "%s line %ld: empty line among the samples",
				       cp->shown, blank_at);
		if (text_double(p, n, &c->values[c->n]))
			return err_set(e, ERR_BAD_INPUT, "%s line %d: sample '%.*s' is not a number",
				       cp->shown, l.no, (int)(n > 24 ? 24 : n), p);
		c->values[c->n] *= c->scale;
		if (!(fabs(c->values[c->n]) <= SIG_MAX_ABS))
			return err_set(e, ERR_BAD_INPUT, "%s line %d: sample '%.*s' is out of range (|value| > %g)",
				       cp->shown, l.no, (int)(n > 24 ? 24 : n), p, SIG_MAX_ABS);
		c->n++;
	} while (text_next(cur, &l));
	return 0;
}

static int channel_check(struct chan_parse *cp, struct sig_channel *c, struct err *e)
{
	if (!cp->have_dt)
		return err_set(e, ERR_BAD_INPUT, "%s: 'Sampling interval' missing", cp->shown);
	if (cp->have_n && cp->announced != c->n)
		return err_set(e, ERR_BAD_INPUT, "%s: %ld samples announced, %d found",
			       cp->shown, cp->announced, c->n);
	if (c->n == 0)
		return err_set(e, ERR_BAD_INPUT, "%s: no samples", cp->shown);
	return 0;
}

int isomme_parse_channel(const char *buf, size_t len, const char *shown,
			 struct sig_channel *c, struct err *e)
{
	struct chan_parse cp = {shown, 0, 0, 0};
	struct text_cursor cur;
	struct text_line l;
	int nul_line = 0, rc = 0, data = 0;
	size_t ulen;
	char *u = text_utf8(buf, len, &ulen, &nul_line);

	if (!u)
		return err_set(e, ERR_BAD_INPUT, "%s line %d: binary data (a NUL byte), not text",
			       shown, nul_line);
	text_cursor_init(&cur, u, ulen);
	while (!rc && text_next(&cur, &l)) {
		if (memchr(l.p, ':', l.len)) {
			rc = channel_header_line(&cp, c, &l, e);
			continue;
		}
		/* sample lines have no ':'; the first one ends the header */
		rc = channel_samples(&cp, c, &cur, &l, e);
		data = 1;
		break;
	}
	if (!rc && !data && !cp.have_dt)
		rc = err_set(e, ERR_BAD_INPUT, "%s: 'Sampling interval' missing", shown);
	if (!rc)
		rc = channel_check(&cp, c, e);
	free(u);
	return rc;
}

/* The in-memory file rel, or NULL. */
static const struct isomme_file *mem_file(const struct reader *r, const char *rel)
{
	for (int i = 0; i < r->n_files; i++)
		if (!strcmp(r->files[i].path, rel))
			return &r->files[i];
	/* real tests mix cases: 10146.MME, Channel/10146.CHN */
	for (int i = 0; i < r->n_files; i++)
		if (!strcasecmp(r->files[i].path, rel))
			return &r->files[i];
	return NULL;
}

/* base/rel on disk with each component of rel matched without case when
 * the exact name does not exist (the exact name is kept when nothing
 * matches, so errors name what was asked for). */
static void resolve_ci(const char *base, const char *rel, char *out, size_t osz)
{
	char comp[PATH_MAX_LEN];
	const char *p = rel;
	struct stat st;

	snprintf(out, osz, "%s", base);
	while (*p) {
		const char *slash = strchr(p, '/');
		size_t len = slash ? (size_t)(slash - p) : strlen(p), at = strlen(out);
		if (len >= sizeof(comp))
			len = sizeof(comp) - 1;
		memcpy(comp, p, len);
		comp[len] = 0;
		snprintf(out + at, osz - at, "/%s", comp);
		if (stat(out, &st) != 0) {
			DIR *d;
			struct dirent *de;
			out[at] = 0;
			d = opendir(out);
			while (d && (de = readdir(d)))
				if (!strcasecmp(de->d_name, comp)) {
					snprintf(comp, sizeof(comp), "%s", de->d_name);
					break;
				}
			if (d)
				closedir(d);
			snprintf(out + at, osz - at, "/%s", comp);
		}
		p += len;
		if (*p == '/')
			p++;
	}
}

/* Read rel (relative to the test folder) within the reader's byte budget:
 * malloc'd and NUL-terminated, from disk or from the in-memory files. */
static char *reader_file(struct reader *r, const char *rel, size_t *len, struct err *e)
{
	char path[PATH_MAX_LEN * 2];
	const struct isomme_file *f;
	char *buf;

	if (!r->files) {
		resolve_ci(r->base, rel, path, sizeof(path));
		buf = sig_read_file(path, rel, r->budget, len, e);
	} else if (!(f = mem_file(r, rel))) {
		err_set(e, ERR_BAD_INPUT, "%s: missing from the test", rel);
		return NULL;
	} else if (f->len > r->budget) {
		err_set(e, ERR_TOO_LARGE, "%s: %zu bytes, more than the %zu a test may hold",
			rel, f->len, r->budget);
		return NULL;
	} else {
		buf = xmalloc(f->len + 1);
		memcpy(buf, f->data, f->len);
		buf[f->len] = 0;
		*len = f->len;
	}
	if (buf)
		r->budget -= *len;
	return buf;
}

/* Whether name (of length n) is BASE.ext, ext compared without case. */
static int has_ext(const char *name, size_t n, const char *ext)
{
	size_t m = strlen(ext);
	return n > m && !strcasecmp(name + n - m, ext);
}

/* Count the .chn files of folder dir (-1 when there is no such folder);
 * the first one's base name into first, *exact when one is NAME.chn. */
static int list_chn(const struct reader *r, const char *dir, char *first, size_t fsz,
		    int *exact)
{
	char path[PATH_MAX_LEN * 2];
	size_t dl = strlen(dir);
	int n = 0;

	*exact = 0;
	if (r->files) {
		int seen = 0;
		for (int i = 0; i < r->n_files; i++) {
			const char *p = r->files[i].path, *name = p + dl + 1;
			size_t len;
			if (strncasecmp(p, dir, dl) || p[dl] != '/' || strchr(name, '/'))
				continue;
			len = strlen(name);
			seen = 1;
			if (!has_ext(name, len, ".chn") || len - 4 >= fsz)
				continue;
			if (!n++)
				snprintf(first, fsz, "%.*s", (int)(len - 4), name);
			*exact |= len - 4 == strlen(r->name) && !strncasecmp(name, r->name, len - 4);
		}
		return seen ? n : -1;
	}
	resolve_ci(r->base, dir, path, sizeof(path));
	DIR *d = opendir(path);
	struct dirent *de;
	if (!d)
		return -1;
	while ((de = readdir(d))) {
		size_t len = strlen(de->d_name);
		if (!has_ext(de->d_name, len, ".chn") || len - 4 >= fsz)
			continue;
		if (!n++)
			snprintf(first, fsz, "%.*s", (int)(len - 4), de->d_name);
		*exact |= len - 4 == strlen(r->name) && !strncasecmp(de->d_name, r->name, len - 4);
	}
	closedir(d);
	return n;
}

/* Channel/NAME.chn, else the one .chn file of the channel folder
 * ("Channel", else "channel"). */
static int find_chn(struct reader *r, struct err *e)
{
	int exact, n;

	snprintf(r->chdir, sizeof(r->chdir), "Channel");
	n = list_chn(r, r->chdir, r->chn, sizeof(r->chn), &exact);
	if (n < 0) {
		snprintf(r->chdir, sizeof(r->chdir), "channel");
		n = list_chn(r, r->chdir, r->chn, sizeof(r->chn), &exact);
	}
	if (n < 0)
		return err_set(e, ERR_BAD_INPUT, "%s.mme: folder 'Channel' missing", r->name);
	if (exact)
		snprintf(r->chn, sizeof(r->chn), "%s", r->name);
	if (exact || n == 1)
		return 0;
	return err_set(e, ERR_BAD_INPUT, "Channel/%s.chn missing (and %d other .chn files)",
		       r->name, n);
}

/* The code "Name of channel 00k" gives in the index (its first token). */
static void code_from_index(const struct sig_header *chn, int k, struct sig_channel *c)
{
	char key[64];
	const char *v;

	snprintf(key, sizeof(key), "Name of channel %03d", k);
	v = sig_header_get(chn, key);
	if (v && strlen(v) >= SIG_CODE_LEN && valid_code(v, SIG_CODE_LEN) &&
	    (v[SIG_CODE_LEN] == 0 || v[SIG_CODE_LEN] == ' ' || v[SIG_CODE_LEN] == '/')) {
		for (int i = 0; i < SIG_CODE_LEN; i++)
			c->code[i] = (char)toupper((unsigned char)v[i]);
		c->code[SIG_CODE_LEN] = 0;
	}
}

static int read_channel(struct reader *r, const struct sig_header *chn, int k,
			struct sig_test *t, struct err *e)
{
	char rel[PATH_MAX_LEN];
	struct sig_channel *c = sig_test_add(t);
	size_t len;
	char *buf;
	int rc;

	snprintf(rel, sizeof(rel), "%s/%s.%03d", r->chdir, r->chn, k);
	if (!(buf = reader_file(r, rel, &len, e)))
		return -1;
	rc = isomme_parse_channel(buf, len, rel, c, e);
	free(buf);
	if (!rc && !c->code[0])
		code_from_index(chn, k, c);
	if (!rc && !c->code[0])
		rc = err_set(e, ERR_BAD_INPUT, "%s: 'Channel code' missing (and not in %s.chn)",
			     rel, r->chn);
	if (!rc && !c->t0_given)
		sig_test_warn(t, "%s (%s): 'Time of first sample' missing: taken as 0 s, so its "
			      "samples start at time zero", rel, c->code);
	return rc;
}

static int channel_count(const struct reader *r, const struct sig_header *chn,
			 int *n, struct err *e)
{
	const char *v = sig_header_get(chn, "Number of channels");
	double d;

	if (!v)
		return err_set(e, ERR_BAD_INPUT, "%s/%s.chn: 'Number of channels' missing",
			       r->chdir, r->chn);
	if (text_double(v, strlen(v), &d) || d != floor(d) || d < 1)
		return err_set(e, ERR_BAD_INPUT, "%s/%s.chn: 'Number of channels' must be a whole number >= 1, got '%.40s'",
			       r->chdir, r->chn, v);
	if (d > SIG_MAX_CHANNELS)
		return err_set(e, ERR_TOO_LARGE, "%s/%s.chn: 'Number of channels' %.10g is more than %d",
			       r->chdir, r->chn, d, SIG_MAX_CHANNELS);
	*n = (int)d;
	return 0;
}

static int read_channels(struct reader *r, struct sig_test *t, struct err *e)
{
	struct sig_header chn = {0};
	char rel[PATH_MAX_LEN];
	size_t len;
	char *buf;
	int n = 0, rc;

	if (find_chn(r, e))
		return -1;
	snprintf(rel, sizeof(rel), "%s/%s.chn", r->chdir, r->chn);
	if (!(buf = reader_file(r, rel, &len, e)))
		return -1;
	rc = isomme_parse_header(buf, len, rel, &chn, e);
	free(buf);
	if (!rc)
		rc = channel_count(r, &chn, &n, e);
	for (int k = 1; !rc && k <= n; k++)
		rc = read_channel(r, &chn, k, t, e);
	sig_header_release(&chn);
	return rc;
}

/* The test of r's NAME.mme (r->name set, base or files set). */
static int read_test(struct reader *r, struct sig_test *t, struct err *e)
{
	char rel[PATH_MAX_LEN];
	size_t len;
	char *buf;
	int rc;

	r->budget = SIG_MAX_BYTES;
	snprintf(rel, sizeof(rel), "%s.mme", r->name);
	if (!(buf = reader_file(r, rel, &len, e)))
		return -1;
	rc = isomme_parse_header(buf, len, rel, &t->hdr, e);
	free(buf);
	free(t->name);
	t->name = xstrdup(r->name);
	if (!rc)
		rc = read_channels(r, t, e);
	if (rc)
		sig_test_release(t);
	return rc;
}

int isomme_read_mme(const char *mme_path, struct sig_test *t, struct err *e)
{
	struct reader r;
	const char *slash = strrchr(mme_path, '/');
	const char *file = slash ? slash + 1 : mme_path;
	size_t flen = strlen(file);

	memset(&r, 0, sizeof(r));
	if (!has_ext(file, flen, ".mme") || flen - 4 >= sizeof(r.name) ||
	    (slash && slash - mme_path >= PATH_MAX_LEN))
		return err_set(e, ERR_BAD_INPUT, "'%s': not a NAME.mme path", mme_path);
	snprintf(r.base, sizeof(r.base), "%.*s", slash ? (int)(slash - mme_path) : 1,
		 slash ? mme_path : ".");
	snprintf(r.name, sizeof(r.name), "%.*s", (int)(flen - 4), file);
	return read_test(&r, t, e);
}

int isomme_read_files(const struct isomme_file *files, int n, struct sig_test *t,
		      struct err *e)
{
	struct reader r;
	int found = 0;

	memset(&r, 0, sizeof(r));
	r.files = files;
	r.n_files = n;
	for (int i = 0; i < n; i++) {
		const char *p = files[i].path;
		size_t len = strlen(p);
		if (!strchr(p, '/') && has_ext(p, len, ".mme") && len - 4 < sizeof(r.name) &&
		    !found++)
			snprintf(r.name, sizeof(r.name), "%.*s", (int)(len - 4), p);
	}
	if (found != 1)
		return err_set(e, ERR_BAD_INPUT, found ? "the test holds %d .mme files, one expected"
						 : "the test holds no .mme file%.0d", found);
	return read_test(&r, t, e);
}

int isomme_read_dir(const char *dir, struct sig_test *t, struct err *e)
{
	char path[PATH_MAX_LEN * 2], found[256] = "";
	struct dirent *de;
	DIR *d = opendir(dir);
	int n = 0;

	if (!d)
		return err_set(e, ERR_BAD_INPUT, "'%s': %s", dir, strerror(errno));
	while ((de = readdir(d))) {
		size_t len = strlen(de->d_name);
		if (len > 4 && len < sizeof(found) && !strcasecmp(de->d_name + len - 4, ".mme") &&
		    !n++)
			snprintf(found, sizeof(found), "%s", de->d_name);
	}
	closedir(d);
	if (n != 1)
		return err_set(e, ERR_BAD_INPUT, n ? "'%s': %d .mme files, give one of them"
					     : "'%s': no .mme file in the folder%.0d", dir, n);
	snprintf(path, sizeof(path), "%s/%s", dir, found);
	return isomme_read_mme(path, t, e);
}

static void put_kv(struct strbuf *sb, const char *key, const char *value)
{
	strbuf_addf(sb, "%-28s:%s\r\n", key, value ? value : "NOVALUE");
}

static void put_num(struct strbuf *sb, const char *key, double v)
{
	char num[40];
	fmt_double_exact(num, sizeof(num), v);
	put_kv(sb, key, num);
}

/* Write sb's UTF-8 text to base/rel as ISO-8859-1. */
static int write_latin1(const char *base, const char *rel, const struct strbuf *sb,
			struct err *e)
{
	char path[PATH_MAX_LEN * 2];
	char *text = text_latin1(sb->buf);
	size_t len = strlen(text);
	const char *why = "";
	FILE *f;
	int bad;

	snprintf(path, sizeof(path), "%s/%s", base, rel);
	f = file_create_regular(path, &why);
	if (!f) {
		free(text);
		return err_set(e, ERR_INTERNAL, "cannot write '%s': %s", path, why);
	}
	bad = fwrite(text, 1, len, f) != len;
	bad |= fclose(f) != 0;
	free(text);
	return bad ? err_set(e, ERR_INTERNAL, "cannot write '%s'", path) : 0;
}

static int written_field(const char *key)
{
	static const char *const own[] = {
		"Data format edition number", "Name of the channel", "Channel code", "Unit",
		"Time of first sample", "Sampling interval", "Number of samples", NULL,
	};
	for (int i = 0; own[i]; i++)
		if (!strcasecmp(key, own[i]))
			return 1;
	return 0;
}

static int write_channel(const char *dir, const char *name, int k,
			 const struct sig_channel *c, struct err *e)
{
	struct strbuf sb = STRBUF_INIT;
	char rel[PATH_MAX_LEN], num[40];
	int rc;

	put_kv(&sb, "Name of the channel", c->name[0] ? c->name : NULL);
	put_kv(&sb, "Channel code", c->code);
	put_kv(&sb, "Unit", c->raw_unit[0] ? c->raw_unit : NULL);
	for (int i = 0; i < c->hdr.n; i++)
		if (!written_field(c->hdr.kv[i].key))
			put_kv(&sb, c->hdr.kv[i].key, c->hdr.kv[i].value);
	put_num(&sb, "Time of first sample", c->t0_s);
	put_num(&sb, "Sampling interval", c->dt_s);
	strbuf_addf(&sb, "%-28s:%d\r\n", "Number of samples", c->n);
	for (int i = 0; i < c->n; i++) {
		fmt_double_exact(num, sizeof(num), c->values[i] / c->scale);
		strbuf_addf(&sb, "%s\r\n", num);
	}
	snprintf(rel, sizeof(rel), "Channel/%s.%03d", name, k);
	rc = write_latin1(dir, rel, &sb, e);
	strbuf_release(&sb);
	return rc;
}

static int write_index(const char *dir, const char *name, const struct sig_test *t,
		       struct err *e)
{
	struct strbuf sb = STRBUF_INIT;
	char rel[PATH_MAX_LEN], key[64];
	int rc;

	put_kv(&sb, "Instrumentation standard", "ISO 6487");
	strbuf_addf(&sb, "%-28s:%d\r\n", "Number of channels", t->n_ch);
	for (int k = 0; k < t->n_ch; k++) {
		snprintf(key, sizeof(key), "Name of channel %03d", k + 1);
		strbuf_addf(&sb, "%-28s:%s%s%s\r\n", key, t->ch[k].code,
			    t->ch[k].name[0] ? " / " : "", t->ch[k].name);
	}
	snprintf(rel, sizeof(rel), "Channel/%s.chn", name);
	rc = write_latin1(dir, rel, &sb, e);
	strbuf_release(&sb);
	return rc;
}

/* The test's name if it is safe as a file name, else "TEST". */
static const char *file_name(const struct sig_test *t)
{
	const char *n = t->name;
	if (!n || !*n || strlen(n) > 64)
		return "TEST";
	for (const char *p = n; *p; p++)
		if (!isalnum((unsigned char)*p) && *p != '_' && *p != '-')
			return "TEST";
	return n;
}

int isomme_write(const char *dir, const struct sig_test *t, struct err *e)
{
	struct strbuf sb = STRBUF_INIT;
	char path[PATH_MAX_LEN * 2], rel[PATH_MAX_LEN];
	const char *name = file_name(t);
	int rc;

	snprintf(path, sizeof(path), "%s/Channel", dir);
	if ((mkdir(dir, 0777) && errno != EEXIST) || (mkdir(path, 0777) && errno != EEXIST))
		return err_set(e, ERR_INTERNAL, "cannot create '%s': %s", path, strerror(errno));
	put_kv(&sb, "Data format edition number", "1.6");
	for (int i = 0; i < t->hdr.n; i++)
		if (!written_field(t->hdr.kv[i].key))
			put_kv(&sb, t->hdr.kv[i].key, t->hdr.kv[i].value);
	snprintf(rel, sizeof(rel), "%s.mme", name);
	rc = write_latin1(dir, rel, &sb, e);
	strbuf_release(&sb);
	if (!rc)
		rc = write_index(dir, name, t, e);
	for (int k = 0; !rc && k < t->n_ch; k++)
		rc = write_channel(dir, name, k + 1, &t->ch[k], e);
	return rc;
}
