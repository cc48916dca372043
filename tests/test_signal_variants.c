/*
 * The readers on the variants real files take (SPEC 13), at the C level:
 * Windows-1252 text (0x80-0x9f are printable there), the unit spellings
 * of NHTSA and BASt, NHTSA's numeric directions in selectors and
 * discovery, SECM / CRME vehicle locations, file names matched without
 * case in memory, and a channel without 'Time of first sample' (kept at
 * 0 s with a warning).
 */
#include <string.h>
#include "test.h"
#include "../signal/isomme.h"
#include "../signal/select.h"
#include "../signal/text.h"
#include "../signal/units.h"

static void test_cp1252(void)
{
	/* "– “x” €" in Windows-1252: 96 20 93 78 94 20 80; é (e9) as Latin-1 */
	const char in[] = "\x96 \x93x\x94 \x80 \xe9";
	size_t n;
	int nul = 0;
	char *u = text_utf8(in, sizeof(in) - 1, &n, &nul);

	CHECK(u && !strcmp(u, "\xe2\x80\x93 \xe2\x80\x9cx\xe2\x80\x9d \xe2\x82\xac \xc3\xa9"),
	      "cp1252 to UTF-8: '%s'", u ? u : "(null)");
	free(u);
	/* 0x81 is undefined in cp1252: read as ISO-8859-1 (U+0081) */
	u = text_utf8("\x81", 1, &n, &nul);
	CHECK(u && n == 2 && (unsigned char)u[0] == 0xc2 && (unsigned char)u[1] == 0x81, "0x81");
	free(u);
}

static void test_units(void)
{
	static const struct {
		const char *name, *si;
		double f;
	} want[] = {
		{"G", "m/s^2", 9.81}, {"G'S", "m/s^2", 9.81}, {"g's", "m/s^2", 9.81},
		{"m/(s*s)", "m/s^2", 1}, {"N*m", "N*m", 1}, {"Nm", "N*m", 1}, {"MM", "m", 1e-3},
		{"KN", "N", 1e3},
	};
	for (size_t i = 0; i < sizeof(want) / sizeof(*want); i++) {
		const struct unit *u = units_lookup(want[i].name);
		CHECK(u && !strcmp(u->si, want[i].si) && u->factor == want[i].f, "unit '%s'",
		      want[i].name);
	}
	CHECK(!units_lookup("Mm") && !units_lookup("furlong"), "no guesses beyond the table");
}

static struct sig_channel *add(struct sig_test *t, const char *code)
{
	struct sig_channel *c = sig_test_add(t);
	snprintf(c->code, sizeof(c->code), "%s", code);
	return c;
}

static void test_directions(void)
{
	struct sig_test t;
	struct err e;
	int idx[3];

	sig_test_init(&t);
	add(&t, "10SEATLERE00AC2P");
	add(&t, "10SEATLERE00AC1P");
	add(&t, "11HEAD0000H3AC1P");
	add(&t, "11HEAD0000H3AC2P");
	add(&t, "11HEAD0000H3AC3P");
	CHECK(select_direction("10SEATLERE00AC1P") == 'X' && select_direction("1?????????????3?") == 'Z',
	      "1 2 3 are X Y Z");
	CHECK(select_match("10SEATLERE00ACXP", "10SEATLERE00AC1P") &&
	      !select_match("10SEATLERE00ACYP", "10SEATLERE00AC1P"), "a selector's X matches 1");
	CHECK(select_vehicle(&t) == 1, "the seat's X (1) is the vehicle channel, got %d",
	      select_vehicle(&t));
	CHECK(select_head(&t, NULL, idx, &e) == 0 && idx[0] == 2 && idx[1] == 3 && idx[2] == 4,
	      "the head set in numeric directions");
	sig_test_release(&t);
	sig_test_init(&t);
	add(&t, "10CRME000000AC1P");
	add(&t, "10SECMLE0000ACXP");
	CHECK(select_vehicle(&t) == 1, "SECM before CRME");
	sig_test_release(&t);
}

static void test_memory_case(void)
{
	static const char mme[] = "Impact velocity :56\n";
	static const char chn[] = "Number of channels :1\nName of channel 001 :10VEHC000000ACXP\n";
	static const char ch1[] = "Channel code :10VEHC000000ACXP\nUnit :G\nSampling interval :0.001\n0\n-1\n-2\n";
	struct isomme_file f[] = {
		{"10146.MME", mme, sizeof(mme) - 1},
		{"CHANNEL/10146.CHN", chn, sizeof(chn) - 1},
		{"CHANNEL/10146.001", ch1, sizeof(ch1) - 1},
	};
	struct sig_test t;
	struct err e;

	sig_test_init(&t);
	CHECK(isomme_read_files(f, 3, &t, &e) == 0 && t.n_ch == 1 && !strcmp(t.name, "10146"),
	      "upper-case names in memory: %s", e.msg);
	CHECK(t.n_ch == 1 && t.ch[0].values[2] == -2 * 9.81 && t.ch[0].t0_s == 0 &&
	      !t.ch[0].t0_given, "G read, no first time: 0 s");
	CHECK(t.n_warnings == 1 && strstr(t.warnings[0], "10146.001") &&
	      strstr(t.warnings[0], "'Time of first sample' missing"),
	      "one warning naming the file: %s", t.n_warnings ? t.warnings[0] : "(none)");
	sig_test_release(&t);
}

int main(void)
{
	test_cp1252();
	test_units();
	test_directions();
	test_memory_case();
	TEST_MAIN_END();
}
