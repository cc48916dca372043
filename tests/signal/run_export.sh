#!/usr/bin/env bash
# Interchange round trip (issue "measured crash tests in"): a simulated
# result exported with `crashpulse export --isomme` is read back by
# `crashpulse analyze`; the test's dynamic crush equals the vehicle's
# largest travel and its delta-v the impact speed plus the rebound speed
# of the simulation, each within 0.5 % (the figures come from the CFC 180
# acceleration integrated twice, the simulation's from its states).
# Also: a scenario (not a result) is run first; a result without its
# pulse likewise; an unwritable folder is exit 1 with a message.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

for sc in '{"model":"bl","speed_kmh":50,"pulse":true}' \
	  '{"model":"eidv","speed_kmh":56,"pulse":true}' \
	  '{"model":"kamal","speed_kmh":48,"pulse":true}'; do
	m=$(echo "$sc" | python3 -c "import sys,json; print(json.load(sys.stdin)['model'])")
	echo "$sc" | "$B" run - >"$tmp/$m.json" 2>/dev/null
	if "$B" export "$tmp/$m.json" --isomme "$tmp/$m" && "$B" analyze "$tmp/$m" >"$tmp/$m.a.json"; then
		ok
	else
		bad "$m: export and analyze"; continue
	fi
	python3 - "$tmp/$m.json" "$tmp/$m.a.json" "$m" <<'PY' && ok || { echo "FAIL $m round trip"; exit 1; }
import json, sys
r, a, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
v = a["vehicle"]
# the travel of mass 0, the vehicle body ("vehicle", kamal's "body")
travel = max(r["pulse"].get("vehicle_x_m") or r["pulse"]["body_x_m"])
dv = r["scenario"]["speed_kmh"] + r["metrics"]["rebound_velocity_kmh"]
e1 = abs(v["dynamic_crush_m"] - travel) / travel
e2 = abs(v["delta_v_kmh"] - dv) / dv
print("export %s: crush %.5f vs travel %.5f m (%.3f %%), delta-v %.4f vs %.4f km/h (%.3f %%)"
      % (m, v["dynamic_crush_m"], travel, 100 * e1, v["delta_v_kmh"], dv, 100 * e2))
sys.exit(0 if e1 <= 0.005 and e2 <= 0.005 and a["channels"][0]["code"] == "10VEHC000000ACXP" else 1)
PY
	[ $? -eq 0 ] || fail=$((fail + 1))
done
echo '{"model":"bl","speed_kmh":40}' >"$tmp/sc.json"
if "$B" export "$tmp/sc.json" --isomme "$tmp/sc" && [ -f "$tmp/sc/TEST.mme" ]; then ok; else bad "a scenario is run, then exported"; fi
echo '{"model":"bl","speed_kmh":40}' | "$B" run - >"$tmp/np.json" 2>/dev/null
if "$B" export "$tmp/np.json" --isomme "$tmp/np" && [ -f "$tmp/np/Channel/TEST.001" ]; then ok; else bad "a result without its pulse is run again"; fi
touch "$tmp/file"
"$B" export "$tmp/bl.json" --isomme "$tmp/file/sub" 2>"$tmp/err"
rc=$?
if [ $rc -ne 0 ] && [ -s "$tmp/err" ]; then ok; else bad "unwritable folder: exit $rc"; fi
finish
