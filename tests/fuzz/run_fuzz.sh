#!/usr/bin/env bash
# Replays the fuzz corpus and a bounded, seeded set of mutations through
# every input parser (tests/fuzz/fuzz_scenario.c).  `make fuzz` runs the
# same target under libFuzzer for longer.
set -u
cd "$(dirname "$0")/../.."
exec timeout 300 "${BUILD:-build}"/tests/fuzz_driver tests/fuzz/corpus "${FUZZ_ITERATIONS:-50000}" 12345
