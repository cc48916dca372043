#!/usr/bin/env bash
# crashpulse merge validates every row (issue 20 item 8): shards of a
# job's canonical problem merge into a store; a forged id (a row edited to
# another scenario's id, or a made-up one), a "NaN" string metric, a null
# metric and a swept value changed under its id are each refused with
# exit 2, a message naming the file, the line and the field, and nothing
# stored; the "NaN" string and a malformed id are refused by a plain
# merge to JSON Lines too.
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cat >"$tmp/spec.json" <<'J'
{"model":"bl","speed_kmh":50,"end_time_s":0.05,"grid":{"speed_kmh":[30,40,50,60]}}
J
"$CP" merge --canonical "$tmp/spec.json" >"$tmp/canon.json"
for k in 0 1; do "$CP" sweep "$tmp/canon.json" --shard $k/2 >"$tmp/p$k.jsonl" 2>/dev/null; done
"$CP" merge --db "$tmp/ok.db" --spec "$tmp/spec.json" "$tmp/p0.jsonl" "$tmp/p1.jsonl" 2>"$tmp/ok.err"
check '[ $? = 0 ] && grep -q "4 rows stored" "$tmp/ok.err"' "good shards merge ($(cat "$tmp/ok.err"))"

# edit LINE of shard 1 (its second row: index 3) with a Python expression on row r
forge() {
	$PY - "$tmp/p1.jsonl" "$tmp/f1.jsonl" "$1" <<'P'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
r = rows[1]
exec(sys.argv[3])
with open(sys.argv[2], "w") as f:
    for x in rows:
        f.write(json.dumps(x, separators=(",", ":")) + "\n")
P
}
# refused MODE EXPECT WHAT: merge with shard 1 forged, exit 2 and EXPECT in the message
refused() {
	local db="$tmp/f$RANDOM.db"
	if [ "$1" = db ]; then
		"$CP" merge --db "$db" --spec "$tmp/spec.json" "$tmp/p0.jsonl" "$tmp/f1.jsonl" >/dev/null 2>"$tmp/f.err"
	else
		"$CP" merge "$tmp/p0.jsonl" "$tmp/f1.jsonl" >/dev/null 2>"$tmp/f.err"
	fi
	local rc=$? want=$2
	check '[ $rc = 2 ] && grep -qF -- "$want" "$tmp/f.err" && grep -qF "f1.jsonl'"'"' line 2 (index 3)" "$tmp/f.err"' \
		"$3: exit 2 naming the row and '$2' (exit $rc: $(cat "$tmp/f.err"))"
	if [ "$1" = db ]; then
		check '[ ! -s "$db" ] || [ "$($PY -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute(\"select count(*) from jobs\").fetchone()[0])" "$db")" = 0 ]' \
			"$3: nothing stored"
	fi
}

forge 'r["id"] = rows[0]["id"]'
refused db "'id' is not the id of the spec's scenario" "an id taken from another row"
forge 'r["id"] = "0" * 64'
refused db "'id' is not the id of the spec's scenario" "a made-up id"
forge 'r["id"] = "not-an-id"'
refused plain "'id' must be the run's id" "a malformed id (plain merge)"
forge 'r["metrics"]["hic15"] = "NaN"'
refused db "'metrics.hic15' must be a number, got a string" "a \"NaN\" string metric"
refused plain "'metrics.hic15' must be a number, got a string" "a \"NaN\" string metric (plain merge)"
forge 'r["metrics"]["energy_j"]["initial"] = None'
refused db "'metrics.energy_j.initial' must be a number, got null" "a null nested metric"
forge 'r["scenario"]["speed_kmh"] = 65.0'
refused db "'scenario.speed_kmh' is not the spec's value" "a swept value changed under its id"

# a design-factor axis: its value is under the line's "design" (issue
# 25), and merge finds it there; a forged one is still refused
cat >"$tmp/dspec.json" <<'J'
{"model":"eidv","speed_kmh":50,"end_time_s":0.1,"grid":{"mu2":[0.5,1,1.5,2]}}
J
"$CP" merge --canonical "$tmp/dspec.json" >"$tmp/dcanon.json"
for k in 0 1; do "$CP" sweep "$tmp/dcanon.json" --shard $k/2 >"$tmp/d$k.jsonl" 2>/dev/null; done
"$CP" merge --db "$tmp/d.db" --spec "$tmp/dspec.json" "$tmp/d0.jsonl" "$tmp/d1.jsonl" 2>"$tmp/d.err"
drc=$?
check '[ $drc = 0 ] && grep -q "4 rows stored" "$tmp/d.err" && grep -q "\"design\":{\"mu2\":" "$tmp/d0.jsonl"' "design-factor shards merge ($(cat "$tmp/d.err"))"
sed '1s/"mu2":0.5/"mu2":0.75/' "$tmp/d0.jsonl" >"$tmp/df0.jsonl"
"$CP" merge --db "$tmp/df.db" --spec "$tmp/dspec.json" "$tmp/df0.jsonl" "$tmp/d1.jsonl" >/dev/null 2>"$tmp/df.err"
drc=$?
check '[ $drc = 2 ] && grep -q "row 0" "$tmp/df.err"' "a forged design value is refused ($(cat "$tmp/df.err"))"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
