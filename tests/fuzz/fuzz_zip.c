/*
 * Fuzz target for the zip reader of signal/archive.c (the upload path of
 * POST /api/v1/tests): every input is read as it is and with the local
 * header's "PK\3\4" at its start (so a mutation never leaves the reader);
 * the entries' declared sizes, offsets and deflate streams are the
 * input's.  The contract is fuzz_archive.h's.  Built as fuzz_tar.c:
 *   make fuzz FUZZ_TARGETS=zip, or tests/fuzz/run_fuzz.sh (corpus_zip).
 */
#include "fuzz_archive.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	size_t n = size < 4 ? 4 : size;
	unsigned char *buf = calloc(1, n);

	fuzz_archive_check(data, size);
	if (size)
		memcpy(buf, data, size);
	memcpy(buf, "PK\3\4", 4);
	fuzz_archive_check(buf, n);
	free(buf);
	return 0;
}
