#!/usr/bin/env bash
# The examples of docs/surrogate.md for issue 23 from the command line:
# the sequential kamal_eidv study ends (exit 0) with a feasible verified
# design where the single stage exits 3; the robustness example on eidv
# answers the documented shape (metrics, probabilities with intervals
# holding p, sobol) with the documented figures (P(HIC15 > 35) 0.048,
# the mass driving the crush); a robustness problem with a zero spread
# exits 2 naming the field; `crashpulse doe` with "surface": "auto" says
# which surface each response got.  Bounded: every wait capped.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp

timeout 120 "$B" optimize docs/examples/sequential_kamal_eidv.json --workers 2 >"$tmp/seq.json" 2>/dev/null
check '[ $? = 0 ]' "sequential kamal_eidv exits 0"
check '$PY -c "import json,sys; r=json.load(open(\"$tmp/seq.json\")); sys.exit(not (r[\"strategy\"] == \"sequential\" and r[\"best\"][\"feasible\"] and len(r[\"iterations\"]) >= 2 and r[\"stop\"].startswith(\"converged\")))"' \
	"sequential: a feasible verified best after >= 2 iterations, converged"
sed 's/"sequential"/"surrogate"/' docs/examples/sequential_kamal_eidv.json >"$tmp/single.json"
timeout 120 "$B" optimize "$tmp/single.json" --workers 2 >/dev/null 2>&1
check '[ $? = 3 ]' "the same single-stage study: exit 3 (no feasible design)"

timeout 120 "$B" robustness docs/examples/robustness_eidv.json --workers 2 >"$tmp/rob.json" 2>"$tmp/rob.err"
check '[ $? = 0 ]' "robustness example exits 0"
check 'grep -q "^robustness: .*evaluations" "$tmp/rob.err"' "robustness progress on stderr"
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/rob.json\"))
h = r[\"metrics\"][\"hic15\"]; p = r[\"probabilities\"][0]; s = r[\"sobol\"][\"max_deformation_m\"]
ok = (set(h) == {\"mean\", \"std\", \"quantiles\"} and p[\"ci95\"][0] <= p[\"p\"] <= p[\"ci95\"][1]
      and abs(p[\"p\"] - 0.048) < 0.005 and s[\"vehicle_mass_kg\"][\"first\"] > s[\"speed_kmh\"][\"first\"]
      and r[\"evaluations\"] == 4096 and r[\"failed\"] == 0)
sys.exit(not ok)"' "robustness example: documented shape and figures"

echo '{"model": "eidv", "speed_kmh": 56, "uncertainty": {"speed_kmh": {"normal": [56, 0]}}}' |
	timeout 20 "$B" robustness - >/dev/null 2>"$tmp/err"
check '[ $? = 2 ] && grep -q "uncertainty.speed_kmh" "$tmp/err"' "zero spread: exit 2 naming uncertainty.speed_kmh"

cat >"$tmp/auto.json" <<'J'
{"model": "eidv", "speed_kmh": 56, "objectives": ["hic15"], "algorithm": "sqp",
 "variables": {"lambda1": [0.1, 0.3], "mu1": [0.1, 2], "lambda2": [0.1, 0.3], "mu2": [0.1, 5]},
 "surrogate": {"design": {"type": "d-optimal", "points": 30, "seed": 1}, "surface": "auto"}}
J
timeout 60 "$B" doe "$tmp/auto.json" --workers 2 >"$tmp/auto.out" 2>/dev/null
check '[ "$($PY -c "import json; print(json.load(open(\"$tmp/auto.out\"))[\"fit\"][\"hic15\"][\"surface\"])")" = kriging ]' \
	"doe with auto: hic15 gets kriging over the wide box"
finish
