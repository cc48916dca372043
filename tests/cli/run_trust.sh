#!/usr/bin/env bash
# Results an engineer can trust (issue 11), through the CLI:
#  - an optimisation whose every point is infeasible says so: exit 3 and
#    a message; its best point says "feasible": false;
#  - every point says whether its run is valid (a GA over end_time_s
#    picks a run stopped early: HIC15 is lower there -- it says so);
#  - the CSV of a result has valid and feasible columns;
#  - a best point carries its canonical scenario, and `crashpulse run`
#    takes the point itself, giving the metrics the optimiser reported;
#  - per speed: the speeds without a feasible design are named;
#  - require_valid (default true): an invalid run is infeasible in an
#    optimisation and rejected in a calibration, which count the invalid
#    runs; with "require_valid": false the short run wins again.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }

cat >"$tmp/inf.json" <<'JSON'
{"model": "eidv", "speed_kmh": 50, "algorithm": "ga", "variables": {"mu2": [0.1, 5]},
 "objectives": ["hic15"], "population": 8, "generations": 2, "seed": 1,
 "constraints": [{"metric": "max_deformation_m", "max": 0.01}]}
JSON
"$B" optimize "$tmp/inf.json" --quiet >"$tmp/inf.out" 2>"$tmp/inf.err"
rc=$?
if [ $rc -eq 3 ] && grep -q "no feasible design" "$tmp/inf.err"; then ok; else bad "infeasible: exit $rc"; fi
python3 -c "import json,sys; b=json.load(open('$tmp/inf.out'))['best']; sys.exit(0 if b['feasible'] is False else 1)" \
	&& ok || bad "infeasible best says feasible: false"

# end_time_s as a variable: the points say whether their run is valid
cat >"$tmp/short.json" <<'JSON'
{"model": "bl", "speed_kmh": 50, "algorithm": "ga", "variables": {"end_time_s": [0.02, 0.2]},
 "objectives": ["hic15"], "population": 12, "generations": 4, "seed": 3}
JSON
"$B" optimize "$tmp/short.json" --quiet >"$tmp/short.out" 2>/dev/null
python3 - "$tmp/short.out" <<'PY' && ok || bad "a best point says whether its run is valid"
import json, sys
b = json.load(open(sys.argv[1]))["best"]
sys.exit(0 if isinstance(b["valid"], bool) and b["valid"] == (b["design"]["end_time_s"] > 0.1) else 1)
PY
"$B" optimize "$tmp/short.json" --quiet --csv >"$tmp/short.csv" 2>/dev/null
head -1 "$tmp/short.csv" | grep -q ',valid,feasible$' && ok || bad "CSV header has valid, feasible: $(head -1 "$tmp/short.csv" | tail -c 80)"
python3 -c "import json; print(json.dumps(json.load(open('$tmp/short.out'))['best']))" >"$tmp/best.json"
"$B" run "$tmp/best.json" >"$tmp/rerun.json" 2>/dev/null
python3 - "$tmp/best.json" "$tmp/rerun.json" <<'PY' && ok || bad "crashpulse run of a best point reproduces its metrics"
import json, sys
b, r = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
sys.exit(0 if abs(r["metrics"]["hic15"] - b["metrics"]["hic15"]) <= 1e-12 * b["metrics"]["hic15"] else 1)
PY

cat >"$tmp/speeds.json" <<'JSON'
{"model": "bl", "speeds_kmh": [30, 60], "speed_kmh": 30, "algorithm": "ga",
 "variables": {"k_L": [50000, 200000]}, "objectives": ["hic15"], "population": 6,
 "generations": 1, "seed": 1, "constraints": [{"metric": "max_deformation_m", "max": 0.6}]}
JSON
"$B" optimize "$tmp/speeds.json" --quiet >/dev/null 2>"$tmp/speeds.err"
rc=$?
if [ $rc -eq 3 ] && grep -q "no feasible design at 60 km/h" "$tmp/speeds.err" &&
   ! grep -q "at 30 km/h" "$tmp/speeds.err"; then ok; else bad "per speed: exit $rc, $(cat "$tmp/speeds.err")"; fi
# the progress on stderr names the speed being solved (the first
# generation is reported at once, the end always)
"$B" optimize "$tmp/speeds.json" >/dev/null 2>"$tmp/speeds.prog"
if grep -q "^optimize: speed 1/2  generation" "$tmp/speeds.prog" &&
   grep -q "^optimize: speed 2/2  generation" "$tmp/speeds.prog"; then ok; else bad "progress per speed: $(head -c 400 "$tmp/speeds.prog")"; fi

# require_valid: the GA over end_time_s above, whose best is valid by
# default (an unfinished run is infeasible), and whose best with the
# switch off is the short, invalid run (HIC15 lower when the pulse is cut)
python3 - "$tmp/short.out" <<'PY' && ok || bad "require_valid default: the best is valid and feasible"
import json, sys
b = json.load(open(sys.argv[1]))["best"]
sys.exit(0 if b["valid"] is True and b["feasible"] is True and b["design"]["end_time_s"] > 0.1 else 1)
PY
python3 -c "import json; p=json.load(open('$tmp/short.json')); p['require_valid']=False; print(json.dumps(p))" >"$tmp/short_nv.json"
"$B" optimize "$tmp/short_nv.json" --quiet >"$tmp/short_nv.out" 2>/dev/null
python3 - "$tmp/short.out" "$tmp/short_nv.out" <<'PY' && ok || bad "require_valid false: the invalid short run wins, feasible"
import json, sys
on, off = (json.load(open(f))["best"] for f in sys.argv[1:])
sys.exit(0 if off["valid"] is False and off["feasible"] is True and
         off["design"]["end_time_s"] < 0.1 and
         off["metrics"]["hic15"] < on["metrics"]["hic15"] else 1)
PY
cat >"$tmp/cal.json" <<'JSON'
{"model": "bl", "speed_kmh": 50, "variables": {"end_time_s": {"min": 0.02, "max": 0.2, "start": 0.1}},
 "cases": [{"speed_kmh": 50, "targets": [{"quantity": "hic15", "value": 1}]}], "max_evaluations": 60}
JSON
"$B" calibrate "$tmp/cal.json" >"$tmp/cal.out" 2>/dev/null
python3 -c "import json; p=json.load(open('$tmp/cal.json')); p['require_valid']=False; print(json.dumps(p))" >"$tmp/cal_nv.json"
"$B" calibrate "$tmp/cal_nv.json" >"$tmp/cal_nv.out" 2>/dev/null
# HIC15 1 is reached only by cutting the pulse short (bl at 50 km/h
# gives 332.58 over the whole crash, SPEC 8): the fit must refuse it
python3 - "$tmp/cal.out" "$tmp/cal_nv.out" <<'PY' && ok || bad "calibration: require_valid rejects invalid runs and counts them"
import json, sys
on, off = (json.load(open(f)) for f in sys.argv[1:])
sys.exit(0 if on["valid"] is True and on["cases"][0]["valid"] is True and
         on["invalid_runs"] >= 1 and on["variables"]["end_time_s"] > 0.1 and
         off["valid"] is False and off["cases"][0]["valid"] is False and
         off["invalid_runs"] > on["invalid_runs"] and off["objective"] < on["objective"] else 1)
PY
# a sweep's lines say whether each run is valid: bl at 50 km/h is still
# crushing at 30 ms (crash_unfinished), done by 200 ms
echo '{"model": "bl", "speed_kmh": 50, "grid": {"end_time_s": [0.03, 0.2]}}' |
	"$B" sweep - --workers 1 >"$tmp/sweep.jsonl" 2>/dev/null
python3 - "$tmp/sweep.jsonl" <<'PY' && ok || bad "sweep lines carry valid"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
sys.exit(0 if [r["valid"] for r in rows] == [False, True] else 1)
PY
# max_deformation_m as documented per model (README, `crashpulse models`
# metric_notes): on eidv x_v - x_b, the extended stroke excluded; on bl x_v.
# Compared with the pulse arrays sample by sample, within 1e-6 relative:
# the pulse arrays are printed to 7 significant digits (api/result.c)
"$B" models >"$tmp/models.json"
for m in eidv bl; do
	echo "{\"model\": \"$m\", \"speed_kmh\": 56, \"pulse\": true}" | "$B" run - >"$tmp/def_$m.json" 2>/dev/null
done
python3 - "$tmp/models.json" "$tmp/def_eidv.json" "$tmp/def_bl.json" README.md <<'PY' && ok || bad "max_deformation_m per model as documented"
import json, sys
models = {m["id"]: m for m in json.load(open(sys.argv[1]))["models"]}
e, b = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
pe, pb = e["pulse"], b["pulse"]
xe = max(v - x for v, x in zip(pe["vehicle_x_m"], pe["bumper_x_m"]))
near = lambda a, w: abs(a - w) <= 1e-6 * abs(w)
ok = (near(e["metrics"]["max_deformation_m"], xe) and near(b["metrics"]["max_deformation_m"], max(pb["vehicle_x_m"]))
      and max(pe["vehicle_x_m"]) > xe + 0.05        # the stroke is really left out
      and "x_vehicle - x_bumper" in models["eidv"]["metric_notes"]["max_deformation_m"]
      and "x_bumper" not in models["bl"]["metric_notes"]["max_deformation_m"])
readme = open(sys.argv[4]).read()
names = [m["name"] for m in json.load(open(sys.argv[1]))["metrics"]]
missing = [n for n in names if not n.endswith(("_t_s", "_t1_s", "_t2_s")) and "`%s`" % n not in readme]
if missing:
    print("README metrics table misses", missing)
sys.exit(0 if ok and not missing else 1)
PY
# the sensitivity example reproduces docs/kamal.md's table: every cell
# within 2e-3 relative (the table prints 4 significant digits)
"$B" sensitivity docs/examples/sensitivity_kamal_eidv.json >"$tmp/sens.json" 2>/dev/null
python3 - "$tmp/sens.json" docs/kamal.md <<'PY' && ok || bad "the sensitivity example gives docs/kamal.md's table"
import json, re, sys
r = json.load(open(sys.argv[1]))
doc = open(sys.argv[2]).read()
table = doc[doc.index("<!-- sens -->"):doc.index("<!-- /sens -->")]
steps = [-15, -10, -5, 0, 5, 10, 15]
got = {(x["factor"], x["step_pct"]): x["metrics"] for x in r["rows"]}
cells = 0
for line in table.splitlines():
    m = re.match(r"\| (\w+) \| (\w+) \| (.*) \|$", line)
    if not m or m.group(1) == "factor":
        continue
    for st, v in zip(steps, m.group(3).split(" | ")):
        want, have = float(v), got[(m.group(1), float(st))][m.group(2)]
        cells += 1
        if abs(have - want) > 2e-3 * abs(want):
            print("%s %s %+d%%: %g, table %g" % (m.group(1), m.group(2), st, have, want))
            sys.exit(1)
sys.exit(0 if cells == 84 and r["invalid_runs"] == 0 else 1)
PY
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
