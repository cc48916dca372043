#!/usr/bin/env bash
# Optimisation jobs over real HTTP (issue 4): build/crashpulsed on a free
# loopback port with a temporary database, driven with curl.
#  - POST /api/v1/optimizations -> 202 + Location; poll to done; result
#    holds a non-dominated front, hypervolume, evaluations;
#  - the same problem again (keys in another order) -> 200 with the stored
#    result at once;
#  - DELETE a running job -> cancelled;
#  - kill -9 mid-job, restart on the same database: the job resumes or
#    fails, never stays queued/running, and the finished job's result is
#    still there;
#  - bad problems -> 4xx application/problem+json naming the field.
# Every wait is bounded; the daemon is stopped at the end.
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
D=$BUILD/crashpulsed
. tests/lib/suite.sh

need_daemon run_jobs

start() { start_daemon "$tmp/jobs.db" "$tmp/log" --quiet --workers 2 --job-workers 1; }

# post BODY -> $code, $loc, $ctype, body in $tmp/resp
post() {
	local h
	h=$(curl -s -o "$tmp/resp" -D - -H 'Content-Type: application/json' \
		--max-time 30 --data-binary "$1" "$url/api/v1/optimizations")
	code=$(echo "$h" | sed -nE 's|^HTTP/[0-9.]+ ([0-9]+).*|\1|p' | tail -n 1)
	loc=$(echo "$h" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p')
	ctype=$(echo "$h" | sed -nE 's|^[Cc]ontent-[Tt]ype: ([^;[:space:]]+).*|\1|p')
}

jq_py() { /usr/bin/python3 -c "import json,sys; d=json.load(open('$1')); print($2)" 2>/dev/null; }

# poll LOCATION SECONDS STATUS-REGEX -> $status (last seen)
poll() {
	local end=$((SECONDS + $2))
	status=
	while [ $SECONDS -lt $end ]; do
		curl -s --max-time 10 -o "$tmp/job" "$url$1"
		status=$(jq_py "$tmp/job" "d['status']")
		[[ "$status" =~ $3 ]] && return 0
		sleep 0.2
	done
	return 1
}

if ! start; then
	echo "run_jobs: daemon did not start"; cat "$tmp/log"
	echo "0 passed, 1 failed"
	exit 1
fi

P1='{"model": "iv", "speed_kmh": 50, "algorithm": "nsga2", "variables": {"mu1": [0.1, 5], "lambda1": [0.1, 0.8]}, "objectives": ["hic15", "max_deformation_m"], "population": 12, "generations": 6, "seed": 4}'
P1b='{"seed": 4, "generations": 6, "population": 12, "objectives": ["hic15", "max_deformation_m"], "variables": {"lambda1": [0.1, 0.8], "mu1": [0.1, 5]}, "algorithm": "nsga2", "speed_kmh": 50, "model": "iv"}'

post "$P1"
check '[ "$code" = 202 ]' "POST optimisation: status $code, want 202"
check '[[ "$loc" =~ ^/api/v1/jobs/[0-9a-f]{64}$ ]]' "Location '$loc'"
job1=$loc
poll "$job1" 60 '^(done|failed|cancelled)$'
check '[ "$status" = done ]' "job 1 ended '$status' (want done): $(head -c 300 "$tmp/job")"
check '[ "$(jq_py "$tmp/job" "len(d[\"result\"][\"front\"]) > 0 and d[\"result\"][\"hypervolume\"] > 0 and d[\"result\"][\"evaluations\"] == 12 * 7")" = True ]' \
	"job 1 result has a front, hypervolume and 84 evaluations"
check '[ "$(jq_py "$tmp/job" "all(not (b[\"metrics\"][\"hic15\"] <= a[\"metrics\"][\"hic15\"] and b[\"metrics\"][\"max_deformation_m\"] <= a[\"metrics\"][\"max_deformation_m\"] and a != b) for a in d[\"result\"][\"front\"] for b in d[\"result\"][\"front\"])")" = True ]' \
	"job 1 front non-dominated"
cp "$tmp/job" "$tmp/job1.json"
# the front as CSV: a header with the design factors and metrics, one row per point
curl -s --max-time 10 "$url$job1/result.csv" >"$tmp/front.csv"
nfront=$(jq_py "$tmp/job1.json" "len(d[\"result\"][\"front\"])")
check '[ "$(head -1 "$tmp/front.csv" | grep -c "hic15")" = 1 ] && [ "$(($(wc -l <"$tmp/front.csv") - 1))" = "$nfront" ]' \
	"result.csv of the front: header and $nfront rows ($(head -c 200 "$tmp/front.csv"))"
# single-objective optima per speed as CSV: one row per speed
post '{"model":"iv","speed_kmh":50,"algorithm":"sqp","variables":{"mu1":[0.1,5],"lambda1":[0.1,0.8]},"objectives":["hic15"],"starts":2,"max_iterations":8,"speeds_kmh":[40,50],"end_time_s":0.12,"sample_rate_hz":5000}'
poll "$loc" 60 '^(done|failed|cancelled)$'
curl -s --max-time 10 "$url$loc/result.csv" >"$tmp/speeds.csv"
check '[ "$status" = done ] && head -1 "$tmp/speeds.csv" | grep -q "^speed_kmh,lambda1,mu1,hic15" && [ "$(wc -l <"$tmp/speeds.csv")" = 3 ]' \
	"result.csv of per-speed optima: $(head -c 200 "$tmp/speeds.csv")"

post "$P1b"
check '[ "$code" = 200 ]' "same problem re-POSTed: status $code, want 200 (cached)"
check '[ "$loc" = "$job1" ]' "cached re-POST Location '$loc' = '$job1'"
check '[ "$(jq_py "$tmp/resp" "d[\"status\"] == \"done\" and d[\"result\"][\"hypervolume\"]")" = "$(jq_py "$tmp/job1.json" "d[\"result\"][\"hypervolume\"]")" ]' \
	"cached re-POST returns the stored result"

# cancel: a long job, DELETE once it runs
P2='{"model": "eidv", "speed_kmh": 50, "algorithm": "nsga2", "variables": {"lambda1": [0.1, 0.3], "lambda2": [0.1, 0.3], "mu1": [0.1, 2], "mu2": [0.1, 5]}, "objectives": ["hic15", "max_deformation_m"], "population": 100, "generations": 400, "seed": 9}'
post "$P2"
check '[ "$code" = 202 ]' "POST long job: $code"
job2=$loc
poll "$job2" 30 '^running$'
check '[ "$status" = running ]' "long job running ('$status')"
dc=$(curl -s -o /dev/null -w '%{http_code}' --max-time 10 -X DELETE "$url$job2")
check '[[ "$dc" =~ ^20[02]$ ]]' "DELETE: $dc"
poll "$job2" 30 '^(cancelled|failed|done)$'
check '[ "$status" = cancelled ]' "cancelled job status '$status'"

# kill -9 mid-job, restart on the same database
P3='{"model": "iv", "speed_kmh": 60, "algorithm": "nsga2", "variables": {"mu1": [0.1, 5], "lambda1": [0.1, 0.8]}, "objectives": ["hic15", "max_deformation_m"], "population": 40, "generations": 60, "seed": 2}'
post "$P3"
check '[ "$code" = 202 ]' "POST job 3: $code"
job3=$loc
end=$((SECONDS + 60)) gen=0
while [ $SECONDS -lt $end ]; do
	curl -s --max-time 10 -o "$tmp/job" "$url$job3"
	gen=$(jq_py "$tmp/job" "(d.get('progress') or {}).get('generation', 0)")
	[ "${gen:-0}" -ge 3 ] 2>/dev/null && break
	sleep 0.2
done
check '[ "${gen:-0}" -ge 3 ]' "job 3 reached generation 3 before the kill (got '$gen')"
stop_daemon KILL
if start; then ok; else bad "daemon restarts on the same database: $(cat "$tmp/log")"; fi
poll "$job3" 120 '^(done|failed|cancelled)$'
check '[[ "$status" =~ ^(done|failed)$ ]]' "killed job 3 ends done or failed after the restart, not '$status'"
if [ "$status" = done ]; then
	check '[ "$(jq_py "$tmp/job" "d[\"result\"][\"evaluations\"] == 40 * 61")" = True ]' \
		"resumed job 3 counts 40 x 61 evaluations"
fi
curl -s --max-time 10 -o "$tmp/job" "$url$job1"
check '[ "$(jq_py "$tmp/job" "d[\"status\"] == \"done\" and d[\"result\"][\"hypervolume\"]")" = "$(jq_py "$tmp/job1.json" "d[\"result\"][\"hypervolume\"]")" ]' \
	"finished job 1 still there after kill -9"

# bad problems: 4xx problem+json naming the field
B='"model": "eidv", "speed_kmh": 50, "objectives": ["hic15", "max_deformation_m"]'
bad_case() { # BODY STATUS-REGEX FIELD
	want_code=$2 want_field=$3
	post "$1"
	check '[[ "$code" =~ $want_code ]] && [ "$ctype" = application/problem+json ] && grep -q "\"field\":\"$want_field" "$tmp/resp"' \
		"bad problem $1: $code $ctype ($(head -c 200 "$tmp/resp")), want $want_code naming $want_field"
}
bad_case "{$B, \"variables\": {\"mu9\": [0, 1]}}" '^4(00|22)$' 'variables.mu9'
bad_case "{$B, \"variables\": {\"mu1\": [1, 1]}}" '^4(00|22)$' 'variables.mu1'
bad_case "{$B, \"variables\": {\"mu1\": [2, 1]}}" '^4(00|22)$' 'variables.mu1'
bad_case "{\"model\": \"eidv\", \"speed_kmh\": 50, \"objectives\": [\"hic99\"], \"variables\": {\"mu1\": [0.1, 2]}}" '^4(00|22)$' 'objectives'
bad_case "{$B, \"variables\": {\"mu1\": [0.1, 2]}, \"population\": 0}" '^4(00|22)$' 'population'
bad_case "{$B, \"variables\": {\"mu1\": [0.1, 2]}, \"population\": 100000, \"generations\": 100000}" '^413$' '\(generations\|budget\)'

curl -s -o /dev/null --max-time 5 "$url/healthz"
stop_daemon
finish
