/*
 * This file contains the tar, gzip'd tar and zip readers of archive.h.
 * Zip entries and gzip streams are inflated with zlib a buffer at a time,
 * the output counted against the limits as it grows; tar needs nothing.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zlib.h>
#include "archive.h"
#include "isomme.h"

enum archive_kind archive_kind(const void *buf, size_t len)
{
	const unsigned char *p = buf;

	if (len >= 4 && p[0] == 'P' && p[1] == 'K' && p[2] == 3 && p[3] == 4)
		return ARCHIVE_ZIP;
	if (len >= 512 && !memcmp(p + 257, "ustar", 5))
		return ARCHIVE_TAR;
	if (len >= 10 && p[0] == 0x1f && p[1] == 0x8b && p[2] == 8)
		return ARCHIVE_GZIP;
	return ARCHIVE_NONE;
}

void archive_release(struct archive *a)
{
	for (int i = 0; i < a->n; i++) {
		free(a->f[i].path);
		free(a->f[i].data);
	}
	free(a->f);
	memset(a, 0, sizeof(*a));
}

/* One unpacking: the archive filled, the limits and what is used of them. */
struct unpack {
	struct archive *a;
	struct archive_limits *lim;
	size_t max_bytes;
	size_t total;       /* bytes of the files so far */
	long lines;
};

static int over_bytes(struct unpack *u, size_t got, struct err *e)
{
	u->lim->over = ARCHIVE_OVER_BYTES;
	u->lim->bytes = got;
	return err_set(e, ERR_TOO_LARGE, "the archive unpacks to more than %zu bytes",
		       u->max_bytes);
}

/* room: how many more bytes the files may take. */
static size_t room(const struct unpack *u)
{
	return u->total < u->max_bytes ? u->max_bytes - u->total : 0;
}

static int safe_path(const char *p)
{
	if (!*p || *p == '/' || strstr(p, "\\"))
		return 0;
	for (const char *s = p; *s;) {
		const char *slash = strchr(s, '/');
		size_t l = slash ? (size_t)(slash - s) : strlen(s);
		if (l == 2 && !strncmp(s, "..", 2))
			return 0;
		s += l + (slash != NULL);
	}
	return 1;
}

/* Add a file (path of plen bytes, data of len bytes handed over; its
 * bytes are counted in u->total already), counting its lines. */
static int add_file(struct unpack *u, const char *path, size_t plen, char *data,
		    size_t len, struct err *e)
{
	struct archive *a = u->a;
	char *p = xmalloc(plen + 1);
	memcpy(p, path, plen);
	p[plen] = 0;
	if (!safe_path(p)) {
		err_set(e, ERR_BAD_INPUT, "archive entry '%.100s': an absolute path or '..' "
			"is not allowed", p);
		goto bad;
	}
	if (a->n == ARCHIVE_MAX_FILES) {
		err_set(e, ERR_TOO_LARGE, "the archive has more than %d files", ARCHIVE_MAX_FILES);
		goto bad;
	}
	for (const char *c = data, *end = data + len; (c = memchr(c, '\n', (size_t)(end - c)));
	     c++)
		u->lines++;
	if (u->lim->max_lines && u->lines > u->lim->max_lines) {
		u->lim->over = ARCHIVE_OVER_LINES;
		u->lim->lines = u->lines;
		err_set(e, ERR_TOO_LARGE, "the archive's files hold more than %ld lines",
			u->lim->max_lines);
		goto bad;
	}
	if (a->n == a->alloc) {
		a->alloc = a->alloc ? 2 * a->alloc : 16;
		a->f = xrealloc(a->f, sizeof(*a->f) * (size_t)a->alloc);
	}
	a->f[a->n].path = p;
	a->f[a->n].data = data;
	a->f[a->n].len = len;
	a->n++;
	return 0;
bad:
	free(p);
	free(data);
	return -1;
}

static uint64_t octal(const unsigned char *p, int n)
{
	uint64_t v = 0;
	for (int i = 0; i < n && p[i]; i++) {
		if (p[i] == ' ')
			continue;
		if (p[i] < '0' || p[i] > '7' || v > (UINT64_MAX >> 3))
			return UINT64_MAX;
		v = v * 8 + (p[i] - '0');
	}
	return v;
}

static char *copy(const unsigned char *p, size_t n)
{
	char *d = xmalloc(n + 1);
	memcpy(d, p, n);
	d[n] = 0;
	return d;
}

static int tar_unpack(struct unpack *u, const unsigned char *p, size_t len, struct err *e)
{
	size_t off = 0;
	char longname[1024] = "";

	while (off + 512 <= len) {
		const unsigned char *h = p + off;
		if (!h[0])
			return 0;           /* the end blocks */
		uint64_t size = octal(h + 124, 12);
		if (size == UINT64_MAX || size > len - off - 512)
			return err_set(e, ERR_BAD_INPUT, "tar entry at byte %zu: a size beyond the "
				       "archive", off);
		const unsigned char *d = h + 512;
		char type = (char)h[156];
		if (type == 'L') {      /* GNU long name of the next entry */
			size_t n = size < sizeof longname ? size : sizeof longname - 1;
			memcpy(longname, d, n);
			longname[n] = 0;
		} else if (type == '0' || type == 0) {
			char name[300];
			if (longname[0])
				snprintf(name, sizeof name, "%s", longname);
			else if (h[345])
				snprintf(name, sizeof name, "%.155s/%.100s", h + 345, h);
			else
				snprintf(name, sizeof name, "%.100s", h);
			longname[0] = 0;
			if (size > room(u))
				return over_bytes(u, u->total + size, e);
			u->total += size;
			if (add_file(u, name, strlen(name), copy(d, size), size, e))
				return -1;
		} else {
			longname[0] = 0;        /* folders, links, pax headers */
		}
		off += 512 + ((size + 511) / 512) * 512;
	}
	return err_set(e, ERR_BAD_INPUT, "the tar archive is cut short (no end blocks)");
}

static unsigned rd16(const unsigned char *p) { return p[0] | p[1] << 8; }
static uint32_t rd32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Inflate n bytes of src (wbits: -MAX_WBITS raw deflate, 16 + MAX_WBITS
 * gzip, whose concatenated members are read on) into a new NUL-terminated
 * buffer of *out_len bytes, growing it from hint as the output comes, and
 * stopping as soon as it would pass max bytes: 1 then, with *out_len the
 * bytes seen.  0 done, -1 with e (what names the stream). */
static int inflate_counted(const unsigned char *src, size_t n, int wbits, size_t hint,
			   size_t max, char **out, size_t *out_len, const char *what,
			   struct err *e)
{
	z_stream z;
	size_t cap = (hint < max ? hint : max) + 1, got = 0;
	int rc;

	if (cap < 4096)
		cap = max + 1 < 4096 ? max + 1 : 4096;
	*out = NULL;
	*out_len = 0;
	memset(&z, 0, sizeof z);
	if (inflateInit2(&z, wbits) != Z_OK)
		return err_set(e, ERR_INTERNAL, "zlib: cannot start inflating");
	char *buf = xmalloc(cap);
	z.next_in = (unsigned char *)src;
	z.avail_in = (uInt)n;
	for (;;) {
		if (got == cap) {
			if (cap > max) {        /* max + 1 bytes out: over */
				inflateEnd(&z);
				free(buf);
				*out_len = got;
				return 1;
			}
			cap = cap * 2 < max + 1 ? cap * 2 : max + 1;
			buf = xrealloc(buf, cap);
		}
		z.next_out = (unsigned char *)buf + got;
		z.avail_out = (uInt)(cap - got);
		rc = inflate(&z, Z_NO_FLUSH);
		got = cap - z.avail_out;
		if (rc == Z_STREAM_END) {
			if (wbits > 0 && z.avail_in >= 2 && z.next_in[0] == 0x1f &&
			    z.next_in[1] == 0x8b) {
				inflateReset(&z);       /* the next gzip member */
				continue;
			}
			if (z.avail_in) {
				rc = Z_DATA_ERROR;
				z.msg = (char *)"bytes after the end of the stream";
			}
			break;
		}
		if (rc == Z_BUF_ERROR && z.avail_out) {
			z.msg = (char *)"the stream is cut short";
			rc = Z_DATA_ERROR;
			break;
		}
		if (rc != Z_OK && rc != Z_BUF_ERROR)
			break;
	}
	inflateEnd(&z);
	if (rc != Z_STREAM_END) {
		free(buf);
		return err_set(e, ERR_BAD_INPUT, "%s: the data does not inflate (%s)", what,
			       z.msg ? z.msg : "zlib error");
	}
	buf = xrealloc(buf, got + 1);
	buf[got] = 0;
	*out = buf;
	*out_len = got;
	return 0;
}

/* One central-directory entry at cd; advances *cd.  0 / -1. */
static int zip_entry(struct unpack *u, const unsigned char *p, size_t len, size_t *cd,
		     struct err *e)
{
	const unsigned char *c = p + *cd;
	if (*cd > len || len - *cd < 46 || rd32(c) != 0x02014b50)
		return err_set(e, ERR_BAD_INPUT, "zip: a broken central directory");
	unsigned method = rd16(c + 10), nl = rd16(c + 28), xl = rd16(c + 30), cl = rd16(c + 32);
	uint32_t csize = rd32(c + 20), usize = rd32(c + 24), lho = rd32(c + 42);
	if (*cd + 46 + nl > len)
		return err_set(e, ERR_BAD_INPUT, "zip: a broken central directory");
	const char *name = (const char *)c + 46;
	*cd += 46 + (size_t)nl + xl + cl;
	if (nl && name[nl - 1] == '/')
		return 0;                   /* a folder */
	if ((size_t)lho + 30 > len || rd32(p + lho) != 0x04034b50)
		return err_set(e, ERR_BAD_INPUT, "zip entry '%.*s': no local header", (int)nl, name);
	size_t data = (size_t)lho + 30 + rd16(p + lho + 26) + rd16(p + lho + 28);
	if (data > len || csize > len - data)
		return err_set(e, ERR_BAD_INPUT, "zip entry '%.*s': data beyond the archive",
			       (int)nl, name);
	/* what the entry declares, before a byte is inflated */
	if (usize > room(u))
		return over_bytes(u, u->total + usize, e);
	char nm[320];
	snprintf(nm, sizeof nm, "zip entry '%.*s'", (int)(nl < 299 ? nl : 299), name);
	char *out;
	size_t got;
	if (method == 0 && csize == usize) {
		out = copy(p + data, usize);
		got = usize;
	} else if (method == 8) {
		/* and what comes out, whatever it declared */
		int rc = inflate_counted(p + data, csize, -MAX_WBITS, usize, room(u), &out,
					 &got, nm, e);
		if (rc > 0)
			return over_bytes(u, u->total + got, e);
		if (rc < 0)
			return -1;
		if (got != usize) {
			free(out);
			return err_set(e, ERR_BAD_INPUT, "%s: the data does not inflate to its "
				       "declared %u bytes", nm, (unsigned)usize);
		}
	} else {
		return err_set(e, ERR_BAD_INPUT, "%s: compression method %u (only stored and "
			       "deflate are read)", nm, method);
	}
	u->total += got;
	return add_file(u, name, nl, out, got, e);
}

static int zip_unpack(struct unpack *u, const unsigned char *p, size_t len, struct err *e)
{
	size_t eocd = 0;
	int found = 0;

	for (size_t i = len >= 22 ? len - 22 : 0; len >= 22; i--) {
		if (rd32(p + i) == 0x06054b50) {
			eocd = i;
			found = 1;
			break;
		}
		if (i == 0 || len - i > 22 + 65535)
			break;
	}
	if (!found)
		return err_set(e, ERR_BAD_INPUT, "zip: no end of central directory");
	unsigned n = rd16(p + eocd + 10);
	size_t cd = rd32(p + eocd + 16);
	if (n > ARCHIVE_MAX_FILES)
		return err_set(e, ERR_TOO_LARGE, "the archive has more than %d files",
			       ARCHIVE_MAX_FILES);
	for (unsigned k = 0; k < n; k++)
		if (zip_entry(u, p, len, &cd, e))
			return -1;
	return 0;
}

/* A gzip'd tar: the stream inflated within the limit, then read as a tar
 * (its files counted again: the tar and its files are in memory at once). */
static int gzip_unpack(struct unpack *u, const unsigned char *p, size_t len, struct err *e)
{
	char *tar;
	size_t n;
	int rc = inflate_counted(p, len, 16 + MAX_WBITS, len * 4, u->max_bytes, &tar, &n,
				 "the gzip stream", e);
	if (rc > 0)
		return over_bytes(u, n, e);
	if (rc < 0)
		return -1;
	if (archive_kind(tar, n) != ARCHIVE_TAR)
		rc = err_set(e, ERR_BAD_INPUT, "the gzip stream holds no tar archive (a .tar.gz "
			     "of an ISO-MME folder)");
	else
		rc = tar_unpack(u, (const unsigned char *)tar, n, e);
	free(tar);
	return rc;
}

int archive_unpack(const void *buf, size_t len, struct archive_limits *lim,
		   struct archive *a, struct err *e)
{
	struct archive_limits dflt = {0};
	struct unpack u = {a, lim ? lim : &dflt, 0, 0, 0};
	int rc;

	memset(a, 0, sizeof(*a));
	u.lim->over = 0;
	u.max_bytes = u.lim->max_bytes ? u.lim->max_bytes : SIG_MAX_BYTES;
	switch (archive_kind(buf, len)) {
	case ARCHIVE_TAR:
		rc = tar_unpack(&u, buf, len, e);
		break;
	case ARCHIVE_ZIP:
		rc = zip_unpack(&u, buf, len, e);
		break;
	case ARCHIVE_GZIP:
		rc = gzip_unpack(&u, buf, len, e);
		break;
	default:
		rc = err_set(e, ERR_BAD_INPUT, "not a tar, gzip'd tar or zip archive");
	}
	if (!u.lim->over) {
		u.lim->bytes = u.total;
		u.lim->lines = u.lines;
	}
	if (rc)
		archive_release(a);
	return rc;
}

int archive_read_test(const void *buf, size_t len, struct sig_test *t, struct err *e)
{
	return archive_read_test_limited(buf, len, NULL, t, e);
}

int archive_read_test_limited(const void *buf, size_t len, struct archive_limits *lim,
			      struct sig_test *t, struct err *e)
{
	struct archive a;
	const char *base = NULL;
	size_t bl = 0;
	int rc = -1, k = 0;

	if (archive_unpack(buf, len, lim, &a, e))
		return -1;
	/* the folder of the .mme file is the test folder */
	for (int i = 0; i < a.n; i++) {
		size_t l = strlen(a.f[i].path);
		/* any case, as the folder readers take it (10146.MME) */
		if (l > 4 && !strcasecmp(a.f[i].path + l - 4, ".mme")) {
			if (base) {
				err_set(e, ERR_BAD_INPUT, "the archive holds more than one .mme file");
				goto out;
			}
			base = a.f[i].path;
			const char *slash = strrchr(base, '/');
			bl = slash ? (size_t)(slash - base + 1) : 0;
		}
	}
	if (!base) {
		err_set(e, ERR_BAD_INPUT, "the archive holds no .mme file (an ISO-MME test "
			"folder: NAME.mme, Channel/NAME.chn, Channel/NAME.001 ...)");
		goto out;
	}
	struct isomme_file *files = xcalloc((size_t)a.n, sizeof(*files));
	for (int i = 0; i < a.n; i++)
		if (!strncmp(a.f[i].path, base, bl))
			files[k++] = (struct isomme_file){ a.f[i].path + bl, a.f[i].data, a.f[i].len };
	rc = isomme_read_files(files, k, t, e);
	free(files);
out:
	archive_release(&a);
	return rc;
}
