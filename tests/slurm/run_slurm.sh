#!/usr/bin/env bash
# Sweeps on a Slurm job array (issue 15, SPEC 11) against a single-node
# Slurm brought up here as root (tests/slurm/cluster.sh: munged,
# slurmctld, slurmd, everything under a temporary folder):
#  - crashpulse sweep --executor slurm --shards 4 gives the local run's
#    output byte for byte; --shard K/N by hand + crashpulse merge too;
#  - a task killed with SIGKILL is resubmitted once and the output is
#    still the local one;
#  - failed tasks: without accounting (this cluster: no slurmdbd) by
#    squeue + the folder, the log says so; with sacct answering (a
#    stand-in reading the cluster's completion log) by the task's state;
#  - Ctrl-C of the CLI scancels the array (no task left in squeue);
#  - the design points of a DoE (crashpulse doe) and an external
#    solver's runs (crashpulse optimize, a surrogate study with a stand-in
#    solver in the shared folder, one run failing) on a 3-task array give
#    the local output (wall_s aside); task.sh passes the external gate on
#    only when the submitter has it, and a task without it refuses;
#  - a sequential study (SRSM): one array per iteration, each in its
#    own folder, the local result;
#  - optimize --checkpoint killed mid-array and run with --resume polls
#    the same array and gives the same result;
#  - a work folder without a kind file (older) is read as a sweep;
#  - crashpulsed --executor slurm: a sweep job's rows equal a local
#    daemon's; kill -9 of the daemon mid-array, restart: it polls the same
#    array (no second sbatch) and finishes; a surrogate study's result
#    equals a local daemon's, and a sequential one's (an array per
#    iteration under the job's folder); DELETE scancels the array.
# The packages come from the Makefile (DEB_TEST: slurm-wlm munge); the
# test skips, saying so, only when they are not installed (and cannot
# be, e.g. not root).  Every process it starts is stopped on exit.
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
CP=$PWD/$BUILD/crashpulse
D=$PWD/$BUILD/crashpulsed
. tests/lib/suite.sh

for c in munged slurmctld slurmd sbatch squeue scancel sinfo; do
	if ! command -v "$c" >/dev/null; then
		echo "run_slurm: SKIP: '$c' is not installed (make test installs slurm-wlm and munge; needs root / apt)"
		echo "0 passed, 0 failed"
		exit 0
	fi
done
if [ "$(id -u)" != 0 ]; then
	echo "run_slurm: SKIP: a test cluster runs slurmctld and slurmd as root"
	echo "0 passed, 0 failed"
	exit 0
fi
. tests/slurm/cluster.sh
need_daemon run_slurm
suite_on_exit() {
	local p
	for p in "${suite_pids[@]}"; do kill "$p" 2>/dev/null && wait "$p" 2>/dev/null; done
	[ -n "${SLURM_CONF:-}" ] && scancel --name=crashpulse 2>/dev/null
	slurm_down
}
if ! slurm_up "$tmp/cluster"; then
	bad "the test cluster did not come up: $(tail -n 5 "$tmp"/cluster/log/*.log 2>/dev/null)"
	finish
fi
export CRASHPULSE_SLURM_POLL_S=0.3

# ---- the CLI ----
cat >"$tmp/small.json" <<'J'
{"model":"eidv","speed_kmh":50,"end_time_s":0.05,"grid":{"speed_kmh":[30,40,50,60],"lambda2":{"from":0.1,"to":0.3,"step":0.05}}}
J
"$CP" sweep "$tmp/small.json" --workers 2 >"$tmp/local.jsonl" 2>/dev/null
"$CP" sweep "$tmp/small.json" --executor slurm --work-dir "$tmp/w1" --shards 4 \
	>"$tmp/slurm.jsonl" 2>"$tmp/err1"
check '[ $? -eq 0 ] && [ -s "$tmp/local.jsonl" ] && cmp -s "$tmp/local.jsonl" "$tmp/slurm.jsonl"' \
	"4-shard array differs from the local run: $(tail -n 3 "$tmp/err1")"
check 'grep -q "failed tasks detected by squeue and the work folder (sacct does not answer" "$tmp/err1"' \
	"without accounting the fallback is not named: $(head -n 3 "$tmp/err1")"
check '[ "$(ls "$tmp/w1/out" | wc -l)" -eq 4 ] && grep -q "shard 3/4: runs 15..19 done" "$tmp"/w1/log/*_3.out' \
	"4 shard outputs and task logs: $(ls "$tmp/w1/out" "$tmp/w1/log" 2>&1 | tr '\n' ' ')"
for k in 0 1 2; do "$CP" sweep "$tmp/small.json" --shard $k/3 >"$tmp/p$k.jsonl" 2>/dev/null; done
"$CP" merge "$tmp/p2.jsonl" "$tmp/p0.jsonl" "$tmp/p1.jsonl" >"$tmp/merged.jsonl"
check 'cmp -s "$tmp/local.jsonl" "$tmp/merged.jsonl"' "--shard K/3 + merge differs from the local run"
"$CP" merge "$tmp/p2.jsonl" "$tmp/p0.jsonl" >/dev/null 2>&1
check '[ $? -eq 2 ]' "merge with a shard missing must fail (exit 2)"

# a longer grid: 4 shards of ~5,600 bl runs, seconds each
cat >"$tmp/long.json" <<'J'
{"model":"bl","speed_kmh":50,"end_time_s":0.1,"grid":{"speed_kmh":{"from":10,"to":100,"step":0.004}}}
J
"$CP" sweep "$tmp/long.json" --workers 2 >"$tmp/long_local.jsonl" 2>/dev/null

# kill_task WORKDIR K: wait for task K of the array in WORKDIR to run
# (15 s at most) and SIGKILL it; killed is its pid, empty if never seen
kill_task() {
	killed=
	for _ in $(seq 300); do
		killed=$(pgrep -f "crashpulse shard $1 $2\$" | head -n 1)
		[ -n "$killed" ] && break
		sleep 0.05
	done
	[ -n "$killed" ] && kill -9 "$killed"
}

# kill one task with SIGKILL: resubmitted once, output unchanged
"$CP" sweep "$tmp/long.json" --executor slurm --work-dir "$tmp/w2" --shards 4 \
	>"$tmp/long_slurm.jsonl" 2>"$tmp/err2" &
cli=$!
kill_task "$tmp/w2" 1
wait $cli
rc=$?
check '[ -n "$killed" ]' "never saw task 1 running to kill it"
check '[ $rc -eq 0 ] && grep -q "resubmitting 1 failed task(s)" "$tmp/err2"' \
	"killed task not resubmitted (exit $rc): $(tail -n 3 "$tmp/err2")"
check 'cmp -s "$tmp/long_local.jsonl" "$tmp/long_slurm.jsonl"' \
	"output after a killed, resubmitted task differs from the local run"

# the same with sacct answering: a stand-in sacct on PATH reads the
# cluster's real completion log (tests/slurm/sacct_jobcomp.sh says why);
# the killed task is found by its state there
mkdir -p "$tmp/acct"
ln -s "$PWD/tests/slurm/sacct_jobcomp.sh" "$tmp/acct/sacct"
PATH="$tmp/acct:$PATH" "$CP" sweep "$tmp/long.json" --executor slurm --work-dir "$tmp/w2a" \
	--shards 4 >"$tmp/long_acct.jsonl" 2>"$tmp/err2a" &
cli=$!
kill_task "$tmp/w2a" 2
wait $cli
rc=$?
check '[ -n "$killed" ] && [ $rc -eq 0 ] && grep -q "failed tasks detected by sacct (accounting)" "$tmp/err2a" && grep -q "resubmitting 1 failed task(s) of job [0-9]*: 2 (sacct: ended without completing)" "$tmp/err2a"' \
	"sacct path: killed task 2 not found by its state (exit $rc): $(tail -n 3 "$tmp/err2a")"
check 'cmp -s "$tmp/long_local.jsonl" "$tmp/long_acct.jsonl"' \
	"sacct path: output after the resubmission differs from the local run"

# Ctrl-C of the CLI scancels the array
"$CP" sweep "$tmp/long.json" --executor slurm --work-dir "$tmp/w3" --shards 4 \
	>/dev/null 2>"$tmp/err3" &
cli=$!
for _ in $(seq 200); do
	[ -n "$(squeue -h -t R -n crashpulse -o %i)" ] && break
	sleep 0.05
done
kill -INT $cli
wait $cli
rc=$?
left=
for _ in $(seq 100); do
	left=$(squeue -h -n crashpulse -o %i)
	[ -z "$left" ] && break
	sleep 0.1
done
check '[ $rc -eq 130 ] && grep -q "scancel" "$tmp/err3"' "Ctrl-C: exit $rc, $(tail -n 2 "$tmp/err3")"
check '[ -z "$left" ]' "tasks left in squeue after the cancel: $left"

# an old work folder (no kind file, written before kinds) is a sweep
rm -f "$tmp/w1/kind" "$tmp/w1/out/0.jsonl"
"$CP" shard "$tmp/w1" 0 2>/dev/null
check '[ $? -eq 0 ] && cmp -s "$tmp/w1/out/0.jsonl" <(head -n 5 "$tmp/local.jsonl")' \
	"a work folder without a kind file is not read as a sweep"

# ---- a DoE's design points and an external solver's runs ----
cat >"$tmp/doe.json" <<'J'
{"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56,
 "variables": {"lambda2": [0.09, 0.11], "mu2": [2.75, 4.12], "lambda1": [0.27, 0.33], "mu1": [1.8, 2.2]},
 "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
 "surrogate": {"design": {"type": "d-optimal", "points": 30, "seed": 1}, "surface": "quadratic"}}
J
"$CP" doe "$tmp/doe.json" --workers 2 --quiet >"$tmp/doe_local.json" 2>/dev/null
"$CP" doe "$tmp/doe.json" --quiet --executor slurm --work-dir "$tmp/w4" --shards 3 \
	>"$tmp/doe_slurm.json" 2>"$tmp/err4"
rc=$?
check '[ $rc -eq 0 ] && [ -s "$tmp/doe_local.json" ] && cmp -s "$tmp/doe_local.json" "$tmp/doe_slurm.json"' \
	"doe on a 3-task array differs from the local doe (exit $rc): $(tail -n 2 "$tmp/err4")"
check '[ "$(cat "$tmp/w4/kind")" = design-points ] && [ "$(ls "$tmp/w4/out" | wc -l)" -eq 3 ] && grep -q "^unset CRASHPULSE_ALLOW_EXTERNAL" "$tmp/w4/task.sh"' \
	"doe work folder: kind, 3 shard outputs, no external gate passed on"

# an external-solver surrogate study (9-point factorial, the stand-in
# solver fails at index 2): the solver is a script in the shared folder
mkdir -p "$tmp/shared"
cp tests/external/solver.sh "$tmp/shared/solver.sh"
python3 - "$tmp/shared/solver.sh" "$CP" >"$tmp/ext.json" <<'P'
import json, sys
s, b = sys.argv[1], sys.argv[2]
print(json.dumps({"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56,
    "variables": {"mu2": [2.75, 4.12], "lambda1": [0.27, 0.33]},
    "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
    "constraints": [{"metric": "max_deformation_m", "max": 0.25}],
    "surrogate": {"design": {"type": "full-factorial", "levels": 3}, "surface": "linear", "verify": True},
    "evaluator": {"command": [s, b, "{design}", "{index}", "fail"], "timeout_s": 60, "parallel": 2}}))
P
CRASHPULSE_ALLOW_EXTERNAL=1 "$CP" optimize "$tmp/ext.json" --quiet >"$tmp/ext_local.json" 2>/dev/null
CRASHPULSE_ALLOW_EXTERNAL=1 "$CP" optimize "$tmp/ext.json" --quiet --executor slurm \
	--work-dir "$tmp/shared/w5" --shards 3 >"$tmp/ext_slurm.json" 2>"$tmp/err5"
rc=$?
check '[ $rc -eq 0 ] && [ -n "$(nowall "$tmp/ext_local.json")" ] && [ "$(nowall "$tmp/ext_local.json")" = "$(nowall "$tmp/ext_slurm.json")" ]' \
	"external-solver study on the array differs from the local one (exit $rc): $(tail -n 2 "$tmp/err5")"
check 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(d[\"failed\"] != [{\"index\": 2, \"reason\": \"exit status 3\"}])" "$tmp/ext_slurm.json"' \
	"the failed external run (index 2) is not named in the array's result"
check '[ "$(cat "$tmp/shared/w5/kind")" = external-runs ] && grep -q "^export CRASHPULSE_ALLOW_EXTERNAL" "$tmp/shared/w5/task.sh"' \
	"external-runs folder: kind and the gate passed on explicitly in task.sh"
# killed mid-array with --checkpoint, run again with --resume: it polls
# the same array (no second sbatch) and gives the same result
CRASHPULSE_ALLOW_EXTERNAL=1 "$CP" optimize "$tmp/ext.json" --quiet --executor slurm \
	--work-dir "$tmp/shared/w7" --shards 3 --checkpoint "$tmp/ck.json" >/dev/null 2>"$tmp/err7" &
cli=$!
for _ in $(seq 200); do
	grep -q "job array" "$tmp/err7" && [ -s "$tmp/ck.json" ] && break
	sleep 0.05
done
kill -9 $cli; wait $cli 2>/dev/null
CRASHPULSE_ALLOW_EXTERNAL=1 "$CP" optimize "$tmp/ext.json" --quiet --executor slurm \
	--work-dir "$tmp/shared/w7" --shards 3 --checkpoint "$tmp/ck.json" --resume \
	>"$tmp/ext_resumed.json" 2>"$tmp/err8"
rc=$?
a7=$(sed -nE 's/^slurm: job array ([0-9]+),.*/\1/p' "$tmp/err7")
a8=$(sed -nE 's/^slurm: job array ([0-9]+),.*/\1/p' "$tmp/err8")
check '[ $rc -eq 0 ] && [ -n "$a7" ] && [ "$a7" = "$a8" ] && [ "$(nowall "$tmp/ext_local.json")" = "$(nowall "$tmp/ext_resumed.json")" ]' \
	"optimize --resume after kill -9: exit $rc, arrays '$a7' then '$a8'"

# the sequential strategy (SRSM): each iteration's design on an array of
# its own (work folder iteration-K), the result the local one's
"$CP" optimize docs/examples/sequential_kamal_eidv.json --workers 2 --quiet \
	>"$tmp/seq_local.json" 2>/dev/null
"$CP" optimize docs/examples/sequential_kamal_eidv.json --quiet --executor slurm \
	--work-dir "$tmp/w9" --shards 2 >"$tmp/seq_slurm.json" 2>"$tmp/err9"
rc=$?
check '[ $rc -eq 0 ] && [ -n "$(nowall "$tmp/seq_local.json")" ] && [ "$(nowall "$tmp/seq_local.json")" = "$(nowall "$tmp/seq_slurm.json")" ]' \
	"sequential study on arrays differs from the local one (exit $rc): $(tail -n 2 "$tmp/err9")"
check '[ "$(ls "$tmp/w9/iteration-1/out" | wc -l)" -eq 2 ] && [ "$(ls "$tmp/w9/iteration-2/out" | wc -l)" -eq 2 ] && [ "$(grep -c "job array" "$tmp/err9")" -ge 2 ]' \
	"sequential study: not one 2-task array per iteration ($(ls "$tmp/w9" 2>&1 | tr '\n' ' '))"

# the gate still holds for a task run without it
rm -f "$tmp/shared/w5/out/0.jsonl"
env -u CRASHPULSE_ALLOW_EXTERNAL "$CP" shard "$tmp/shared/w5" 0 2>"$tmp/err6"
rc=$?
check '[ $rc -eq 2 ] && grep -q "external solvers are disabled" "$tmp/err6" && [ ! -e "$tmp/shared/w5/out/0.jsonl" ]' \
	"a task without CRASHPULSE_ALLOW_EXTERNAL=1 ran the solver (exit $rc)"

# ---- the daemon ----
# a daemon that submits to Slurm runs processes: it starts only with a token
head -c 24 /dev/urandom | base64 >"$tmp/token"
acurl() { curl -H "Authorization: Bearer $(cat "$tmp/token")" "$@"; }
start() { # DB LOG [FLAGS...]
	local db=$1 log=$2
	shift 2
	start_daemon "$db" "$log" --quiet --workers 2 --token-file "$tmp/token" "$@"
}
post() { acurl -s -o /dev/null -D - -H 'Content-Type: application/json' --data-binary @"$1" \
	"$url/api/v1/${2:-sweeps}" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p'; }
status() { acurl -s "$url$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])' 2>/dev/null; }
wait_end() { # LOC SECONDS
	local s
	for _ in $(seq $(($2 * 10))); do
		s=$(status "$1")
		case "$s" in done|failed|cancelled) echo "$s"; return ;; esac
		sleep 0.1
	done
	echo "$s"
}

start "$tmp/local.db" "$tmp/dlocal.log"
loc=$(post "$tmp/long.json")
check '[ "$(wait_end "$loc" 60)" = done ]' "local daemon sweep not done"
acurl -s -o "$tmp/d_local.jsonl" "$url$loc/result.jsonl"
sloc=$(post "$tmp/doe.json" optimizations)
check '[ "$(wait_end "$sloc" 60)" = done ]' "local daemon surrogate study not done"
acurl -s "$url$sloc" | python3 -c 'import json,sys; d=json.load(sys.stdin)["result"]; d.pop("wall_s"); print(json.dumps(d, sort_keys=True))' >"$tmp/s_local.json"
qloc=$(post docs/examples/sequential_kamal_eidv.json optimizations)
check '[ "$(wait_end "$qloc" 90)" = done ]' "local daemon sequential study not done"
acurl -s "$url$qloc" | python3 -c 'import json,sys; d=json.load(sys.stdin)["result"]; d.pop("wall_s"); print(json.dumps(d, sort_keys=True))' >"$tmp/q_local.json"
stop_daemon

start "$tmp/slurm.db" "$tmp/dslurm.log" --executor slurm --work-dir "$tmp/wd" --shards 4
loc=$(post "$tmp/long.json")
array=
for _ in $(seq 200); do
	array=$(sed -nE 's/^slurm: job array ([0-9]+),.*/\1/p' "$tmp/dslurm.log" | head -n 1)
	[ -n "$array" ] && break
	sleep 0.05
done
# the array id is in the job's checkpoint once progress in shards shows
# (the daemon writes both at most once a second)
for _ in $(seq 100); do
	acurl -s "$url$loc" | grep -q '"planned":4' && break
	sleep 0.1
done
stop_daemon KILL
start "$tmp/slurm.db" "$tmp/dslurm2.log" --executor slurm --work-dir "$tmp/wd" --shards 4
end=$(wait_end "$loc" 90)
again=$(sed -nE 's/^slurm: job array ([0-9]+),.*/\1/p' "$tmp/dslurm2.log" | head -n 1)
check '[ "$end" = done ]' "slurm daemon sweep ended '$end' after the restart: $(tail -n 3 "$tmp/dslurm2.log")"
check '[ -n "$array" ] && [ "$again" = "$array" ] && grep -q "resumed from its checkpoint" "$tmp/dslurm2.log"' \
	"restarted daemon did not resume polling array $array (it polls '$again')"
acurl -s -o "$tmp/d_slurm.jsonl" "$url$loc/result.jsonl"
check '[ -s "$tmp/d_local.jsonl" ] && cmp -s "$tmp/d_local.jsonl" "$tmp/d_slurm.jsonl"' \
	"slurm daemon job rows differ from the local daemon's"

# a surrogate study's design points on the daemon's executor
sloc=$(post "$tmp/doe.json" optimizations)
end=$(wait_end "$sloc" 90)
acurl -s "$url$sloc" | python3 -c 'import json,sys; d=json.load(sys.stdin)["result"]; d.pop("wall_s"); print(json.dumps(d, sort_keys=True))' >"$tmp/s_slurm.json"
check '[ "$end" = done ] && [ -s "$tmp/s_local.json" ] && cmp -s "$tmp/s_local.json" "$tmp/s_slurm.json" && [ "$(cat "$tmp/wd/${sloc##*/}/kind")" = design-points ]' \
	"slurm daemon surrogate study ('$end') differs from the local daemon's"

# a sequential study: one array per iteration under the job's folder
qloc=$(post docs/examples/sequential_kamal_eidv.json optimizations)
end=$(wait_end "$qloc" 120)
acurl -s "$url$qloc" | python3 -c 'import json,sys; d=json.load(sys.stdin)["result"]; d.pop("wall_s"); print(json.dumps(d, sort_keys=True))' >"$tmp/q_slurm.json"
check '[ "$end" = done ] && [ -s "$tmp/q_local.json" ] && cmp -s "$tmp/q_local.json" "$tmp/q_slurm.json" && [ "$(cat "$tmp/wd/${qloc##*/}/iteration-2/kind")" = design-points ]' \
	"slurm daemon sequential study ('$end') differs from the local daemon's ($(ls "$tmp/wd/${qloc##*/}" 2>&1 | tr '\n' ' '))"

# DELETE of a running array job scancels it
sed 's/"step":0.004/"step":0.0041/' "$tmp/long.json" >"$tmp/long2.json"
loc=$(post "$tmp/long2.json")
for _ in $(seq 200); do
	[ -n "$(squeue -h -t R -n crashpulse -o %i)" ] && break
	sleep 0.05
done
acurl -s -o /dev/null -X DELETE "$url$loc"
end=$(wait_end "$loc" 30)
left=$(squeue -h -n crashpulse -o %i)
check '[ "$end" = cancelled ] && [ -z "$left" ]' "DELETE: job '$end', tasks left: $left"

finish
