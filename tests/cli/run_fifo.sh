#!/usr/bin/env bash
# Files a user names on the command line are regular files or nothing
# (issue 20 item 2): a FIFO or a device given to merge, sweep -o, sweep
# --resume or merge -o is refused at once (exit 2, the reason said), never
# opened blocking.  Each command within 2 s.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

mkfifo "$tmp/fifo"
echo '{"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": {"from": 40, "to": 50, "step": 10}}}' >"$tmp/sw.json"
"$B" sweep "$tmp/sw.json" -o "$tmp/ok.jsonl" 2>/dev/null

# fast_refused WHAT CMD...: exit 2 within 2 s, the reason said (a FIFO
# with no reader fails its non-blocking open with ENXIO at once)
fast_refused() {
	local what=$1 t0 ms rc
	shift
	t0=$(date +%s%N)
	timeout 10 "$@" >"$tmp/out" 2>"$tmp/err"
	rc=$?
	ms=$(( ($(date +%s%N) - t0) / 1000000 ))
	check '[ $rc = 2 ] && [ $ms -lt 2000 ] && grep -qE "not a regular file|No such device" "$tmp/err"' \
		"$what: exit 2 within 2 s, said ($rc in $ms ms: $(head -c 200 "$tmp/err"))"
}
fast_refused "merge of a FIFO" "$B" merge "$tmp/fifo"
fast_refused "merge of /dev/zero" "$B" merge /dev/zero
fast_refused "merge -o a FIFO" "$B" merge -o "$tmp/fifo" "$tmp/ok.jsonl"
fast_refused "sweep -o a FIFO" "$B" sweep "$tmp/sw.json" -o "$tmp/fifo"
fast_refused "sweep -o /dev/full" "$B" sweep "$tmp/sw.json" -o /dev/full
fast_refused "sweep --resume a FIFO" "$B" sweep "$tmp/sw.json" -o "$tmp/fifo" --resume
# and a regular file still works
"$B" merge -o "$tmp/m.jsonl" "$tmp/ok.jsonl" 2>"$tmp/err"
check '[ $? = 0 ] && cmp -s "$tmp/m.jsonl" "$tmp/ok.jsonl"' "merge of a regular file still works ($(head -c 200 "$tmp/err"))"
finish
