#!/usr/bin/env bash
# make bench: figures, and ratios against peers run on the same machine in
# the same run.  Never fails the build: a missing peer is reported.
set -u
cd "$(dirname "$0")/.."
B=${BUILD:-build}
SECS=${BENCH_SECONDS:-5}
CORES=$(nproc)
echo "== crashpulse benchmarks ($(date -u +%FT%TZ), $CORES cores, $(uname -m)) =="
echo "machine load at the start: $(uptime | sed 's/.*load average/load average/')"
echo
echo "-- simulations/s (full run: default integrator, 10 kHz sampling, every metric) --"
res=$(mktemp)
for m in bl eidv; do
	"$B"/bench/sims "$m" 56 "$SECS" 1 | tee -a "$res"
	"$B"/bench/sims "$m" 56 "$SECS" "$CORES" | tee -a "$res"
done
echo
echo "-- load cases (SPEC 12): us per run into the wall, head-on against itself and a 2400 kg bl, MPDB, ODB --"
"$B"/bench/loadcase "${BENCH_LOADCASE_SECONDS:-1}" bl eidv kamal | tee -a "$res"
ours=$(awk '/^bl threads=1 /{for(i=1;i<=NF;i++) if($i ~ /^us_per_run=/){split($i,a,"="); print a[2]}}' "$res")
echo
echo "-- integrators: us per simulation (solve + every metric; solve alone) on one thread, dopri5 and cvode taking turns --"
"$B"/bench/solvers "${BENCH_SOLVER_SECONDS:-2}" bl id iv ed eidv evis kamal kamal_iv kamal_eidv | tee -a "$res"
field() { # field MODEL INTEGRATOR NAME: a value from the solvers lines
	awk -v m="model=$1" -v g="integrator=$2" -v f="$3" '$1 == m && $2 == g {
		for (i = 1; i <= NF; i++) if (index($i, f "=") == 1) { split($i, a, "="); print a[2] } }' "$res"
}
dp_sim=$(field bl dopri5 us_per_sim)
dp_cpu=$(field bl dopri5 cpu_us_per_sim)
dp_solve=$(field bl dopri5 us_per_solve)
echo
echo "-- peer, the floor: the same bl model as a numba Dormand-Prince 5(4), ODE + 10 kHz dense output only --"
if floor=$(/usr/bin/python3 bench/peer_numba_bl.py "$SECS" 2>&1); then
	echo "$floor"
	fl=$(echo "$floor" | sed -nE 's/.* us_per_run=([0-9.]+).*/\1/p')
	flc=$(echo "$floor" | sed -nE 's/.*cpu_us_per_run=([0-9.]+).*/\1/p')
	awk -v a="$dp_sim" -v c="$dp_cpu" -v s="$dp_solve" -v f="$fl" -v fc="$flc" 'BEGIN{
		printf "ratio: crashpulse bl (dopri5, full metrics) / numba floor = %.2f wall, %.2f CPU (target <= 2); solve alone %.2f wall\n", a/f, c/fc, s/f}'
else
	echo "peer unavailable: $floor"
fi
echo
echo "-- bl through \`crashpulse sweep --workers 1\` (JSON Lines written to a file), against the numba floor above --"
# issue 24: the whole path -- grid, run, metrics, validity, the streamed
# line -- per run; the default (every metric) and a "metrics" list that
# needs no HIC and no pulse criterion (the runs leave them out)
spec=$(mktemp) out=$(mktemp)
for lim in "" ', "metrics": ["max_deformation_m", "peak_vehicle_decel_g"]'; do
	printf '{"model":"bl","speed_kmh":56,"grid":{"speed_kmh":{"from":30,"to":70,"step":0.002}}%s}\n' "$lim" >"$spec"
	n=20001
	t=$( { TIMEFORMAT='%R %U %S'; time "$B"/crashpulse sweep "$spec" --workers 1 -o "$out" >/dev/null 2>&1; } 2>&1 )
	awk -v t="$t" -v n="$n" -v f="${fl:-0}" -v fc="${flc:-0}" -v l="${lim:+metrics list}" 'BEGIN{
		split(t, a, " "); w = a[1] * 1e6 / n; c = (a[2] + a[3]) * 1e6 / n;
		printf "bl sweep --workers 1 (%s): %d runs, %.1f us per run wall, %.1f CPU", l ? l : "every metric", n, w, c
		if (f > 0) printf "; / numba floor = %.2f wall, %.2f CPU (target <= 2)", w / f, c / fc
		printf "\n" }'
done
rm -f "$spec" "$out"
echo
echo "-- peer: the same bl model in SciPy solve_ivp (rtol 1e-6, 10 kHz t_eval, same HIC) --"
if peer=$(/usr/bin/python3 bench/peer_scipy_bl.py "$SECS" 2>&1); then
	echo "$peer"
	theirs=$(echo "$peer" | sed -nE 's/.*us_per_run=([0-9.]+).*/\1/p')
	awk -v a="$theirs" -v b="$ours" 'BEGIN{printf "ratio: SciPy / crashpulse bl (sim_run) = %.1f per simulation on one core (target 100)\n", a/b}'
	awk -v a="$theirs" -v b="$dp_sim" 'BEGIN{printf "ratio: SciPy / crashpulse bl (dopri5, solve + metrics) = %.1f\n", a/b}'
else
	echo "peer unavailable: $peer"
fi
echo
echo "-- damping study: id model, alpha, beta, gamma each 1..25 step 0.5 (117,649 runs), $CORES workers --"
spec=$(mktemp)
cat >"$spec" <<'J'
{"model":"id","speed_kmh":56,"grid":{"alpha":{"from":1,"to":25,"step":0.5},"beta":{"from":1,"to":25,"step":0.5},"gamma":{"from":1,"to":25,"step":0.5}}}
J
start=$(date +%s.%N)
"$B"/crashpulse sweep "$spec" --workers "$CORES" >/dev/null 2>&1
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" 'BEGIN{printf "damping study: 117649 runs in %.1f s (%.0f runs/s; target < 12 s)\n", e-s, 117649/(e-s)}'
echo "machine load after the damping study: $(uptime | sed 's/.*load average/load average/')"
rm -f "$spec" "$res"
# BENCH_EXTRAS: the further benchmarks to run (default all of them; e.g.
# BENCH_EXTRAS=bench/optim.sh for the issue-24 figures alone)
for extra in ${BENCH_EXTRAS-bench/http.sh bench/optim.sh bench/optim_quality.sh bench/kamal.sh bench/slurm.sh bench/surface.sh}; do
	if [ -x "$extra" ]; then echo; BUILD="$B" "$extra" || echo "($extra did not complete)"; fi
done
exit 0
