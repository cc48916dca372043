/*
 * test.h - a tiny test harness: each tests/test_*.c is its own program.
 *
 *   CHECK(cond, fmt, ...)            one assertion
 *   CHECK_NEAR(a, b, rel, what)      |a - b| <= rel |b|, prints both
 *   TEST_MAIN() ends with "N passed, N failed" and exits non-zero on any
 *   failure; tests/run.sh adds the programs' counts up.
 */
#ifndef CRASHPULSE_TEST_H
#define CRASHPULSE_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int test_passed, test_failed;

#define CHECK(cond, ...)                                                    \
	do {                                                                \
		if (cond) {                                                 \
			test_passed++;                                      \
		} else {                                                    \
			test_failed++;                                      \
			fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);\
			fprintf(stderr, __VA_ARGS__);                       \
			fputc('\n', stderr);                                \
		}                                                           \
	} while (0)

#define CHECK_NEAR(a, b, rel, what)                                         \
	do {                                                                \
		double a_ = (a), b_ = (b);                                  \
		CHECK(fabs(a_ - b_) <= (rel) * fabs(b_) && isfinite(a_),    \
		      "%s: got %.6g, want %.6g within %.3g%% (off %.3g%%)", \
		      (what), a_, b_, 100.0 * (rel),                         \
		      b_ != 0 ? 100.0 * (a_ - b_) / b_ : 0.0);               \
	} while (0)

#define TEST_MAIN_END()                                                     \
	do {                                                                \
		printf("%d passed, %d failed\n", test_passed, test_failed); \
		return test_failed ? 1 : 0;                                 \
	} while (0)

#endif
