#!/usr/bin/env bash
# Validity and feasibility of results, through the CLI (issue 11):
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
#    runs; with "require_valid": false the short run wins again;
#  - a sweep's lines say whether each run is valid.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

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
finish
