/*
 * This file contains the CLI's input and output helpers.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "../api/scenario.h"
#include "../common/file.h"
#include "../common/strbuf.h"
#include "../study/testref.h"

char *cli_read_input(const char *path, size_t *len, struct err *e)
{
	const char *why = "";
	FILE *f = strcmp(path, "-") ? file_open_regular(path, &why) : stdin;
	struct strbuf sb = STRBUF_INIT;
	char *out = NULL;

	if (!f) {
		err_set(e, ERR_BAD_INPUT, "cannot open '%s': %s", path, why);
		return NULL;
	}
	strbuf_grow(&sb, 65535);
	for (;;) {
		if (sb.len + 1 >= sb.alloc) {
			if (sb.alloc >= CLI_MAX_INPUT) {
				err_set(e, ERR_BAD_INPUT, "'%s' is larger than %u bytes", path,
					CLI_MAX_INPUT);
				goto out;
			}
			strbuf_grow(&sb, sb.alloc);
		}
		size_t got = fread(sb.buf + sb.len, 1, sb.alloc - sb.len - 1, f);
		strbuf_setlen(&sb, sb.len + got);
		if (got == 0) {
			if (ferror(f)) {
				err_set(e, ERR_BAD_INPUT, "cannot read '%s': %s", path, strerror(errno));
				goto out;
			}
			break;
		}
	}
	out = strbuf_detach(&sb, len);
out:
	strbuf_release(&sb);
	if (f != stdin)
		fclose(f);
	return out;
}

json_t *cli_read_json(const char *path, struct err *e)
{
	size_t len;
	char *text = cli_read_input(path, &len, e);
	if (!text)
		return NULL;
	json_t *j = json_parse_bounded(text, len, JSON_MAX_DEPTH, e);
	free(text);
	return j;
}

static int test_path_load(void *ud, const char *ref, struct sig_test *t, struct err *e)
{
	(void)ud;
	if (testref_is_id(ref))
		return err_set(e, ERR_BAD_INPUT, "test '%s': no store to look the id up in "
			       "(a stored test's id works in the daemon; give a path here)", ref);
	return sig_test_open(ref, t, e);
}

const struct test_source cli_test_source = {NULL, test_path_load, NULL};

int cli_fail(const struct err *e)
{
	if (e->status == ERR_CANCELLED) {       /* Ctrl-C: said, not an error */
		fprintf(stderr, "crashpulse: %s\n", e->msg);
		return EXIT_INTERRUPTED;
	}
	fprintf(stderr, "crashpulse: error: %s\n", e->msg);
	return ERR_IS_CLIENT(e->status) ? EXIT_BAD_INPUT : EXIT_FAIL;
}

void cli_print_json(const json_t *j, int pretty)
{
	char *t = json_dump_exact(j, pretty ? JSON_INDENT(2) : 0);
	fputs(t, stdout);
	fputc('\n', stdout);
	free(t);
}

int cli_cores(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);
	return n > 0 ? (int)n : 1;
}

int cli_parse_workers(const char *arg, int *out)
{
	char *end;
	long w = strtol(arg, &end, 10);

	if (*arg == 0 || *end || w < 1 || w > 64) {
		fprintf(stderr, "crashpulse: error: '--workers' must be in [1, 64], got '%s'\n", arg);
		return -1;
	}
	*out = (int)w;
	return 0;
}

void cli_warn_validity(const struct validity *v)
{
	for (int i = 0; i < v->n; i++)
		fprintf(stderr, "crashpulse: %s: %s: %s\n",
			v->items[i].kind == VALIDITY_INVALID ? "warning (invalid result)"
			: "warning", v->items[i].code, v->items[i].message);
}

int cli_copy_file(const char *path, FILE *out)
{
	char buf[1 << 16];
	size_t n;
	const char *why;
	FILE *f = file_open_regular(path, &why);
	if (!f)
		return -1;
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		if (fwrite(buf, 1, n, out) != n)
			break;
	int bad = ferror(f) || ferror(out);
	fclose(f);
	return bad ? -1 : 0;
}
