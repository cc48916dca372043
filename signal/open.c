/*
 * This file contains the one entry point that reads a test from a path of
 * any of the forms SPEC 9 names (sig.h: sig_test_open): an ISO-MME
 * folder, a .mme file or a .csv file.
 */
#include <string.h>
#include <strings.h>
#include "sig.h"
#include "../common/file.h"
#include "isomme.h"
#include "csvtest.h"

static int ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), m = strlen(suffix);
	return n >= m && !strcasecmp(s + n - m, suffix);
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
	return err_set(e, ERR_BAD_INPUT,
		       "'%s': not an ISO-MME folder, a .mme file or a .csv file", path);
}
