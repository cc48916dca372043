/*
 * Fuzz target for the gzip'd tar reader of signal/archive.c (the upload
 * path of POST /api/v1/tests): every input is read as a gzip stream (its
 * first three bytes made 1f 8b 08, so a mutation never leaves the
 * reader), and, compressed here with zlib, as the tar inside a valid gzip
 * stream: the inflation and the tar behind it are both reached.  The
 * contract is fuzz_archive.h's.  Built as fuzz_tar.c:
 *   make fuzz FUZZ_TARGETS=gzip, or tests/fuzz/run_fuzz.sh (corpus_gzip).
 */
#include <zlib.h>
#include "fuzz_archive.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* data gzip'd (one member); NULL if zlib refuses. */
static unsigned char *gzip_of(const uint8_t *data, size_t size, size_t *out_len)
{
	z_stream z;
	size_t cap = deflateBound(NULL, size) + 64;
	unsigned char *out = malloc(cap);

	memset(&z, 0, sizeof z);
	if (deflateInit2(&z, 1, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
		free(out);
		return NULL;
	}
	z.next_in = (unsigned char *)data;
	z.avail_in = (uInt)size;
	z.next_out = out;
	z.avail_out = (uInt)cap;
	int rc = deflate(&z, Z_FINISH);
	*out_len = cap - z.avail_out;
	deflateEnd(&z);
	if (rc != Z_STREAM_END) {
		free(out);
		return NULL;
	}
	return out;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	size_t n = size < 10 ? 10 : size, gl;
	unsigned char *buf = calloc(1, n), *gz;

	if (size)
		memcpy(buf, data, size);
	buf[0] = 0x1f;
	buf[1] = 0x8b;
	buf[2] = 8;
	fuzz_archive_check(buf, n);
	free(buf);
	/* the input as the tar of a well-formed gzip stream */
	n = size < 512 ? 512 : size;
	buf = calloc(1, n);
	if (size)
		memcpy(buf, data, size);
	memcpy(buf + 257, "ustar", 5);
	if ((gz = gzip_of(buf, n, &gl))) {
		fuzz_archive_check(gz, gl);
		free(gz);
	}
	free(buf);
	return 0;
}
