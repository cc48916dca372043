#!/usr/bin/env bash
# Streamed sweep results (issue 10 items 4 and 8) over real HTTP:
# build/crashpulsed on a free loopback port with a temporary database.
#  - a 199,984-point bl sweep (end_time_s 0.001, step 0.0006 km/h, the
#    issue's case) runs with bounded memory: peak RSS (VmHWM from
#    /proc/PID/status) under RSS_BOUND_KB.  The bound: the engine holds at
#    most 4096 encoded lines (~1 kB each) plus one batch of 1000, SQLite a
#    few MB of page cache per connection; the issue measured 1.6 GB before;
#  - kill -9 half-way, restart: the job resumes from its checkpoint (not
#    from zero) and ends with every index 0..N-1 exactly once, in order;
#  - GET of the job document is small (< 16 kB) and fast (< 1 s; it took
#    31 s and 202 MB before);
#  - result.jsonl (200 MB) and result.csv stream with the daemon's RSS
#    still under the bound, two downloads at once; ?offset=&limit= pages;
#  - a small sweep's result.jsonl is byte-identical to `crashpulse sweep`.
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
D=$BUILD/crashpulsed
CP=$BUILD/crashpulse
RSS_BOUND_KB=150000
. tests/lib/suite.sh

need_daemon run_sweep_stream

start() { start_daemon "$tmp/s.db" "$tmp/log" --quiet --workers 2 --job-workers 1; }

hwm() { sed -nE 's/^VmHWM:[[:space:]]+([0-9]+) kB/\1/p' "/proc/$pid/status" 2>/dev/null || echo 0; }
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@" 2>/dev/null; }

start || { bad "daemon did not start: $(cat "$tmp/log")"; finish; }
spec='{"model":"bl","speed_kmh":50,"end_time_s":0.001,"grid":{"speed_kmh":{"from":0,"to":119.99,"step":0.0006}}}'
loc=$(curl -s -o "$tmp/post" -D - -H 'Content-Type: application/json' --data-binary "$spec" \
	"$url/api/v1/sweeps" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p')
check '[ -n "$loc" ]' "POST 200k sweep gave no Location: $(cat "$tmp/post")"
loc=${loc:-/api/v1/jobs/x}

# run to about a third, then kill -9
peak=0 done_before=0
for _ in $(seq 1200); do
	curl -s -o "$tmp/job" "$url$loc"
	done_before=$(field "$tmp/job" 'd["progress"]["done"] if d.get("progress") else 0')
	h=$(hwm); [ "$h" -gt "$peak" ] && peak=$h
	[ "${done_before:-0}" -ge 60000 ] && break
	sleep 0.1
done
stop_daemon KILL
check '[ "${done_before:-0}" -ge 60000 ]' "sweep did not reach 60000 runs before the kill ($done_before)"
start || bad "restart failed"
# the lowest progress the restarted process reports in its first 2 s
# (it writes progress every second): from zero it would be near 0
for _ in $(seq 50); do
	grep -q "resumed from its checkpoint" "$tmp/log" && break
	sleep 0.1
done
resumed_at=$done_before
for _ in $(seq 20); do
	curl -s -o "$tmp/job" "$url$loc"
	d=$(field "$tmp/job" 'd["progress"]["done"] if d.get("progress") else 0')
	[ "${d:-0}" -lt "$resumed_at" ] && resumed_at=${d:-0}
	sleep 0.1
done
check 'grep -q "resumed from its checkpoint" "$tmp/log"' "the killed sweep did not resume from its checkpoint: $(tail -n 3 "$tmp/log")"
check '[ "${resumed_at:-0}" -ge 30000 ]' "resumed sweep restarted near zero (progress $resumed_at, $done_before before the kill)"
status=
t_end=$(( $(date +%s) + 240 ))
while [ "$(date +%s)" -lt $t_end ]; do
	curl -s -o "$tmp/job" "$url$loc"
	status=$(field "$tmp/job" 'd["status"]')
	h=$(hwm); [ "$h" -gt "$peak" ] && peak=$h
	[ "$status" = done ] || [ "$status" = failed ] && break
	sleep 0.2
done
check '[ "$status" = done ]' "200k sweep ended '$status': $(head -c 400 "$tmp/job")"
echo "200k sweep: peak RSS while running ${peak} kB (bound $RSS_BOUND_KB kB), killed at $done_before, resumed at $resumed_at"
check '[ "$peak" -gt 0 ] && [ "$peak" -lt $RSS_BOUND_KB ]' "peak RSS $peak kB while running (bound $RSS_BOUND_KB kB)"

# the job document: a summary, small and fast
read -r t size code < <(curl -s -o "$tmp/job" -w '%{time_total} %{size_download} %{http_code}\n' "$url$loc")
echo "GET job document: ${size} bytes in ${t} s"
check '[ "$code" = 200 ] && [ "$size" -lt 16384 ]' "job document is $size bytes (bound 16384)"
check 'python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 1.0 else 1)" "$t"' "GET job document took $t s (bound 1 s)"
check '[ "$(field "$tmp/job" "d[\"result\"][\"count\"], d[\"result\"][\"done\"], d[\"result\"][\"failed\"]")" = "(199984, 199984, 0)" ]' \
	"summary counts: $(field "$tmp/job" 'd["result"]')"
check '[ "$(field "$tmp/job" "d[\"result\"][\"links\"][\"jsonl\"]")" = "$loc/result.jsonl" ]' "summary links"

# the rows, streamed: two downloads at once, RSS bounded
t0=$(date +%s%N)
curl -s -o "$tmp/a.jsonl" "$url$loc/result.jsonl" & c1=$!
curl -s -o "$tmp/b.jsonl" "$url$loc/result.jsonl" & c2=$!
while kill -0 $c1 2>/dev/null || kill -0 $c2 2>/dev/null; do
	h=$(hwm); [ "$h" -gt "$peak" ] && peak=$h
	sleep 0.1
done
wait $c1 $c2
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
echo "two concurrent GETs of result.jsonl ($(stat -c %s "$tmp/a.jsonl") bytes each): ${ms} ms, peak RSS ${peak} kB"
check 'cmp -s "$tmp/a.jsonl" "$tmp/b.jsonl"' "two concurrent downloads differ"
check '[ "$peak" -lt $RSS_BOUND_KB ]' "peak RSS $peak kB after streaming (bound $RSS_BOUND_KB kB)"
python3 - "$tmp/a.jsonl" <<'P' && ok || bad "result.jsonl is not the indices 0..199983 once each in order"
import json, sys
n = 0
for line in open(sys.argv[1]):
    j = json.loads(line)
    assert j["index"] == n and "hic15" in j["metrics"], (n, line[:80])
    n += 1
assert n == 199984, n
P
curl -s -o "$tmp/page" "$url$loc/result.jsonl?offset=199980&limit=10"
check '[ "$(wc -l <"$tmp/page")" -eq 4 ] && head -n 1 "$tmp/page" | grep -q "\"index\":199980,"' "offset/limit page: $(head -c 200 "$tmp/page")"
check 'tail -n 4 "$tmp/a.jsonl" | cmp -s - "$tmp/page"' "a page differs from the same lines of the whole"
code=$(curl -s -o /dev/null -w '%{http_code}' "$url$loc/result.jsonl?limit=-1")
check '[ "$code" = 400 ]' "limit=-1 -> $code, not 400"
code=$(curl -s -o /dev/null -w '%{http_code}' "$url$loc/result.jsonl?page=2")
check '[ "$code" = 400 ]' "unknown query key -> $code, not 400"
t0=$(date +%s%N)
curl -s -o "$tmp/a.csv" "$url$loc/result.csv?offset=100000&limit=20000"
echo "GET result.csv?limit=20000: $(( ($(date +%s%N) - t0) / 1000000 )) ms"
check '[ "$(wc -l <"$tmp/a.csv")" -eq 20001 ] && head -n 1 "$tmp/a.csv" | grep -q "^id,index,metrics\." && sed -n 2p "$tmp/a.csv" | grep -q "^\"[0-9a-f]*\",100000,"' \
	"result.csv: $(wc -l <"$tmp/a.csv") lines, header $(head -c 60 "$tmp/a.csv")"
h=$(hwm)
check '[ "$h" -lt $RSS_BOUND_KB ]' "peak RSS $h kB after the CSV (bound $RSS_BOUND_KB kB)"

# a small sweep: the job's rows are the CLI's lines, byte for byte
# (the speed is not swept: the daemon's canonical spec fixes the base
# scenario's target corridor, which the CLI picks per speed)
small='{"model":"eidv","speed_kmh":50,"end_time_s":0.05,"grid":{"mu1":[1,2,3],"lambda2":{"from":0.1,"to":0.3,"step":0.05}}}'
echo "$small" >"$tmp/small.json"
"$CP" sweep "$tmp/small.json" --workers 2 >"$tmp/cli.jsonl" 2>/dev/null
loc2=$(curl -s -o /dev/null -D - -H 'Content-Type: application/json' --data-binary "$small" \
	"$url/api/v1/sweeps" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p')
for _ in $(seq 300); do
	curl -s -o "$tmp/job2" "$url${loc2:-/x}"
	[ "$(field "$tmp/job2" 'd["status"]')" = done ] && break
	sleep 0.1
done
curl -s -o "$tmp/job.jsonl" "$url${loc2:-/x}/result.jsonl"
check '[ -s "$tmp/cli.jsonl" ] && cmp -s "$tmp/cli.jsonl" "$tmp/job.jsonl"' "job rows differ from crashpulse sweep"

finish
