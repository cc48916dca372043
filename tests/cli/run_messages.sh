#!/usr/bin/env bash
# Numbers in messages (issue 20 item 8): a user-given number that is far
# out of range is printed at 6 significant digits (counts in test files
# at up to 10, exact for the counts tests name), never as the ~300-digit
# expansion %.0f gives: a sweep step of 1e-300 (CLI exit 2, daemon 413),
# an ISO-MME channel announcing 1e300 samples.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
D=${BUILD:-build}/crashpulsed
PY=/usr/bin/python3
. tests/lib/suite.sh
need_daemon run_messages

echo '{"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": {"from": 10, "to": 60, "step": 1e-300}}}' >"$tmp/sw.json"
timeout 60 "$B" sweep "$tmp/sw.json" >"$tmp/out" 2>"$tmp/err"
rc=$?
check '[ $rc = 2 ]' "sweep step 1e-300: exit 2 ($rc)"
check 'grep -q "has 5e+301 values" "$tmp/err"' "sweep step 1e-300: the count at 6 digits ($(head -c 200 "$tmp/err"))"
check '[ "$(wc -c <"$tmp/err")" -lt 200 ]' "sweep step 1e-300: a short message ($(wc -c <"$tmp/err") bytes)"

if start_daemon "$tmp/m.db" "$tmp/d.log" --quiet; then
	st=$(curl -s -o "$tmp/resp" -w '%{http_code}' -H 'Content-Type: application/json' \
		--data-binary @"$tmp/sw.json" "$url/api/v1/sweeps")
	check '[ "$st" = 413 ]' "daemon: sweep step 1e-300 -> 413 ($st)"
	check '$PY -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(not (\"5e+301\" in d[\"detail\"] and len(d[\"detail\"]) < 200))" "$tmp/resp"' \
		"daemon: the 413 detail prints 5e+301 ($(head -c 240 "$tmp/resp"))"
else
	bad "the daemon did not start: $(tail -n 3 "$tmp/d.log")"
fi

# an ISO-MME channel announcing 1e300 samples
$PY tests/signal/gen_test.py "$tmp/T1"
sed -i 's/^Number of samples .*/Number of samples           :1e300/' "$tmp/T1/Channel/T1.001"
timeout 60 "$B" analyze "$tmp/T1" >"$tmp/out" 2>"$tmp/err"
rc=$?
check '[ $rc = 2 ] && grep -q "'"'"'Number of samples'"'"' 1e+300 is more than" "$tmp/err"' \
	"isomme: 1e300 samples refused at 6+ digits ($rc $(head -c 200 "$tmp/err"))"

stop_daemon
finish
