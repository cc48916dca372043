/*
 * The number format (common/numfmt.c) against its definition: for every
 * double tried, fmt_double_exact writes exactly the bytes of the plain
 * loop (the shortest of %.15g, %.16g, %.17g that reads back): half a million
 * random bit patterns (seeded), as many results of decimal arithmetic (where
 * 15 and 16 digits win and double rounding hides), rounding carries
 * (9.99...), both exponent-form boundaries, subnormals, the
 * non-finite values, and short decimals (1 to 15 digits, the path that
 * needs no printf) with their neighbours.
 */
#include <stdint.h>
#include <string.h>
#include "test.h"
#include "../common/strbuf.h"

static long mismatches;

static void same(double v)
{
	char a[64], b[64];
	int la = fmt_double_exact(a, sizeof a, v);
	int lb = fmt_double_exact_reference(b, sizeof b, v);

	if (la != lb || strcmp(a, b) != 0) {
		if (mismatches++ < 10)
			CHECK(0, "%a: fast '%s' (%d), reference '%s' (%d)", v, a, la, b, lb);
	}
}

static double from_bits(uint64_t u)
{
	double v;
	memcpy(&v, &u, sizeof v);
	return v;
}

int main(void)
{
	uint64_t s = 0x9e3779b97f4a7c15u;
	long tried = 0;

	for (int i = 0; i < 500000; i++, tried++) {
		s ^= s << 13;
		s ^= s >> 7;
		s ^= s << 17;
		same(from_bits(s));
	}
	/* decimals: k / 10^j and k * 10^j, their neighbours */
	for (int j = -30; j <= 30; j++)
		for (int k = 1; k < 20000; k += 7, tried += 3) {
			double v = k * pow(10, j);
			same(v);
			same(nextafter(v, INFINITY));
			same(-nextafter(v, 0));
		}
	/* near the layout boundaries and the carries */
	const double edge[] = {
		1e-5, 9.9999999999999991e-5, 1e-4, 1.0000000000000001e-4, 1e15,
		999999999999999.9, 1e16, 9999999999999998, 1e17, 1e21, 0.1, 0.2,
		0.3, 1.0 / 3, 2.0 / 3, 9.9999999999999999, 99.999999999999999,
		0.99999999999999989, 123456789012345678.0, 5e-324, 2.2250738585072009e-308,
		2.2250738585072014e-308, 1.7976931348623157e308, 0.5, 1.5, 2.5,
		1200, 1199.9999999999998, 56, 0.001, 9.80665,
	};
	for (size_t i = 0; i < sizeof edge / sizeof *edge; i++, tried += 2) {
		same(edge[i]);
		same(-edge[i]);
	}
	for (int i = 0; i < 500000; i++, tried++) {
		/* values with 15-17 meaningful digits from arithmetic */
		s ^= s << 13;
		s ^= s >> 7;
		s ^= s << 17;
		double v = (double)(s % 1000000007u) / 1000.0 * pow(10, (int)(s >> 58) - 32);
		same(v);
	}
	/* the short path (at most 15 digits, 1e-6 .. 1e16: numfmt_short):
	 * decimals of 1 to 15 random digits read with strtod, as a
	 * canonical scenario's parameters are, and their neighbours, which
	 * need 16 or 17 digits and so must leave the short path */
	for (int i = 0; i < 300000; i++, tried += 3) {
		char txt[48];
		s ^= s << 13;
		s ^= s >> 7;
		s ^= s << 17;
		int digits = 1 + (int)(s % 15), ex = (int)((s >> 8) % 24) - 7;
		long long m = (long long)((s >> 16) % 1000000000000000ull);
		while (m >= 1 && m >= (long long)pow(10, digits))
			m /= 10;
		snprintf(txt, sizeof txt, "%s%llde%d", s >> 63 ? "-" : "", m + 1, ex - digits);
		double v = strtod(txt, NULL);
		same(v);
		same(nextafter(v, INFINITY));
		same(nextafter(v, -INFINITY));
	}
	same(0.0);
	same(-0.0);
	same(INFINITY);
	same(-INFINITY);
	same(NAN);
	CHECK(mismatches == 0, "%ld of %ld doubles formatted unlike the definition",
	      mismatches, tried);
	TEST_MAIN_END();
}
