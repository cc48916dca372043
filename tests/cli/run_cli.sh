#!/usr/bin/env bash
# CLI contract tests: bad input (each a clean exit 2 naming the field, no
# crash, no hang), identical scenario => identical bytes and id, CSV
# header, every model at 35-80 km/h, sweep order and resume.
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

# expect_bad JSON FIELD: exit 2, message on stderr mentions FIELD, stdout empty
expect_bad() {
	local json=$1 field=$2
	printf '%s' "$json" >"$tmp/in.json"
	timeout 20 "$CP" run "$tmp/in.json" >"$tmp/out" 2>"$tmp/err"
	local rc=$?
	if [ $rc -ne 2 ]; then bad "exit $rc (want 2) for: ${json:0:80}"; return; fi
	if ! grep -qF -- "$field" "$tmp/err"; then bad "message does not name '$field' for ${json:0:80}: $(cat "$tmp/err")"; return; fi
	if [ -s "$tmp/out" ]; then bad "stdout not empty for ${json:0:80}"; return; fi
	ok
}

expect_bad '' 'malformed JSON'
expect_bad '{' 'malformed JSON'
expect_bad '[1,2]' 'JSON object'
expect_bad '"bl"' "'[' or '{' expected"
expect_bad '{"speed_kmh":50}' "'model' is required"
expect_bad '{"model":"bl"}' "'speed_kmh' is required"
expect_bad '{"model":"xx","speed_kmh":50}' "unknown model 'xx'"
expect_bad '{"model":7,"speed_kmh":50}' "'model' must be a string"
expect_bad '{"model":"bl","speed_kmh":"50"}' "'speed_kmh' must be a number"
expect_bad '{"model":"bl","speed_kmh":true}' "'speed_kmh' must be a number"
expect_bad '{"model":"bl","speed_kmh":null}' "'speed_kmh' must be a number"
expect_bad '{"model":"bl","speed_kmh":-1}' "'speed_kmh' must be in [0, 120]"
expect_bad '{"model":"bl","speed_kmh":500}' "'speed_kmh' must be in [0, 120]"
expect_bad '{"model":"bl","speed_kmh":NaN}' 'malformed JSON'
expect_bad '{"model":"bl","speed_kmh":1e999}' 'malformed JSON'
expect_bad '{"model":"bl","speed_kmh":50,"speed_kmh":60}' 'malformed JSON'
expect_bad '{"model":"bl","speed_kmh":50,"colour":"red"}' "'colour' is not a scenario field"
expect_bad '{"model":"bl","speed_kmh":50,"design":{"mu1":1}}' "'design.mu1'"
expect_bad '{"model":"eidv","speed_kmh":50,"design":{"alpha":1}}' "'design.alpha'"
expect_bad '{"model":"eidv","speed_kmh":50,"design":{"mu1":11}}' "'design.mu1' must be in [0, 10]"
expect_bad '{"model":"eidv","speed_kmh":50,"design":{"mu1":"2"}}' "'design.mu1' must be a number"
expect_bad '{"model":"eidv","speed_kmh":50,"design":[1,2]}' "'design' must be an object"
expect_bad '{"model":"iv","speed_kmh":50,"design":{"lambda1":-0.1}}' "'design.lambda1' must be in"
expect_bad '{"model":"id","speed_kmh":50,"design":{"alpha":26}}' "'design.alpha' must be in [0, 25]"
expect_bad '{"model":"bl","speed_kmh":50,"params":{"m_v":0}}' "'params.m_v' must be in"
expect_bad '{"model":"bl","speed_kmh":50,"params":{"k_foo":1}}' "'params.k_foo'"
expect_bad '{"model":"bl","speed_kmh":50,"params":{"k_L":-5}}' "'params.k_L' must be in"
expect_bad '{"model":"id","speed_kmh":50,"params":{"s0_int":0.8,"s1_int":0.7}}' "'params.s1_int' must exceed"
expect_bad '{"model":"bl","speed_kmh":50,"vehicle_mass_kg":5}' "'vehicle_mass_kg' must be in"
expect_bad '{"model":"bl","speed_kmh":50,"end_time_s":0}' "'end_time_s' must be in"
expect_bad '{"model":"bl","speed_kmh":50,"end_time_s":100}' "'end_time_s' must be in"
expect_bad '{"model":"bl","speed_kmh":50,"sample_rate_hz":1}' "'sample_rate_hz' must be in"
expect_bad '{"model":"bl","speed_kmh":50,"sample_rate_hz":100000,"end_time_s":2.0}' "samples"
expect_bad '{"model":"bl","speed_kmh":50,"pulse":"yes"}' "'pulse' must be true or false"
expect_bad '{"model":"bl","speed_kmh":50,"target":5}' "'target' must be an object"
expect_bad '{"model":"bl","speed_kmh":50,"target":{"points":[[0,1]]}}' "'target.points'"
expect_bad '{"model":"bl","speed_kmh":50,"target":{"points":[[0.01,1],[0.0,2]]}}' "times must not decrease"
expect_bad '{"model":"bl","speed_kmh":50,"target":{"points":[[0,1],[0.1,2]],"phases_s":[0.05,0.01]}}' "boundaries must increase"
expect_bad '{"model":"bl","speed_kmh":50,"vehicle":{}}' "'vehicle'"
deep=$(printf '%.0s[' $(seq 1 5000))
expect_bad "{\"model\":\"bl\",\"speed_kmh\":50,\"x\":$deep" 'nested deeper'
printf '{"model":"bl","speed_kmh":50,"x":"%s"}' "$(head -c 3000000 /dev/zero | tr '\0' a)" >"$tmp/big.json"
timeout 20 "$CP" run "$tmp/big.json" >/dev/null 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "'x' is not a scenario field" "$tmp/err" && ok || bad "3 MB document: exit $rc"
timeout 20 "$CP" run /nonexistent.json >/dev/null 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "cannot open" "$tmp/err" && ok || bad "missing file: exit $rc"
timeout 20 "$CP" frobnicate >/dev/null 2>&1; [ $? -eq 2 ] && ok || bad "unknown command must exit 2"
timeout 20 "$CP" run --bogus - </dev/null >/dev/null 2>&1; [ $? -eq 2 ] && ok || bad "unknown option must exit 2"
# random bytes must never crash the parser
for i in $(seq 1 20); do
	head -c $((RANDOM % 400 + 1)) /dev/urandom >"$tmp/rnd"
	timeout 20 "$CP" run "$tmp/rnd" >/dev/null 2>&1; rc=$?
	[ $rc -eq 2 ] && ok || bad "random input $i: exit $rc"
done

# identical scenario => identical bytes (but the measured wall time) and id
s='{"model":"eidv","speed_kmh":56,"design":{"mu2":2.5},"pulse":true}'
echo "$s" | "$CP" run - | sed 's/"wall_s":[^,}]*//' >"$tmp/a"
echo "$s" | "$CP" run - | sed 's/"wall_s":[^,}]*//' >"$tmp/b"
cmp -s "$tmp/a" "$tmp/b" && ok || bad "identical scenarios give different bytes"
# the same scenario written differently (integers, key order, defaults spelled out)
id1=$(echo '{"model":"bl","speed_kmh":50}' | "$CP" run - | sed -E 's/^\{"id":"([0-9a-f]{64})".*/\1/')
id2=$(echo '{"speed_kmh":50.0,"vehicle_mass_kg":1500,"model":"bl","params":{"m_v":1500}}' | "$CP" run - | sed -E 's/^\{"id":"([0-9a-f]{64})".*/\1/')
[ ${#id1} -eq 64 ] && [ "$id1" = "$id2" ] && ok || bad "equivalent scenarios have different ids ($id1 / $id2)"
id3=$(echo '{"model":"bl","speed_kmh":50.5}' | "$CP" run - | sed -E 's/^\{"id":"([0-9a-f]{64})".*/\1/')
[ "$id1" != "$id3" ] && ok || bad "different scenarios share an id"
# the canonical scenario of a result re-run gives the same id
echo '{"model":"eidv","speed_kmh":48,"vehicle_mass_kg":1200}' | "$CP" run - >"$tmp/r.json"
/usr/bin/python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["scenario"]))' "$tmp/r.json" >"$tmp/canon.json"
a=$(sed -E 's/^\{"id":"([0-9a-f]{64})".*/\1/' "$tmp/r.json"); b=$("$CP" run "$tmp/canon.json" | sed -E 's/^\{"id":"([0-9a-f]{64})".*/\1/')
[ "$a" = "$b" ] && ok || bad "canonical scenario re-run changes the id"

# --csv: header names every column with its unit, one row per sample
echo '{"model":"bl","speed_kmh":50}' | "$CP" run - --csv >"$tmp/p.csv"
head -1 "$tmp/p.csv" | grep -q '^t_s,vehicle_decel_g,occupant_decel_g,deformation_m' && ok || bad "csv header: $(head -1 "$tmp/p.csv")"
[ "$(wc -l <"$tmp/p.csv")" -eq 2002 ] && ok || bad "csv rows: $(wc -l <"$tmp/p.csv")"

# every model runs at 35-80 km/h with its design factors
for m in bl id iv ed eidv evis; do
	for v in 35 48 56 64 80; do
		echo "{\"model\":\"$m\",\"speed_kmh\":$v}" | "$CP" run - >"$tmp/m.json" 2>"$tmp/err" \
			&& grep -q '"hic15":' "$tmp/m.json" && ok || bad "$m at $v km/h: $(cat "$tmp/err")"
	done
done
"$CP" models | grep -q '"id":"eidv"' && ok || bad "models lists eidv"

# sweep: grid order, one line per point, resume after an interrupt
cat >"$tmp/sw.json" <<'J'
{"model":"eidv","speed_kmh":50,"grid":{"speed_kmh":[40,50,60],"mu2":{"from":1,"to":3,"step":0.5}}}
J
"$CP" sweep "$tmp/sw.json" --workers 2 >"$tmp/all.jsonl" 2>/dev/null
[ "$(wc -l <"$tmp/all.jsonl")" -eq 15 ] && ok || bad "sweep lines: $(wc -l <"$tmp/all.jsonl")"
/usr/bin/python3 - "$tmp/all.jsonl" <<'P' && ok || bad "sweep order"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert [r["index"] for r in rows] == list(range(15))
assert [r["scenario"]["speed_kmh"] for r in rows][:6] == [40]*5 + [50]
# design factors nest under "design", as in every other result (issue 25)
assert [r["scenario"]["design"]["mu2"] for r in rows][:5] == [1, 1.5, 2, 2.5, 3]
assert all("mu2" not in r["scenario"] for r in rows)
P
"$CP" sweep "$tmp/sw.json" --workers 1 | cmp -s - "$tmp/all.jsonl" && ok || bad "sweep output depends on the worker count"
head -n 7 "$tmp/all.jsonl" >"$tmp/part.jsonl"; head -c 40 "$tmp/all.jsonl" | tail -c 40 >/dev/null
sed -n 8p "$tmp/all.jsonl" | head -c 50 >>"$tmp/part.jsonl"   # a torn last line
"$CP" sweep "$tmp/sw.json" -o "$tmp/part.jsonl" --resume 2>"$tmp/err"
cmp -s "$tmp/part.jsonl" "$tmp/all.jsonl" && ok || bad "resumed sweep differs: $(cat "$tmp/err")"
echo '{"model":"eidv","speed_kmh":50,"grid":{"mu9":[1]}}' >"$tmp/bad.json"
"$CP" sweep "$tmp/bad.json" >/dev/null 2>"$tmp/err"; [ $? -eq 2 ] && grep -q "grid.mu9" "$tmp/err" && ok || bad "sweep bad field"
echo '{"model":"eidv","speed_kmh":50,"grid":{"mu2":[1, 20]}}' >"$tmp/bad.json"
"$CP" sweep "$tmp/bad.json" >/dev/null 2>"$tmp/err"; [ $? -eq 2 ] && grep -q "grid.mu2" "$tmp/err" && ok || bad "sweep out-of-range value"
echo '{"model":"eidv","speed_kmh":50,"grid":{"mu2":{"from":0,"to":10,"step":1e-9}}}' >"$tmp/bad.json"
timeout 10 "$CP" sweep "$tmp/bad.json" >/dev/null 2>"$tmp/err"; [ $? -eq 2 ] && ok || bad "sweep huge grid rejected up front"

finish
