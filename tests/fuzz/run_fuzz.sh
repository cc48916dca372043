#!/usr/bin/env bash
# Replays each fuzz target's corpus (tests/fuzz/corpus_NAME) and a bounded,
# seeded set of mutations of it through the target (tests/fuzz/fuzz_NAME.c
# linked with driver.c); the measured-test parsers have their own script
# (run_fuzz_isomme.sh); tar, zip and gzip are the upload path's archives.  `make fuzz` runs the same targets under libFuzzer.
# Ends with "N passed, N failed": one check per target.
set -u
cd "$(dirname "$0")/../.."
p=0 f=0
for t in scenario optimization sweep calibration vehicle route tar zip gzip; do
	if timeout 300 "${BUILD:-build}/tests/fuzz_${t}_driver" "tests/fuzz/corpus_$t" \
		"${FUZZ_ITERATIONS:-20000}" 12345 >/dev/null; then
		echo "ok   fuzz $t"
		p=$((p + 1))
	else
		echo "FAIL fuzz $t (exit $?)"
		f=$((f + 1))
	fi
done
echo "$p passed, $f failed"
[ "$f" -eq 0 ]
