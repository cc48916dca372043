/*
 * This file contains channel selection by code pattern and the discovery
 * rules for the vehicle and head channels of a test (SPEC 9).
 */
#include <ctype.h>
#include <string.h>
#include "select.h"

enum { POS_LOC = 2, POS_DIM = 12, POS_DIR = 14 };

int select_check(const char *sel, const char *what, struct err *e)
{
	size_t n = strlen(sel);

	for (size_t i = 0; i < n; i++)
		if (!isalnum((unsigned char)sel[i]) && sel[i] != '?')
			n = 0;
	if (n != SIG_CODE_LEN)
		return err_set(e, ERR_BAD_INPUT, "'%s' must be a 16-character channel code ('?' for any one), got '%.40s'",
			       what, sel);
	return 0;
}

char select_direction(const char *code)
{
	char d = (char)toupper((unsigned char)code[POS_DIR]);

	return d == '1' ? 'X' : d == '2' ? 'Y' : d == '3' ? 'Z' : d;
}

int select_match(const char *sel, const char *code)
{
	for (int i = 0; i < SIG_CODE_LEN; i++) {
		if (sel[i] == '?')
			continue;
		if (i == POS_DIR ? select_direction(sel) != select_direction(code)
				 : toupper((unsigned char)sel[i]) != toupper((unsigned char)code[i]))
			return 0;
	}
	return 1;
}

int select_one(const struct sig_test *t, const char *sel, const char *what,
	       struct err *e)
{
	int found = -1, n = 0;

	if (select_check(sel, what, e))
		return -1;
	for (int i = 0; i < t->n_ch; i++)
		if (select_match(sel, t->ch[i].code) && !n++)
			found = i;
	if (n == 0)
		return err_set(e, ERR_BAD_INPUT, "'%s' %s matches no channel of the test", what, sel);
	if (n > 1)
		return err_set(e, ERR_BAD_INPUT, "'%s' %s matches %d channels, give one", what, sel, n);
	return found;
}

static int is(const char *code, int pos, const char *s)
{
	return !strncmp(code + pos, s, strlen(s));
}

int select_vehicle(const struct sig_test *t)
{
	static const char *const locations[] = {"VEHC", "SEAT", "SILL", "BPIL", "TUNL", "FLOR",
						"SECM", "CRME", NULL};

	for (int l = 0; locations[l]; l++) {
		int best = -1;
		for (int i = 0; i < t->n_ch; i++) {
			const char *c = t->ch[i].code;
			if (!is(c, POS_LOC, locations[l]) || !is(c, POS_DIM, "AC") ||
			    select_direction(c) != 'X')
				continue;
			if (best < 0 || (c[0] == '1' && t->ch[best].code[0] != '1'))
				best = i;
		}
		if (best >= 0)
			return best;
	}
	return -1;
}

/* The channel whose code is code but for direction dir (X, Y, Z, or
 * NHTSA's 1, 2, 3), or -1. */
static int sibling(const struct sig_test *t, const char *code, char dir)
{
	for (int i = 0; i < t->n_ch; i++)
		if (!strncmp(t->ch[i].code, code, POS_DIR) &&
		    !strcmp(t->ch[i].code + POS_DIR + 1, code + POS_DIR + 1) &&
		    select_direction(t->ch[i].code) == dir)
			return i;
	return -1;
}

static int head_auto(const struct sig_test *t, int idx[3])
{
	for (int i = 0; i < t->n_ch; i++) {
		const char *c = t->ch[i].code;
		if (!is(c, POS_LOC, "HEAD") || !is(c, POS_DIM, "AC") || select_direction(c) != 'X')
			continue;
		idx[0] = i;
		idx[1] = sibling(t, c, 'Y');
		idx[2] = sibling(t, c, 'Z');
		if (idx[1] >= 0 && idx[2] >= 0)
			return 0;
	}
	return 1;
}

int select_head(const struct sig_test *t, const char *sel, int idx[3],
		struct err *e)
{
	static const char axes[] = "XYZ";
	int count[3] = {0, 0, 0}, n = 0;

	if (!sel)
		return head_auto(t, idx);
	if (select_check(sel, "--head", e))
		return -1;
	for (int i = 0; i < t->n_ch; i++) {
		const char *axis;
		if (!select_match(sel, t->ch[i].code))
			continue;
		n++;
		axis = strchr(axes, select_direction(t->ch[i].code));
		if (axis && *axis) {
			idx[axis - axes] = i;
			count[axis - axes]++;
		}
	}
	if (n != 3 || count[0] != 1 || count[1] != 1 || count[2] != 1)
		return err_set(e, ERR_BAD_INPUT, "'--head' %s must match one X, one Y and one Z channel, matches %d channels",
			       sel, n);
	return 0;
}
