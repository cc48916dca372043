#!/usr/bin/env bash
# The external solver adapter (SPEC 10) with a stand-in solver
# (tests/external/solver.sh, which runs `crashpulse run` as a separate
# process): JSON responses identical to the built-in model's, the same
# bytes with "parallel" 1 and 3, a solver that fails, one that hangs
# (killed at timeout_s), one that writes garbage (each retried once, then
# named in "failed" and counted infeasible), a first failure healed by the
# retry, the *PARAMETER block of main.k, and a CSV test left in the work
# folder analysed as SPEC 9 does.  Bounded: every wait capped.
set -u
cd "$(dirname "$0")/../.."
B=$(realpath "${BUILD:-build}/crashpulse")
S=$(realpath tests/external/solver.sh)
PY=/usr/bin/python3
. tests/lib/suite.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export CRASHPULSE_ALLOW_EXTERNAL=1 TMPDIR="$tmp"

# problem MODE PARALLEL [EXTRA-EVALUATOR-FIELDS-JSON]: two factors of the
# source's box, 9-point 3-level factorial, linear surfaces (a small design:
# every point is a real process); MODE "" is the built-in model
problem() {
	$PY - "$1" "${2:-1}" "${3:-{\}}" "$S" "$B" <<'P'
import json, sys
mode, par, extra, s, b = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]), sys.argv[4], sys.argv[5]
p = {"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56,
     "variables": {"mu2": [2.75, 4.12], "lambda1": [0.27, 0.33]},
     "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
     "constraints": [{"metric": "max_deformation_m", "max": 0.25}],
     "surrogate": {"design": {"type": "full-factorial", "levels": 3}, "surface": "linear"}}
if mode:
    p["evaluator"] = dict({"command": [s, b, "{design}", "{index}", mode], "timeout_s": 6 if mode == "hang" else 60, "parallel": par}, **extra)
print(json.dumps(p))
P
}
q() { $PY -c "import json,sys; d=json.load(open('$1')); print($2)"; }

problem "" >"$tmp/builtin.json"
timeout 60 "$B" doe "$tmp/builtin.json" --quiet >"$tmp/builtin.out"
problem ok 1 >"$tmp/ok1.json"
timeout 120 "$B" doe "$tmp/ok1.json" --quiet >"$tmp/ok1.out"
check '[ $? = 0 ]' "doe with the stand-in solver exits 0"
check '[ "$(q "$tmp/ok1.out" "d[\"responses\"]")" = "$(q "$tmp/builtin.out" "d[\"responses\"]")" ]' \
	"solver responses = built-in responses (exact: crashpulse run prints exact numbers)"
# parallel 3, with a keyword template and a kept work folder
printf '*KEYWORD\n*PART\nbumper\n*END\n' >"$tmp/tmpl.k"
problem ok 3 "{\"keyword_template\": \"$tmp/tmpl.k\", \"workdir\": \"$tmp/runs\", \"keep_workdirs\": true}" >"$tmp/ok3.json"
timeout 120 "$B" doe "$tmp/ok3.json" --quiet >"$tmp/ok3.out"
check 'cmp -s "$tmp/ok1.out" "$tmp/ok3.out"' "parallel 3 = parallel 1, byte for byte"

for mode in fail hang garbage; do
	problem $mode 2 >"$tmp/$mode.json"
	t0=$(date +%s)
	timeout 120 "$B" optimize "$tmp/$mode.json" --quiet >"$tmp/$mode.out"
	check '[ $? = 0 ]' "$mode: the study completes"
	check '[ "$(q "$tmp/$mode.out" "len(d[\"failed\"])")" = 1 ]' "$mode: one failed point"
	case $mode in
	fail) idx=2 why="exit status 3" ;;
	hang) idx=1 why="timed out after 6 s"
	      check '[ $(($(date +%s) - t0)) -lt 90 ]' "hang: killed, not waited for (100 s)" ;;
	garbage) idx=4 why="not a JSON object" ;;
	esac
	check '[ "$(q "$tmp/$mode.out" "d[\"failed\"][0][\"index\"]")" = $idx ]' "$mode: point $idx named"
	check 'q "$tmp/$mode.out" "d[\"failed\"][0][\"reason\"]" | grep -q "$why"' \
		"$mode: reason '$why' ($(q "$tmp/$mode.out" "d[\"failed\"][0][\"reason\"]"))"
	check '[ "$(q "$tmp/$mode.out" "d[\"responses\"][$idx]")" = None ]' "$mode: no response at $idx"
	check '[ "$(q "$tmp/$mode.out" "d[\"best\"][\"feasible\"]")" = True ]' "$mode: the study still verifies an optimum"
done

problem flaky 1 >"$tmp/flaky.json"
timeout 120 "$B" optimize "$tmp/flaky.json" --quiet >"$tmp/flaky.out"
check '[ "$(q "$tmp/flaky.out" "len(d[\"failed\"])")" = 0 ]' "flaky: the retry heals a first failure"

# the keyword template of the parallel run: *PARAMETER block ahead of it
k="$tmp/runs/point-0000/main.k"
check '[ -f "$k" ] && [ "$(head -n 1 "$k")" = "*KEYWORD" ] && [ "$(grep -c "^\*KEYWORD" "$k")" = 1 ]' "main.k opens with one *KEYWORD"
check 'grep -q "^\*PARAMETER" "$k" && grep -q "^R lambda1 " "$k" && grep -q "^\*PART" "$k"' "main.k: *PARAMETER, then the template"
v=$(awk '/^R lambda1 /{print substr($0, 11, 10)}' "$k")
d0=$(q "$tmp/runs/point-0000/design.json" "d[\"lambda1\"]")
check '$PY -c "import sys; sys.exit(abs(float(\"$v\") - $d0) > 1e-9)"' "lambda1 in columns 11-20 ($v) = design.json ($d0)"

# a CSV test left in the folder, analysed (vehicle CFC 60, head CFC 1000)
problem csv 2 '{"responses": "csv"}' >"$tmp/csv.json"
timeout 120 "$B" doe "$tmp/csv.json" --quiet >"$tmp/csv.out"
check '[ $? = 0 ]' "csv responses: doe exits 0"
# HIC15 of the CFC 1000 head channel vs the model's own (sampled at
# 10 kHz; the filter and the resampling move it by well under 5 %)
check '$PY -c "
import json, sys
a = json.load(open(\"$tmp/csv.out\"))[\"responses\"]
b = json.load(open(\"$tmp/builtin.out\"))[\"responses\"]
sys.exit(not all(abs(x[\"hic15\"] - y[\"hic15\"]) < 0.05 * y[\"hic15\"] for x, y in zip(a, b)))"' \
	"csv: HIC15 from the test within 5 % of the model's"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
