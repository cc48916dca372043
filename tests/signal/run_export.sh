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
echo '{"model":"bl","speed_kmh":40}' | "$B" run - >"$tmp/np.json" 2>/dev/null
id=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['id'])" "$tmp/np.json")
# the test is named after the result (SPEC 13): the id of the run of the
# scenario as given, not of the run again with its pulse
if "$B" export "$tmp/sc.json" --isomme "$tmp/sc" && [ -f "$tmp/sc/$id.mme" ]; then ok; else bad "a scenario is run, then exported as $id: $(ls "$tmp/sc")"; fi
if "$B" export "$tmp/np.json" --isomme "$tmp/np" && [ -f "$tmp/np/Channel/$id.001" ] &&
	grep -q "Name of the test *:crashpulse bl $id" "$tmp/np/$id.mme"; then ok; else bad "a result without its pulse is run again, named $id"; fi
# 50 ms before impact (500 samples at 10 kHz), each mass moving on at its
# first speed (the pulse's v0, as the result rounds it)
python3 - "$tmp/np/Channel/$id.001" "$tmp/np/Channel/$id.002" "$tmp/np/Channel/$id.003" <<'PY' && ok || bad "pre-impact samples"
import sys
def read(p):
    h, v = {}, []
    for line in open(p, encoding="latin-1"):
        line = line.strip()
        if ":" in line:
            k, x = line.split(":", 1); h[k.strip()] = x.strip()
        elif line:
            v.append(float(line))
    return h, v
(ha, a), (hv, v), (hx, x) = (read(p) for p in sys.argv[1:])
n = 500
ok = (float(ha["Time of first sample"]) == -0.05 and all(s == 0 for s in a[:n]) and
      all(s == v[n] and abs(s - 40 / 3.6) < 1e-5 for s in v[:n + 1]) and abs(x[0] + 0.05 * v[n]) < 1e-12 and x[n] == 0)
sys.exit(0 if ok else 1)
PY
touch "$tmp/file"
"$B" export "$tmp/bl.json" --isomme "$tmp/file/sub" 2>"$tmp/err"
rc=$?
if [ $rc -ne 0 ] && [ -s "$tmp/err" ]; then ok; else bad "unwritable folder: exit $rc"; fi
finish
