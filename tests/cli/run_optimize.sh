#!/usr/bin/env bash
# crashpulse optimize (issue 4): JSON result, --csv front, exit codes,
# --workers 1 and 2 give the same bytes (wall_s aside), an interrupted run
# resumed with --checkpoint/--resume gives the same bytes as an
# uninterrupted one.  Bounded: small problems, every wait capped.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp

cat >"$tmp/p.json" <<'J'
{"model": "iv", "speed_kmh": 50, "algorithm": "nsga2", "variables": {"mu1": [0.1, 5], "lambda1": [0.1, 0.8]},
 "objectives": ["hic15", "max_deformation_m"], "population": 24, "generations": 30, "seed": 3}
J
timeout 120 "$B" optimize "$tmp/p.json" --workers 1 --quiet >"$tmp/w1.json"
check '[ $? = 0 ]' "optimize exits 0"
timeout 120 "$B" optimize "$tmp/p.json" --workers 2 2>"$tmp/progress" >"$tmp/w2.json"
check '[ "$(nowall "$tmp/w1.json")" = "$(nowall "$tmp/w2.json")" ]' "same bytes on 1 and 2 workers"
check 'grep -q "^optimize: generation" "$tmp/progress"' "progress on stderr"
check '[ "$($PY -c "import json; d=json.load(open(\"$tmp/w1.json\")); print(len(d[\"front\"]) > 3 and d[\"evaluations\"] == 24 * 31 and d[\"hypervolume\"] > 0)")" = True ]' \
	"result has a front, 744 evaluations and a hypervolume"
timeout 120 "$B" optimize - --csv --quiet <"$tmp/p.json" >"$tmp/f.csv"
check 'head -n 1 "$tmp/f.csv" | grep -q "^speed_kmh,lambda1,mu1,hic15,"' "--csv header ($(head -n 1 "$tmp/f.csv" | cut -c1-60))"
check '[ $(($(wc -l <"$tmp/f.csv") - 1)) = "$($PY -c "import json; print(len(json.load(open(\"$tmp/w1.json\"))[\"front\"]))")" ]' \
	"--csv has one row per front point"

echo '{"model": "eidv", "speed_kmh": 50, "objectives": ["hic15"], "variables": {"mu1": [2, 1]}}' |
	timeout 20 "$B" optimize - 2>"$tmp/err" >/dev/null
check '[ $? = 2 ] && grep -q "variables.mu1" "$tmp/err"' "inverted bounds: exit 2 naming variables.mu1"
timeout 20 "$B" optimize "$tmp/missing.json" 2>/dev/null >/dev/null
check '[ $? = 2 ]' "missing file: exit 2"

# interrupt (SIGINT once the checkpoint exists), then resume
sed 's/"generations": 30/"generations": 150/' "$tmp/p.json" >"$tmp/long.json"
timeout 300 "$B" optimize "$tmp/long.json" --workers 2 --quiet >"$tmp/full.json"
"$B" optimize "$tmp/long.json" --workers 2 --quiet --checkpoint "$tmp/ck" >/dev/null 2>"$tmp/int.err" &
p=$!
for _ in $(seq 300); do [ -s "$tmp/ck" ] && break; sleep 0.02; done
sleep 0.3
kill -INT $p
wait $p
rc=$?
check '[ $rc = 1 ] || [ $rc = 0 ]' "interrupted run exits 1 (or 0 if it had finished): $rc"
timeout 300 "$B" optimize "$tmp/long.json" --workers 1 --quiet --checkpoint "$tmp/ck" --resume >"$tmp/res.json"
check '[ $? = 0 ] && [ "$(nowall "$tmp/full.json")" = "$(nowall "$tmp/res.json")" ]' \
	"resumed run gives the same bytes as an uninterrupted one"
finish
