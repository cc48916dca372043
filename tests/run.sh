#!/usr/bin/env bash
# Runs every test program (build/tests/test_*) and every test script
# (tests/*/run_*.sh), or the ones named as arguments (make check: the C
# unit tests and the CLI suites), adds up their "N passed, N failed" lines
# and ends with the total.  Exits non-zero on any failure.
set -u
BUILD=${BUILD:-build}
cd "$(dirname "$0")/.."
total_p=0 total_f=0 bad=0
log=$(mktemp)
[ $# -gt 0 ] || set -- "$BUILD"/tests/test_* tests/*/run_*.sh
for t in "$@"; do
	[ -x "$t" ] || continue
	case "$t" in *.d|*.o) continue ;; esac
	name=${t#"$BUILD"/tests/}
	start=$(date +%s%N)
	# under the sanitizers: the C programs and the CLI/fuzz scripts (the
	# daemon, browser, streamed-sweep and cluster suites run once, in the
	# normal build: a 200k-run sweep under ASan outlasts its time box)
	if [ "${ASAN:-0}" = 1 ]; then
		case "$t" in tests/api/*|tests/web/*|tests/sweep/*|tests/slurm/*|tests/docs/*|tests/clients/*) continue ;; esac
	fi
	BUILD="$BUILD" timeout 900 "$t" >"$log" 2>&1
	rc=$?
	line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)
	p=$(echo "$line" | sed -nE 's/^([0-9]+) passed.*/\1/p')
	f=$(echo "$line" | sed -nE 's/.* ([0-9]+) failed.*/\1/p')
	p=${p:-0} f=${f:-0}
	if [ $rc -ne 0 ] && [ "$f" = 0 ]; then f=1; fi
	total_p=$((total_p + p)); total_f=$((total_f + f))
	dur=$(( ($(date +%s%N) - start) / 1000000 ))
	if [ $rc -ne 0 ] || [ "$f" != 0 ]; then
		bad=1
		echo "FAIL $name (exit $rc, $p passed, $f failed, ${dur} ms)"
		grep -E 'FAIL|error|ERROR|Assert|Sanitizer' "$log" | head -n 40
	else
		echo "ok   $name ($p passed, ${dur} ms)"
	fi
done
rm -f "$log"
echo "$total_p passed, $total_f failed"
exit $bad
