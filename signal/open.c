/*
 * This file contains the one entry point that reads a test from a path of
 * any of the forms SPEC 9 and 13 name (sig.h: sig_test_open): an ISO-MME
 * folder, a .mme file, a .csv file, or a .zip, .tar or .tar.gz archive of
 * a folder.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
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

/* A test packed as .zip, .tar, .tar.gz or .tgz: the daemon's readers
 * (signal/archive.h, which knows a gzip'd tar from its bytes and bounds
 * what it unpacks). */
static int open_archive(const char *path, struct sig_test *t, struct err *e)
{
	const char *slash = strrchr(path, '/'), *shown = slash ? slash + 1 : path;
	size_t len;
	char *buf = sig_read_file(path, shown, SIG_MAX_BYTES, &len, e);
	int rc;

	if (!buf)
		return -1;
	if (archive_kind(buf, len) == ARCHIVE_NONE) {
		free(buf);
		return err_set(e, ERR_BAD_INPUT, "%s: not a tar, gzip'd tar or zip archive", shown);
	}
	rc = archive_read_test(buf, len, t, e);
	if (rc) {
		/* name the archive before what went wrong inside it */
		char msg[sizeof(e->msg)];
		snprintf(msg, sizeof(msg), "%s", e->msg);
		err_set(e, e->status, "%s: %.*s", shown, (int)(sizeof(msg) - 64), msg);
	}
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
	if (ends_with(path, ".zip") || ends_with(path, ".tar") || ends_with(path, ".tar.gz") ||
	    ends_with(path, ".tgz"))
		return open_archive(path, t, e);
	return err_set(e, ERR_BAD_INPUT,
		       "'%s': not an ISO-MME folder, a .mme file or a .csv file (nor a .zip, .tar or .tar.gz archive)",
		       path);
}
