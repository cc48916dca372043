/*
 * Fuzz target for the tar reader of signal/archive.c (the upload path of
 * POST /api/v1/tests): every input is read as it is and, with "ustar" at
 * byte 257 (so a mutation never leaves the reader), as a tar.  The
 * contract is fuzz_archive.h's.  Built two ways, as fuzz_scenario.c:
 *   make fuzz FUZZ_TARGETS=tar  clang -fsanitize=fuzzer,address
 *   make test                   tests/fuzz/run_fuzz.sh: driver.c replays
 *                               tests/fuzz/corpus_tar and seeded mutations.
 */
#include "fuzz_archive.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	size_t n = size < 512 ? 512 : size;
	unsigned char *buf = calloc(1, n);

	fuzz_archive_check(data, size);
	if (size)
		memcpy(buf, data, size);
	memcpy(buf + 257, "ustar", 5);
	fuzz_archive_check(buf, n);
	free(buf);
	return 0;
}
