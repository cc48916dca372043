#!/usr/bin/env bash
# The external solver adapter (SPEC 10) with a stand-in solver
# (tests/external/solver.sh, which runs `crashpulse run` as a separate
# process): JSON responses identical to the built-in model's, the same
# bytes with "parallel" 1 and 3, a solver that fails, one that hangs
# (killed at timeout_s), one that writes garbage (each retried once, then
# named in "failed" and counted infeasible), a first failure healed by the
# retry, the *PARAMETER block of main.k, and a CSV test left in the work
# folder analysed as SPEC 9 does.  The run's confinement (issue 20 item
# 7): no process of a solver that calls setsid outlives its run; the
# solver starts with no signal blocked or ignored though its caller blocks
# SIGINT/SIGTERM and ignores SIGPIPE (as the daemon's job threads do);
# stderr.txt capped; a background child that holds stdout open does not
# make an answered run time out; a workdir with '..' or outside the work
# root refused naming evaluator.workdir (422 from the daemon too); work
# folders removed after success unless keep_workdirs.  Bounded: every
# wait capped.
set -u
cd "$(dirname "$0")/../.."
B=$(realpath "${BUILD:-build}/crashpulse")
S=$(realpath tests/external/solver.sh)
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp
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
check '! ls -d "$tmp"/crashpulse-ext-* >/dev/null 2>&1' "the fresh work root of a successful study is removed"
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

# ---- confinement ----
MARK=crashpulse-orphan-$$-$RANDOM
export MARK
# the pids of live processes whose command line carries $MARK
marked() {
	$PY -c '
import os
m, me = os.environ["MARK"].encode(), str(os.getpid())
out = []
for p in os.listdir("/proc"):
    if p.isdigit() and p != me:
        try:
            if m in open("/proc/%s/cmdline" % p, "rb").read():
                out.append(p)
        except OSError:
            pass
print(" ".join(out))'
}
reap_marked() { for p in $(marked); do kill -9 "$p" 2>/dev/null; done; }
suite_on_exit() { reap_marked; }

problem orphans 3 >"$tmp/orphans.json"
timeout 120 "$B" doe "$tmp/orphans.json" --quiet >"$tmp/orphans.out"
check '[ $? = 0 ]' "orphans: doe exits 0"
left=$(marked)
check '[ -z "$left" ]' "orphans: no process of a setsid'd tree outlives its run (left: $(echo $left | wc -w))"
reap_marked

# the caller blocks SIGINT/SIGTERM and ignores SIGPIPE (the daemon's job
# threads); the solver sees neither
problem sigs 1 "{\"workdir\": \"sig\"}" >"$tmp/sigs.json"
timeout 120 $PY -c '
import os, signal, sys
signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
signal.signal(signal.SIGPIPE, signal.SIG_IGN)
os.execv(sys.argv[1], sys.argv[1:])' "$B" doe "$tmp/sigs.json" --quiet >"$tmp/sigs.out"
check '[ $? = 0 ]' "sigs: doe exits 0"
check '[ -f "$tmp/sig/sigs-0" ] && [ -z "$(ls "$tmp/sig" | grep -v "^sigs-")" ]' \
	"a relative workdir lies under the work root; its point folders are removed after success"
check '[ "$(sort -u "$tmp"/sig/sigs-* | tr -d "\t")" = "$(printf "SigBlk:0000000000000000\nSigIgn:0000000000000000")" ]' \
	"sigs: no signal blocked or ignored in the solver ($(sort -u "$tmp"/sig/sigs-* 2>/dev/null | tr "\t\n" "  "))"

# 40 MiB on stderr: 16 MiB kept, the rest dropped with a note
problem spew 1 "{\"workdir\": \"spew\", \"keep_workdirs\": true}" >"$tmp/spew.json"
timeout 120 "$B" doe "$tmp/spew.json" --quiet >"$tmp/spew.out"
check '[ $? = 0 ]' "spew: doe exits 0"
e="$tmp/spew/point-0000/stderr.txt"
sz=$(stat -c %s "$e" 2>/dev/null || echo 0)
check '[ "$sz" -gt $((16 << 20)) ] && [ "$sz" -lt $(((16 << 20) + 200)) ]' "spew: stderr.txt capped at 16 MiB + a note ($sz bytes)"
check 'tail -c 200 "$e" | grep -q "25165824 more bytes dropped"' "spew: the note counts the dropped bytes"
check '[ -f "$tmp/spew/point-0001/stdout.txt" ] && [ -s "$tmp/spew/point-0001/stdout.txt" ]' "keep_workdirs: the folders stay, stdout.txt in them"
problem spewout 1 '{"responses": "csv", "workdir": "spewo", "keep_workdirs": true}' >"$tmp/spewout.json"
timeout 120 "$B" doe "$tmp/spewout.json" --quiet >"$tmp/spewout.out"
check '[ $? = 0 ]' "spewout: doe exits 0"
o="$tmp/spewo/point-0000/stdout.txt"
sz=$(stat -c %s "$o" 2>/dev/null || echo 0)
check '[ "$sz" -gt $((16 << 20)) ] && [ "$sz" -lt $(((16 << 20) + 200)) ] && tail -c 200 "$o" | grep -q "25165824 more bytes dropped"' \
	"spewout: stdout.txt capped at 16 MiB + the note ($sz bytes)"

# a background child holding stdout open: answered when the solver exits
problem bgout 3 '{"timeout_s": 5}' >"$tmp/bgout.json"
t0=$(date +%s)
timeout 120 "$B" doe "$tmp/bgout.json" --quiet >"$tmp/bgout.out"
check '[ $? = 0 ]' "bgout: doe exits 0"
check '[ "$(q "$tmp/bgout.out" "sum(r is None for r in d[\"responses\"])")" = 0 ]' \
	"bgout: every point answered, none timed out"
check '[ $(($(date +%s) - t0)) -lt 30 ]' "bgout: not waited for the background child"

# workdir: '..' and an absolute path outside the work root refused
for w in "../escape-$$" "runs/../../escape-$$" "/var/tmp/escape-$$"; do
	problem ok 1 "{\"workdir\": \"$w\"}" >"$tmp/esc.json"
	timeout 60 "$B" doe "$tmp/esc.json" --quiet >/dev/null 2>"$tmp/esc.err"
	rc=$?
	check '[ $rc = 2 ] && grep -q "evaluator.workdir" "$tmp/esc.err"' \
		"workdir '$w' refused naming evaluator.workdir ($(head -c 160 "$tmp/esc.err"))"
	check '[ ! -e "$tmp/../escape-$$" ] && [ ! -e "/var/tmp/escape-$$" ]' "workdir '$w': nothing made"
done
rm -rf "$tmp/../escape-$$" "/var/tmp/escape-$$"

# the daemon: the same refusal is a 422 problem naming evaluator.workdir
D=$(realpath "${BUILD:-build}/crashpulsed")
if [ -x "$D" ] && command -v curl >/dev/null; then
	echo "0123456789abcdef0123456789abcdef" >"$tmp/token"
	if start_daemon "$tmp/d.db" "$tmp/d.log" --token-file "$tmp/token" --quiet; then
		problem ok 1 '{"workdir": "../escape"}' >"$tmp/esc.json"
		st=$(curl -s -o "$tmp/esc.resp" -w '%{http_code}' -H "Authorization: Bearer $(cat "$tmp/token")" \
			-H 'Content-Type: application/json' --data-binary @"$tmp/esc.json" "$url/api/v1/optimizations")
		check '[ "$st" = 422 ] && grep -q "evaluator.workdir" "$tmp/esc.resp"' "daemon: workdir '..' -> 422 naming evaluator.workdir ($st $(head -c 200 "$tmp/esc.resp"))"
		# a job thread of the daemon blocks SIGINT/SIGTERM and ignores
		# SIGPIPE; its solver sees neither
		problem sigs 2 '{"workdir": "dsig"}' >"$tmp/dsig.json"
		loc=$(curl -s -o /dev/null -D - -H "Authorization: Bearer $(cat "$tmp/token")" \
			-H 'Content-Type: application/json' --data-binary @"$tmp/dsig.json" \
			"$url/api/v1/optimizations" | sed -nE 's|^[Ll]ocation: ([^[:space:]]+).*|\1|p')
		for _ in $(seq 600); do
			st=$(curl -s -H "Authorization: Bearer $(cat "$tmp/token")" "$url$loc" | $PY -c 'import json,sys; print(json.load(sys.stdin).get("status"))' 2>/dev/null)
			case $st in done|failed|cancelled) break ;; esac
			sleep 0.1
		done
		check '[ "$st" = done ]' "daemon: the surrogate job with the solver is done ($st)"
		check '[ "$(sort -u "$tmp"/dsig/sigs-* 2>/dev/null | tr -d "\t")" = "$(printf "SigBlk:0000000000000000\nSigIgn:0000000000000000")" ]' \
			"daemon: no signal blocked or ignored in the solver ($(sort -u "$tmp"/dsig/sigs-* 2>/dev/null | tr "\t\n" "  "))"
	else
		bad "daemon did not start: $(tail -n 3 "$tmp/d.log")"
	fi
fi

finish
