/*
 * This file contains the one entry point that reads a test from a path of
 * any of the forms SPEC 9 and 13 name (sig.h: sig_test_open): an ISO-MME
 * folder, a .mme file, a .csv file, or a .zip, .tar or .tar.gz archive of
 * a folder.
 */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zlib.h>
#include "sig.h"
#include "../common/file.h"
#include "archive.h"
#include "isomme.h"
#include "csvtest.h"

static int ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), m = strlen(suffix);
	return n >= m && !strcasecmp(s + n - m, suffix);
}

/* The gzip stream buf[0..len) inflated, at most SIG_MAX_BYTES: malloc'd,
 * length in *out_len; NULL with e. */
static char *gunzip(const char *buf, size_t len, const char *shown, size_t *out_len,
		    struct err *e)
{
	z_stream z;
	size_t cap = len * 4 + 4096, n = 0;
	char *out;
	int rc = Z_OK;

	memset(&z, 0, sizeof(z));
	if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) {
		err_set(e, ERR_INTERNAL, "%s: zlib cannot start", shown);
		return NULL;
	}
	if (cap > SIG_MAX_BYTES + 1)
		cap = SIG_MAX_BYTES + 1;
	out = xmalloc(cap);
	z.next_in = (unsigned char *)buf;
	z.avail_in = (uInt)len;
	while (rc != Z_STREAM_END) {
		if (n == cap) {
			if (cap > SIG_MAX_BYTES) {
				inflateEnd(&z);
				free(out);
				err_set(e, ERR_TOO_LARGE, "%s: unpacks to more than the %u bytes a test may hold",
					shown, SIG_MAX_BYTES);
				return NULL;
			}
			cap = cap * 2 > SIG_MAX_BYTES + 1 ? SIG_MAX_BYTES + 1 : cap * 2;
			out = xrealloc(out, cap);
		}
		z.next_out = (unsigned char *)out + n;
		z.avail_out = (uInt)(cap - n);
		rc = inflate(&z, Z_NO_FLUSH);
		n = cap - z.avail_out;
		if (rc != Z_OK && rc != Z_STREAM_END && !(rc == Z_BUF_ERROR && n == cap)) {
			inflateEnd(&z);
			free(out);
			err_set(e, ERR_BAD_INPUT, "%s: not a gzip stream (%s)", shown,
				z.msg ? z.msg : "truncated");
			return NULL;
		}
	}
	inflateEnd(&z);
	*out_len = n;
	return out;
}

/* As archive_read_test (signal/archive.h), the .mme file's name matched
 * without case as the folder readers match it (10146.MME). */
static int read_unpacked(const char *buf, size_t len, const char *shown, struct sig_test *t,
			 struct err *e)
{
	struct archive a;
	struct isomme_file *files;
	const char *base = NULL;
	size_t bl = 0;
	int rc = -1, k = 0;

	if (archive_unpack(buf, len, &a, e))
		return -1;
	for (int i = 0; i < a.n; i++) {
		size_t l = strlen(a.f[i].path);
		if (l > 4 && !strcasecmp(a.f[i].path + l - 4, ".mme")) {
			const char *slash = strrchr(a.f[i].path, '/');
			if (base) {
				err_set(e, ERR_BAD_INPUT, "%s: the archive holds more than one .mme file", shown);
				goto out;
			}
			base = a.f[i].path;
			bl = slash ? (size_t)(slash - base + 1) : 0;
		}
	}
	if (!base) {
		err_set(e, ERR_BAD_INPUT, "%s: the archive holds no .mme file (an ISO-MME test folder: NAME.mme, Channel/NAME.chn, Channel/NAME.001 ...)",
			shown);
		goto out;
	}
	files = xcalloc((size_t)a.n, sizeof(*files));
	for (int i = 0; i < a.n; i++)
		if (!strncmp(a.f[i].path, base, bl))
			files[k++] = (struct isomme_file){a.f[i].path + bl, a.f[i].data, a.f[i].len};
	rc = isomme_read_files(files, k, t, e);
	free(files);
out:
	archive_release(&a);
	return rc;
}

/* A test packed as .zip, .tar, .tar.gz or .tgz (the daemon's readers,
 * signal/archive.h), named after the archive. */
static int open_archive(const char *path, int gz, struct sig_test *t, struct err *e)
{
	const char *slash = strrchr(path, '/'), *shown = slash ? slash + 1 : path;
	size_t len, ulen;
	char *buf = sig_read_file(path, shown, SIG_MAX_BYTES, &len, e), *raw;
	int rc;

	if (!buf)
		return -1;
	if (gz) {
		raw = gunzip(buf, len, shown, &ulen, e);
		free(buf);
		if (!raw)
			return -1;
		buf = raw;
		len = ulen;
	}
	if (archive_kind(buf, len) == ARCHIVE_NONE) {
		free(buf);
		return err_set(e, ERR_BAD_INPUT, "%s: not a tar or zip archive", shown);
	}
	rc = read_unpacked(buf, len, shown, t, e);
	free(buf);
	return rc;
}

int sig_test_open(const char *path, struct sig_test *t, struct err *e)
{
	const char *why = "";
	int kind = file_kind(path, &why);

	if (kind < 0)
		return err_set(e, ERR_BAD_INPUT, "'%s': %s", path, why);
	if (kind == 'd')
		return isomme_read_dir(path, t, e);
	if (ends_with(path, ".mme"))
		return isomme_read_mme(path, t, e);
	if (ends_with(path, ".csv"))
		return csvtest_read(path, t, e);
	if (ends_with(path, ".zip") || ends_with(path, ".tar"))
		return open_archive(path, 0, t, e);
	if (ends_with(path, ".tar.gz") || ends_with(path, ".tgz"))
		return open_archive(path, 1, t, e);
	return err_set(e, ERR_BAD_INPUT,
		       "'%s': not an ISO-MME folder, a .mme file or a .csv file (nor a .zip, .tar or .tar.gz archive)",
		       path);
}
