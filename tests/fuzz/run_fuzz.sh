#!/usr/bin/env bash
# Replays each fuzz target's corpus (tests/fuzz/corpus_NAME) and a bounded,
# seeded set of mutations of it through the target (tests/fuzz/fuzz_NAME.c
# linked with driver.c); the measured-test parsers have their own script
# (run_fuzz_isomme.sh); tar, zip and gzip are the upload path's archives.  `make fuzz` runs the same targets under libFuzzer.
# Ends with "N passed, N failed": one check per target.
set -u
cd "$(dirname "$0")/../.."
SUITE_VERBOSE=1
. tests/lib/suite.sh
for t in scenario optimization sweep calibration vehicle route tar zip gzip; do
	timeout 300 "${BUILD:-build}/tests/fuzz_${t}_driver" "tests/fuzz/corpus_$t" \
		"${FUZZ_ITERATIONS:-20000}" 12345 >/dev/null
	rc=$?
	[ $rc -eq 0 ] && ok "fuzz $t" || bad "fuzz $t (exit $rc)"
done
finish
