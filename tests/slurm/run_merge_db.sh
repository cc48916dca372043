#!/usr/bin/env bash
# crashpulse merge --db (issue 15, SPEC 11): shards of a sweep run by
# hand (sweep --shard K/N, no cluster needed) merged into a fresh store;
# a daemon started on that file (127.0.0.1, a free port, stopped here)
# serves the job exactly as if it had run the sweep itself:
#  - GET /api/v1/jobs/{id}: status done, kind sweep, the result summary
#    with the keys and counts of a daemon-run job (wall_s aside);
#  - result.csv and result.jsonl byte for byte those of a daemon that ran
#    the same spec locally; a POST of the spec answers 200 with that job;
#  - shards of the spec as the CLI reads it (a default target per run's
#    speed) are refused; shards of `merge --canonical SPEC` are taken;
#  - the single-writer lock: merge into a file a daemon holds exits 2
#    naming it and changes nothing; a merge of shards that do not match
#    the spec (missing rows) exits 2 and stores nothing.
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
CP=$PWD/$BUILD/crashpulse
D=$PWD/$BUILD/crashpulsed
. tests/lib/suite.sh
need_daemon run_merge_db
start() { start_daemon "$1" "$2" --quiet --workers 2; } # DB LOG
field() { python3 -c 'import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))' "$1" 2>/dev/null; }

# 3 speeds x 5 lambda2 = 15 rows
cat >"$tmp/spec.json" <<'J'
{"model":"eidv","speed_kmh":50,"end_time_s":0.05,"grid":{"speed_kmh":[30,45,60],"lambda2":{"from":0.1,"to":0.3,"step":0.05}}}
J

# the reference: a daemon that ran the sweep itself
start "$tmp/local.db" "$tmp/local.log"
loc=$(curl -s -o /dev/null -D - -H 'Content-Type: application/json' --data-binary @"$tmp/spec.json" \
	"$url/api/v1/sweeps" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p')
for _ in $(seq 300); do
	[ "$(curl -s "$url$loc" | field 'd["status"]')" = done ] && break
	sleep 0.1
done
curl -s "$url$loc" >"$tmp/local_job.json"
curl -s -o "$tmp/local.csv" "$url$loc/result.csv"
curl -s -o "$tmp/local.jsonl" "$url$loc/result.jsonl"
stop_daemon
check '[ "$(field "d[\"status\"]" <"$tmp/local_job.json")" = done ] && [ -s "$tmp/local.csv" ]' \
	"the local daemon's sweep did not finish"

# shards of the spec as written: the CLI picks the default ΔErr target
# per run's speed, a job's canonical problem fixes it, so the rows are not
# the daemon's and merge --db refuses them (the first row of each shard
# is run again from the canonical problem)
for k in 0 1 2 3; do "$CP" sweep "$tmp/spec.json" --shard $k/4 >"$tmp/u$k.jsonl" 2>/dev/null; done
"$CP" merge --db "$tmp/u.db" --spec "$tmp/spec.json" "$tmp/u"[0-3].jsonl 2>"$tmp/u.err"
rc=$?
check '[ $rc -eq 2 ] && grep -q "is not the daemon.s run of the spec" "$tmp/u.err"' \
	"shards of the spec as written: exit $rc, $(cat "$tmp/u.err")"

# shards of the job's canonical problem, merged into a fresh store
"$CP" merge --canonical "$tmp/spec.json" >"$tmp/canon.json"
for k in 0 1 2 3; do "$CP" sweep "$tmp/canon.json" --shard $k/4 >"$tmp/p$k.jsonl" 2>/dev/null; done
"$CP" merge --db "$tmp/merged.db" --spec "$tmp/spec.json" "$tmp/p3.jsonl" "$tmp/p1.jsonl" \
	"$tmp/p0.jsonl" "$tmp/p2.jsonl" 2>"$tmp/merge.err" >"$tmp/merge.out"
rc=$?
check '[ $rc -eq 0 ] && [ ! -s "$tmp/merge.out" ] && grep -q "15 rows stored as job ${loc##*/}" "$tmp/merge.err"' \
	"merge --db (exit $rc): $(cat "$tmp/merge.err")"

start "$tmp/merged.db" "$tmp/merged.log"
curl -s "$url$loc" >"$tmp/merged_job.json"
check '[ "$(field "d[\"status\"], d[\"kind\"], d[\"result\"][\"count\"], d[\"result\"][\"done\"], d[\"result\"][\"failed\"]" <"$tmp/merged_job.json")" = "$(field "d[\"status\"], d[\"kind\"], d[\"result\"][\"count\"], d[\"result\"][\"done\"], d[\"result\"][\"failed\"]" <"$tmp/local_job.json")" ]' \
	"merged job document differs: $(head -c 300 "$tmp/merged_job.json")"
check '[ "$(field "sorted(d[\"result\"])" <"$tmp/merged_job.json")" = "$(field "sorted(d[\"result\"])" <"$tmp/local_job.json")" ] && [ "$(field "d[\"result\"][\"links\"], d[\"result\"][\"fields\"], d[\"problem\"]" <"$tmp/merged_job.json")" = "$(field "d[\"result\"][\"links\"], d[\"result\"][\"fields\"], d[\"problem\"]" <"$tmp/local_job.json")" ]' \
	"merged job's result keys, links, fields or problem differ from a daemon-run job's"
curl -s -o "$tmp/merged.csv" "$url$loc/result.csv"
curl -s -o "$tmp/merged.jsonl" "$url$loc/result.jsonl"
check 'cmp -s "$tmp/local.csv" "$tmp/merged.csv"' "result.csv of the merged job differs from the local daemon's"
check 'cmp -s "$tmp/local.jsonl" "$tmp/merged.jsonl"' "result.jsonl of the merged job differs"
code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Content-Type: application/json' \
	--data-binary @"$tmp/spec.json" "$url/api/v1/sweeps")
check '[ "$code" = 200 ]' "POST of the merged spec answered $code, not 200 with the stored job"

# the lock: the daemon holds merged.db
"$CP" merge --db "$tmp/merged.db" --spec "$tmp/spec.json" "$tmp/p"[0-3].jsonl 2>"$tmp/lock.err"
rc=$?
check '[ $rc -eq 2 ] && grep -q "in use by a running crashpulsed" "$tmp/lock.err"' \
	"merge into a daemon's file: exit $rc, $(cat "$tmp/lock.err")"
stop_daemon

# shards that do not make the spec's grid: refused, nothing stored
"$CP" merge --db "$tmp/bad.db" --spec "$tmp/spec.json" "$tmp/p0.jsonl" "$tmp/p1.jsonl" 2>"$tmp/bad.err"
rc=$?
n=$(sqlite3 "$tmp/bad.db" "select count(*) from jobs" 2>/dev/null || echo 0)
check '[ $rc -eq 2 ] && grep -q "not the shards of" "$tmp/bad.err" && [ "${n:-0}" = 0 ]' \
	"merge of too few shards: exit $rc, jobs stored $n, $(cat "$tmp/bad.err")"
"$CP" merge --db "$tmp/bad.db" "$tmp/p0.jsonl" 2>/dev/null
check '[ $? -eq 2 ]' "--db without --spec must exit 2"

finish
