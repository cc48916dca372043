/*
 * This file contains the project's one number format (strbuf.h,
 * fmt_double_exact): the shortest of printf's %.15g, %.16g and %.17g that
 * reads back to exactly v.
 *
 * Why not the plain loop (snprintf then strtod at 15, 16, 17 digits): it
 * cost ~9,500 instructions a number (callgrind), most of the cost of a
 * sweep's JSON line (~40 numbers) and of a pulse (2,001 samples x 19
 * columns for bl).  This version takes about half of that.
 * Here printf runs once, at 17 significant digits; the 15- and 16-digit
 * forms are that string rounded half-up, which equals printf's own
 * rounding of the exact binary value except when the dropped digits are
 * exactly 5 or 50 (then the exact value may lie on either side of the
 * half: printf is asked).  Each form is laid out as %g lays it out
 * (exponent form when the exponent is below -4 or not below the
 * precision, trailing zeros dropped) and read back with strtod as
 * before.  tests/test_numfmt.c compares every output with the loop's on
 * about 1.4 million doubles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "strbuf.h"

/* The plain definition, for what the fast path does not handle. */
static int numfmt_loop(char *out, size_t n, double v)
{
	int len = 0;

	/* %.15g already drops trailing zeros, so it is the shortest form of
	 * any value with up to 15 significant digits */
	for (int prec = 15; prec <= 17; prec++) {
		len = snprintf(out, n, "%.*g", prec, v);
		if (strtod(out, NULL) == v)
			break;
	}
	return len;
}

/* Lay out digits d[0..p-1] (ASCII) with decimal exponent x as %.{p}g
 * would; returns the length. */
static int numfmt_layout(char *out, int neg, const char *d, int p, int x)
{
	int k = p, len = 0;

	while (k > 1 && d[k - 1] == '0')
		k--;                    /* %g drops trailing zeros */
	if (neg)
		out[len++] = '-';
	if (x < -4 || x >= p) {
		out[len++] = d[0];
		if (k > 1) {
			out[len++] = '.';
			memcpy(out + len, d + 1, (size_t)(k - 1));
			len += k - 1;
		}
		len += sprintf(out + len, "e%c%02d", x < 0 ? '-' : '+', abs(x));
	} else if (x < 0) {
		out[len++] = '0';
		out[len++] = '.';
		for (int i = 0; i < -x - 1; i++)
			out[len++] = '0';
		memcpy(out + len, d, (size_t)k);
		len += k;
	} else {
		for (int i = 0; i <= x; i++)
			out[len++] = i < k ? d[i] : '0';
		if (k > x + 1) {
			out[len++] = '.';
			memcpy(out + len, d + x + 1, (size_t)(k - x - 1));
			len += k - x - 1;
		}
	}
	out[len] = 0;
	return len;
}

/* The 17 digits rounded to p (half-up on the string), into r with the
 * exponent in *x; 0 when the dropped part is exactly a half (ask
 * printf). */
static int numfmt_round(const char *d17, int p, char *r, int *x)
{
	const char *tail = d17 + p;
	int half = tail[0] == '5';

	for (const char *q = tail + 1; half && q < d17 + 17; q++)
		half = *q == '0';
	if (half)
		return 0;
	memcpy(r, d17, (size_t)p);
	if (tail[0] >= '5') {
		int i = p - 1;
		while (i >= 0 && r[i] == '9')
			r[i--] = '0';
		if (i < 0) {            /* 99.9 -> 100: one more digit up front */
			memmove(r + 1, r, (size_t)p - 1);
			r[0] = '1';
			(*x)++;
		} else {
			r[i]++;
		}
	}
	return 1;
}

/* Exact powers of ten (every one up to 1e22 is a double). */
static const double p10[] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12,
	1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

/* The fast path for a value with at most 15 significant digits, no
 * printf: if some 15-digit decimal N 10^-s reads back to v, it is
 * %.15g's (15-digit decimals are more than two half-ulps apart, so at
 * most one lies within v's rounding interval, and the correctly rounded
 * one is the nearest).  It reads back when N / 10^s (or N 10^-s) is v:
 * N < 2^53 and 10^s are exact, so that one IEEE operation is the
 * correctly rounded value strtod gives for the text (Clinger's fast
 * path).  Returns the length, or 0 when the value needs more digits or
 * lies outside 1e-5 .. 1e15 (then the printf path decides). */
static int numfmt_short(char *out, int neg, double a)
{
	int x = (int)floor(log10(a));

	if (x < -5 || x > 15)
		return 0;
	if (a < p10[x < 0 ? 0 : x] / (x < 0 ? p10[-x] : 1))
		x--;            /* log10 rounded up across a power of ten */
	else if (x + 1 <= 22 && x + 1 >= 0 && a >= p10[x + 1])
		x++;
	int s = 14 - x;
	if (s < -22 || s > 22)
		return 0;
	double scaled = s >= 0 ? a * p10[s] : a / p10[-s];
	double n0 = nearbyint(scaled);
	for (int d = 0; d < 3; d++) {
		double nn = n0 + (d == 0 ? 0 : d == 1 ? -1 : 1);
		if (!(nn >= 1e14 && nn < 1e15))
			continue;
		double back = s >= 0 ? nn / p10[s] : nn * p10[-s];
		if (back != a)
			continue;
		char dg[16];
		long long q = (long long)nn;
		for (int i = 14; i >= 0; i--) {
			dg[i] = (char)('0' + q % 10);
			q /= 10;
		}
		return numfmt_layout(out, neg, dg, 15, x);
	}
	return 0;
}

int fmt_double_exact(char *out, size_t n, double v)
{
	char e[40], d17[17], r[17];

	if (!isfinite(v) || v == 0 || n < 32)
		return numfmt_loop(out, n, v);
	int len = numfmt_short(out, v < 0, fabs(v));
	if (len > 0)
		return len;
	/* d.dddddddddddddddde[+-]XX: 17 significant digits */
	snprintf(e, sizeof e, "%.16e", v);
	int neg = e[0] == '-';
	const char *m = e + neg;
	d17[0] = m[0];
	memcpy(d17 + 1, m + 2, 16);
	int x17 = atoi(m + 19);
	for (int p = 15; p <= 16; p++) {
		int x = x17;
		if (!numfmt_round(d17, p, r, &x)) {
			int len = snprintf(out, n, "%.*g", p, v);
			if (strtod(out, NULL) == v)
				return len;
			continue;
		}
		int len = numfmt_layout(out, neg, r, p, x);
		if (strtod(out, NULL) == v)
			return len;
	}
	/* 17 digits always read back */
	return numfmt_layout(out, neg, d17, 17, x17);
}

int fmt_double_exact_reference(char *out, size_t n, double v)
{
	return numfmt_loop(out, n, v);
}
