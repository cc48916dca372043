#!/usr/bin/env bash
# A test's dynamic crush is the vehicle's whole travel into the barrier
# (SPEC 13): calibrating eidv (a bumper in front of the structure) to the
# crush of a test made from its own run (k_L = 130 kN/m, exported with
# `crashpulse export --isomme`) fits max_vehicle_travel_m, and recovers
# k_L from 100 kN/m within 5 % -- the crush's double integral of the CFC
# 180 pulse is within 0.2 % of the travel, and eidv's travel moves only
# 1 % for 25 % of k_L.  Compared with max_deformation_m (0.35 m, the
# structure alone, against a 0.75 m crush) the fit would end at a bound.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }

echo '{"model":"eidv","speed_kmh":56,"params":{"k_L":130000},"pulse":true,"end_time_s":0.2}' |
	"$B" run - >"$tmp/truth.json" && "$B" export "$tmp/truth.json" --isomme "$tmp/T" && ok || bad "truth"
cat >"$tmp/p.json" <<JSON
{"model": "eidv", "speed_kmh": 56, "variables": {"k_L": {"min": 50000, "max": 200000, "start": 100000}},
 "cases": [{"speed_kmh": 56, "targets": [{"quantity": "dynamic_crush_m", "test": "$tmp/T"}]}],
 "max_evaluations": 200}
JSON
"$B" calibrate "$tmp/p.json" --quiet --workers 1 >"$tmp/r.json" 2>"$tmp/err" || bad "calibrate: $(head -c 300 "$tmp/err")"
python3 - "$tmp/r.json" <<'PY' && ok || bad "crush fit"
import json, sys
r = json.load(open(sys.argv[1]))
k = r["variables"]["k_L"]
print("calib-travel: eidv k_L fitted to the test's crush = %.6g N/m (true 130000, %.2f %%)" % (k, 100 * (k / 130000 - 1)))
sys.exit(0 if abs(k - 130000) <= 0.05 * 130000 and 51000 < k < 199000 else 1)
PY
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
