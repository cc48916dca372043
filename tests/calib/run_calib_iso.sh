#!/usr/bin/env bash
# Calibration maximising the ISO/TS 18571 rating (SPEC 13, a pulse
# target's "objective": "iso18571"): a bl crash with k_L = 130 kN/m,
# exported as an ISO-MME test, fitted from k_L = 60, 90 and 170 kN/m:
# k_L within 0.1 %, the rating reported (corridor, phase, magnitude,
# slope, overall, grade) and above 0.999; an rms target reports the
# rating beside its RMS error; a bad objective and an objective on a
# scalar target are exit 2 naming the field.  Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }

echo '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true,"end_time_s":0.2}' |
	"$B" run - >"$tmp/truth.json" && "$B" export "$tmp/truth.json" --isomme "$tmp/T" && ok || bad "truth"
problem() {  # START OBJECTIVE-JSON
	cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "variables": {"k_L": {"min": 50000, "max": 200000, "start": $1}},
 "cases": [{"speed_kmh": 50, "targets": [{"quantity": "pulse", "test": "$tmp/T", "cfc": 60$2}]}],
 "max_evaluations": 200}
JSON
}
for start in 60000 90000 170000; do
	problem $start ', "objective": "iso18571"'
	"$B" calibrate "$tmp/p.json" --quiet --workers 1 >"$tmp/r.json" 2>"$tmp/err" || bad "calibrate: $(head -c 300 "$tmp/err")"
	python3 - "$tmp/r.json" "$start" <<'PY' && ok || bad "iso18571 fit from $start"
import json, sys
r = json.load(open(sys.argv[1]))
k = r["variables"]["k_L"]
t = r["cases"][0]["residuals"][0]
q = t["iso18571"]
print("calib-iso: from %s, k_L %.8g (true 130000), rating %.6f %s" % (sys.argv[2], k, q["overall"], q["grade"]))
sys.exit(0 if abs(k - 130000) <= 1e-3 * 130000 and t["objective"] == "iso18571" and
         t["iso18571_overall"] == q["overall"] > 0.999 and q["grade"] == "excellent" and
         abs(t["residual"] - (1 - q["overall"])) < 1e-12 else 1)
PY
done
problem 100000 ''
"$B" calibrate "$tmp/p.json" --quiet --workers 1 >"$tmp/r.json" 2>"$tmp/err" &&
	python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['cases'][0]['residuals'][0]; sys.exit(0 if 'rms_error_g' in t and 'objective' not in t and t['iso18571']['overall'] > 0.99 else 1)" "$tmp/r.json" &&
	ok || bad "an rms target reports the rating"
# the problem's own "objective": "iso18571" (SPEC 13): every pulse target
# maximises the rating unless it names its own; the canonical problem
# keeps it (the daemon's id differs from an rms problem's)
cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "objective": "iso18571",
 "variables": {"k_L": {"min": 50000, "max": 200000, "start": 90000}},
 "cases": [{"speed_kmh": 50, "targets": [{"quantity": "pulse", "test": "$tmp/T", "cfc": 60},
                                         {"quantity": "pulse", "test": "$tmp/T", "cfc": 60, "objective": "rms", "weight": 0}]}],
 "max_evaluations": 200}
JSON
"$B" calibrate "$tmp/p.json" --quiet --workers 1 >"$tmp/r.json" 2>"$tmp/err" || bad "top-level calibrate: $(head -c 300 "$tmp/err")"
python3 - "$tmp/r.json" <<'PY' && ok || bad "the problem's objective iso18571"
import json, sys
r = json.load(open(sys.argv[1]))
k = r["variables"]["k_L"]
t, u = r["cases"][0]["residuals"]
print("calib-iso: top-level objective, k_L %.8g (true 130000), rating %.6f" % (k, t["iso18571"]["overall"]))
sys.exit(0 if abs(k - 130000) <= 1e-3 * 130000 and t["objective"] == "iso18571" and
         abs(t["residual"] - (1 - t["iso18571_overall"])) < 1e-12 and
         "objective" not in u and "rms_error_g" in u and "iso18571" in u else 1)
PY
expect_top() {  # OBJECTIVE-JSON TARGET-JSON PATTERN WHAT
	cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "objective": $1, "variables": {"k_L": [50000, 200000]},
 "cases": [{"speed_kmh": 50, "targets": [$2]}]}
JSON
	"$B" calibrate "$tmp/p.json" --quiet >/dev/null 2>"$tmp/err"
	rc=$?
	if [ $rc -eq 2 ] && grep -q "$3" "$tmp/err"; then ok; else bad "$4: exit $rc, $(head -c 200 "$tmp/err")"; fi
}
expect_top '"max"' "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\"}" "'objective' must be \"rms\"" "an unknown top-level objective"
expect_top '3' "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\"}" "'objective' must be a string" "a top-level objective not a string"
expect_top '"iso18571"' '{"quantity": "max_deformation_m", "value": 0.5}' "no target is one" "a top-level iso18571 without a pulse"
expect2() {  # TARGET-JSON PATTERN WHAT
	cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "variables": {"k_L": [50000, 200000]},
 "cases": [{"speed_kmh": 50, "targets": [$1]}]}
JSON
	"$B" calibrate "$tmp/p.json" --quiet >/dev/null 2>"$tmp/err"
	rc=$?
	if [ $rc -eq 2 ] && grep -q "$2" "$tmp/err"; then ok; else bad "$3: exit $rc, $(head -c 200 "$tmp/err")"; fi
}
expect2 "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\", \"objective\": \"max\"}" "targets\[0\].objective' must be" "an unknown objective"
expect2 "{\"quantity\": \"max_deformation_m\", \"value\": 0.5, \"objective\": \"iso18571\"}" "rates a pulse" "iso18571 on a scalar"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
