#!/usr/bin/env bash
# A calibration case's fitted run, again (SPEC 13, issue 22): every case of
# a calibration result carries "scenario", the canonical scenario its run
# at the fitted values took, and `crashpulse run` of it gives the case's
# reported metrics bit for bit (exact equality of the %.17g numbers, no
# tolerance): a bl fit to a pulse exported from a k_L = 130 kN/m run, with
# a second case at another speed fixing a field ("set"), and a kamal fit
# with a user's vehicle varying a curve ordinate and a member's scale
# factor -- the scenario's "vehicle" holds the fitted rows (the base
# vehicle with the start values gives other metrics, so the check can
# fail).  Ends with "N passed, N failed".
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
cat >"$tmp/bl.json" <<JSON
{"model": "bl", "speed_kmh": 50, "end_time_s": 0.2,
 "variables": {"k_L": {"min": 50000, "max": 200000, "start": 90000}},
 "cases": [{"speed_kmh": 50, "targets": [{"quantity": "pulse", "test": "$tmp/T", "cfc": 60}]},
           {"speed_kmh": 40, "set": {"c_o": 3000},
            "targets": [{"quantity": "peak_vehicle_decel_g", "value": 20}]}],
 "max_evaluations": 100}
JSON
python3 - "$tmp/kamal.json" <<'PY'
import json, sys
v = json.load(open("models/data/kamal.json"))
p = {"model": "kamal", "speed_kmh": 56, "vehicle": v,
     "variables": {"F2_f2": {"min": 150000, "max": 250000, "start": 183727.85019348032},
                   "F4_scale": {"min": 0.8, "max": 1.2, "start": 1.0}},
     "cases": [{"speed_kmh": 56, "targets": [{"quantity": "peak_vehicle_decel_g", "value": 30},
                                             {"quantity": "max_deformation_m", "value": 0.6}]},
               {"speed_kmh": 48, "targets": [{"quantity": "peak_vehicle_decel_g", "value": 25}]}],
     "max_evaluations": 30}
json.dump(p, open(sys.argv[1], "w"))
PY
for p in bl kamal; do
	"$B" calibrate "$tmp/$p.json" --quiet --workers 1 >"$tmp/r.json" 2>"$tmp/err" || bad "calibrate $p: $(head -c 300 "$tmp/err")"
	python3 - "$B" "$tmp/r.json" "$tmp/$p.json" "$p" <<'PY' && ok || bad "$p: the fitted scenarios run again"
import json, subprocess, sys
cli, res, prob, name = sys.argv[1:]
r, p = json.load(open(res)), json.load(open(prob))

def run(sc):
    out = subprocess.run([cli, "run", "-"], input=json.dumps(sc).encode(), capture_output=True)
    return json.loads(out.stdout)["metrics"] if out.returncode == 0 else None

good = True
for c, case in enumerate(r["cases"]):
    sc = case.get("scenario")
    m = run(sc) if sc else None
    diff = [k for k in case["metrics"] if m is None or m.get(k) != case["metrics"][k]]
    print("calib-scenario: %s case %d: %d metrics, %d differ%s" %
          (name, c, len(case["metrics"]), len(diff), " (%s)" % diff[:4] if diff else ""))
    good &= not diff and sc["speed_kmh"] == p["cases"][c]["speed_kmh"]
    for k, x in r["variables"].items():
        # the variable as run: a parameter, or (a kamal vehicle) its row there
        if "vehicle" in sc and k == "F2_f2":
            good &= sc["vehicle"]["members"]["F2"]["load_curve"]["force_n"][1] == x
        elif "vehicle" in sc and k == "F4_scale":
            good &= sc["vehicle"]["members"]["F4"]["scale"] == x
        else:
            good &= sc["params"][k] == x
if name == "kamal":
    # the control: the base vehicle (the start values) is another run
    base = dict(r["cases"][0]["scenario"], vehicle=p["vehicle"])
    m0 = run(base)
    moved = m0 and any(m0[k] != r["cases"][0]["metrics"][k] for k in r["cases"][0]["metrics"])
    print("calib-scenario: kamal, the base vehicle gives other metrics: %s" % bool(moved))
    good &= bool(moved)
sys.exit(0 if good else 1)
PY
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
