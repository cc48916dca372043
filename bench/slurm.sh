#!/usr/bin/env bash
# Slurm sizing figures for docs/cluster.md (make bench; never fails):
#  - scheduling overhead per array task: an array of 16 tasks of one run
#    each; overhead = wall x task slots / tasks (the slot time a task costs
#    beyond its work; the slots are the node's CPUs);
#  - runs/s per shard size: bl at 56 km/h (default end time), one task
#    per CPU, shard sizes 1,000 / 10,000 / 40,000 runs, against the local
#    run of the same grid on every core;
#  - the speed-up of a 4-shard array against the local run (40,000 runs);
#  - a 30-point design of experiments, local against a 3-task array.
# Runs against the cluster sinfo answers for, else brings up the
# single-node test cluster (tests/slurm/cluster.sh; root, slurm-wlm and
# munge installed), else says it is skipped.
set -u
cd "$(dirname "$0")/.."
B=${BUILD:-build}
CP=$PWD/$B/crashpulse
CORES=$(nproc)
export CRASHPULSE_SLURM_POLL_S=${CRASHPULSE_SLURM_POLL_S:-0.5}
echo "-- Slurm job arrays (bench/slurm.sh; squeue polled every ${CRASHPULSE_SLURM_POLL_S} s) --"
tmp=$(mktemp -d /tmp/crashpulse-bench-slurm.XXXXXX)
chmod 755 "$tmp"
own=0
if ! sinfo -h >/dev/null 2>&1; then
	if [ "$(id -u)" = 0 ] && command -v slurmctld >/dev/null && command -v munged >/dev/null; then
		. tests/slurm/cluster.sh
		if slurm_up "$tmp/cluster"; then
			own=1
		else
			echo "skipped: the single-node test cluster did not come up"
			slurm_down
			rm -rf "$tmp"
			exit 0
		fi
	else
		echo "skipped: no Slurm cluster answers (sinfo) and none can be started here"
		rm -rf "$tmp"
		exit 0
	fi
fi
trap '[ $own = 1 ] && slurm_down; rm -rf "$tmp"' EXIT
slots=$(sinfo -h -o %C | awk -F/ '{print $4}' | head -n 1)
slots=${slots:-$CORES}
echo "cluster: $(sinfo -h -o '%P %D node(s) %c CPUs/node' | head -n 1), $slots task slots"

now() { date +%s.%N; }
spec() { # N: a grid of N bl runs
	awk -v n="$1" 'BEGIN{printf "{\"model\":\"bl\",\"speed_kmh\":56,\"grid\":{\"speed_kmh\":{\"from\":10,\"to\":%.6f,\"step\":%.8f}}}\n", 10 + 100 * (n - 1) / n, 100 / n}'
}
slurm_run() { # SPEC SHARDS -> seconds
	local t0 t1
	rm -rf "$tmp/w"
	t0=$(now)
	"$CP" sweep "$1" --executor slurm --work-dir "$tmp/w" --shards "$2" >"$tmp/out" 2>/dev/null
	t1=$(now)
	awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.2f", b - a}'
}
local_run() { # SPEC -> seconds
	local t0 t1
	t0=$(now)
	"$CP" sweep "$1" --workers "$CORES" >"$tmp/out" 2>/dev/null
	t1=$(now)
	awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.2f", b - a}'
}

spec 16 >"$tmp/s16.json"
w=$(slurm_run "$tmp/s16.json" 16)
awk -v w="$w" -v s="$slots" 'BEGIN{printf "overhead: 16 tasks of 1 run in %.2f s -> %.2f s per array task (wall x %d slots / 16)\n", w, w * s / 16, s}'
echo
echo "| shard size (runs) | tasks | array wall (s) | array runs/s | local runs/s ($CORES workers) |"
echo "|---|---|---|---|---|"
for size in 1000 10000 40000; do
	n=$((size * slots))
	spec "$n" >"$tmp/s.json"
	w=$(slurm_run "$tmp/s.json" "$slots")
	l=$(local_run "$tmp/s.json")
	awk -v n="$n" -v w="$w" -v l="$l" -v s="$size" -v t="$slots" \
		'BEGIN{printf "| %d | %d | %.2f | %.0f | %.0f |\n", s, t, w, n / w, n / l}'
done
echo
spec 40000 >"$tmp/s4.json"
l=$(local_run "$tmp/s4.json")
w=$(slurm_run "$tmp/s4.json" 4)
cmp -s "$tmp/out" <("$CP" sweep "$tmp/s4.json" --workers "$CORES" 2>/dev/null) && same="byte-identical" || same="DIFFERENT"
awk -v l="$l" -v w="$w" -v s="$same" \
	'BEGIN{printf "speed-up: 40000 runs, local %.2f s, 4-shard array %.2f s -> %.2fx (output %s)\n", l, w, l / w, s}'

# a design of experiments on the array: the 30-point D-optimal design of
# tests/slurm/run_slurm.sh (4 variables, quadratic), 3 tasks against the
# local doe; the design points are milliseconds of work, so this is the
# fixed cost of sending a design to the scheduler
cat >"$tmp/doe.json" <<'J'
{"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56,
 "variables": {"lambda2": [0.09, 0.11], "mu2": [2.75, 4.12], "lambda1": [0.27, 0.33], "mu1": [1.8, 2.2]},
 "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
 "surrogate": {"design": {"type": "d-optimal", "points": 30, "seed": 1}, "surface": "quadratic"}}
J
t0=$(now)
"$CP" doe "$tmp/doe.json" --workers "$CORES" --quiet >"$tmp/doe_local.json" 2>/dev/null
t1=$(now)
rm -rf "$tmp/wd"
"$CP" doe "$tmp/doe.json" --quiet --executor slurm --work-dir "$tmp/wd" --shards 3 >"$tmp/doe_slurm.json" 2>/dev/null
t2=$(now)
cmp -s "$tmp/doe_local.json" "$tmp/doe_slurm.json" && same="byte-identical" || same="DIFFERENT"
awk -v a="$t0" -v b="$t1" -v c="$t2" -v s="$same" \
	'BEGIN{printf "doe: 30 design points, local %.2f s, 3-task array %.2f s (output %s)\n", b - a, c - b, s}'
