#!/usr/bin/env bash
# Surrogate studies from the command line (SPEC 10): `crashpulse doe`
# prints exactly design, responses, d_efficiency and fit; a surrogate
# `crashpulse optimize` killed with SIGKILL after its first checkpoint and
# resumed with --resume gives the same bytes (wall_s aside) as an
# uninterrupted run.  Bounded: every wait capped.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp

cat >"$tmp/p.json" <<'J'
{"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56,
 "variables": {"lambda2": [0.09, 0.11], "mu2": [2.75, 4.12], "lambda1": [0.27, 0.33], "mu1": [1.8, 2.2]},
 "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
 "surrogate": {"design": {"type": "d-optimal", "points": 30, "seed": 1}, "surface": "quadratic"}}
J
timeout 120 "$B" doe "$tmp/p.json" --workers 2 2>"$tmp/progress" >"$tmp/doe.json"
check '[ $? = 0 ]' "doe exits 0"
check '[ "$($PY -c "import json; print(\",\".join(sorted(json.load(open(\"$tmp/doe.json\")))))")" = "d_efficiency,design,fit,responses" ]' \
	"doe prints design, responses, d_efficiency, fit only"
check 'grep -q "^doe: .* points" "$tmp/progress"' "doe progress on stderr"
echo '{"model": "eidv", "speed_kmh": 50, "objectives": ["hic15"], "variables": {"mu1": [1, 2]}, "surrogate": {"surface": "cubic"}}' |
	timeout 20 "$B" doe - 2>"$tmp/err" >/dev/null
check '[ $? = 2 ] && grep -q "surrogate.surface" "$tmp/err"' "bad surface: exit 2 naming surrogate.surface"

# a design long enough to be killed in the middle (120 points, one worker)
sed 's/"type": "d-optimal", "points": 30/"type": "latin-hypercube", "points": 120/; s/"quadratic"/"linear"/' \
	"$tmp/p.json" >"$tmp/long.json"
timeout 300 "$B" optimize "$tmp/long.json" --workers 1 --quiet >"$tmp/full.json"
check '[ $? = 0 ]' "long surrogate run exits 0"
"$B" optimize "$tmp/long.json" --workers 1 --quiet --checkpoint "$tmp/ck.json" >/dev/null &
pid=$!
for _ in $(seq 1 300); do [ -s "$tmp/ck.json" ] && break; sleep 0.05; done
sleep 0.3
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
check '[ -s "$tmp/ck.json" ]' "a checkpoint before the kill"
timeout 300 "$B" optimize "$tmp/long.json" --workers 1 --quiet --checkpoint "$tmp/ck.json" --resume >"$tmp/resumed.json"
check '[ $? = 0 ]' "resumed run exits 0"
check '[ "$(nowall "$tmp/full.json")" = "$(nowall "$tmp/resumed.json")" ]' "resumed after kill -9 = uninterrupted"

# export: a run result's add-ons as LS-DYNA cards (parsed back in
# tests/test_lsdyna.c)
echo '{"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56}' | timeout 20 "$B" run - >"$tmp/run.json"
timeout 20 "$B" export "$tmp/run.json" --lsdyna "$tmp/out.k"
check '[ $? = 0 ] && [ "$(head -n 1 "$tmp/out.k")" = "*KEYWORD" ] && [ "$(tail -n 1 "$tmp/out.k")" = "*END" ]' "export --lsdyna writes a keyword file"
check '[ "$(grep -c "^\*ELEMENT_DISCRETE" "$tmp/out.k")" = 2 ] && grep -q "UNITS: kg, m, s, N" "$tmp/out.k"' "two add-ons, units stated"
echo '{"model": "bl", "speed_kmh": 50}' | timeout 20 "$B" export - --lsdyna "$tmp/bl.k" 2>/dev/null
check '[ $? = 2 ]' "export of a model without add-ons: exit 2"

finish
