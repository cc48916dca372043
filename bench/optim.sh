#!/usr/bin/env bash
# Optimisation benchmark (issue 4): NSGA-II, population 100 x 100
# generations, on the EIDV problem of SPEC 6 at 50 km/h (config 1 ranges,
# HIC15 <= 350, deformation <= 0.55 m) with our engine on 1 and 2 threads,
# and DEAP's NSGA-II (Debian python3-deap) driving a SciPy solve_ivp model
# of the same problem (bench/optim_deap.py, checked against ours to ~1e-6)
# with the same budget on 2 processes, in the same run.  Prints wall times,
# the time ratio and both fronts' hypervolume against the same reference
# point (350, 0.55).  Targets: < 1.5 s on 2 cores (issue 24), hypervolume
# >= DEAP's.  Also the same problem with "metrics": ["hic15"] (issue 24:
# its runs compute only HIC and the always-computed peaks; the same
# front) on 2 threads.
# Never fails.
#   OPTIM_BENCH_POP (100)  OPTIM_BENCH_GEN (100)  OPTIM_BENCH_SPEED (50)
#   OPTIM_BENCH_DEAP (1; 0 skips the peer, which takes minutes)
#   OPTIM_BENCH_DEAP_SAVE=FILE keeps the peer's result; OPTIM_BENCH_DEAP_JSON=FILE
#   uses one kept earlier instead of running it (its front and hypervolume do
#   not depend on the machine; its wall time is that earlier run's, said so)
set -u
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
POP=${OPTIM_BENCH_POP:-100}
GEN=${OPTIM_BENCH_GEN:-100}
SPEED=${OPTIM_BENCH_SPEED:-50}
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "-- optimisation: NSGA-II ${POP}x${GEN} on eidv at ${SPEED} km/h --"
if [ ! -x "$BUILD/bench/nsga2_bench" ]; then
	echo "optim: $BUILD/bench/nsga2_bench missing (make binaries)"
	exit 0
fi
"$BUILD/bench/nsga2_bench" --speed "$SPEED" --pop "$POP" --gen "$GEN" \
	--threads 1,2 >"$tmp/ours.jsonl" 2>"$tmp/ours.err" ||
	echo "optim: nsga2_bench failed: $(tail -n 3 "$tmp/ours.err")"
"$BUILD/bench/nsga2_bench" --speed "$SPEED" --pop "$POP" --gen "$GEN" \
	--threads 2 --metrics hic15 >"$tmp/ours_m.jsonl" 2>>"$tmp/ours.err" || :
deap_ok=0
if [ -n "${OPTIM_BENCH_DEAP_JSON:-}" ] && [ -s "$OPTIM_BENCH_DEAP_JSON" ]; then
	cp "$OPTIM_BENCH_DEAP_JSON" "$tmp/deap.json" && deap_ok=1
	echo "optim: DEAP peer's result read from $OPTIM_BENCH_DEAP_JSON (run $(date -u -r "$OPTIM_BENCH_DEAP_JSON" +%FT%TZ); its wall time is that run's)"
elif [ "${OPTIM_BENCH_DEAP:-1}" != 0 ] && $PY -c 'import deap, scipy' 2>/dev/null; then
	$PY bench/optim_deap.py --speed "$SPEED" --pop "$POP" --gen "$GEN" \
		--workers 2 >"$tmp/deap.json" 2>"$tmp/deap.err" && deap_ok=1 ||
		echo "optim: DEAP peer failed: $(tail -n 3 "$tmp/deap.err")"
else
	echo "optim: DEAP peer skipped (python3-deap/python3-scipy missing or OPTIM_BENCH_DEAP=0)"
fi
[ $deap_ok = 1 ] || : >"$tmp/deap.json"
[ $deap_ok = 1 ] && [ -n "${OPTIM_BENCH_DEAP_SAVE:-}" ] && cp "$tmp/deap.json" "$OPTIM_BENCH_DEAP_SAVE"
$PY - "$tmp/ours.jsonl" "$tmp/deap.json" "$tmp/ours_m.jsonl" <<'PY' || echo "optim: could not summarise"
import json, sys
ours = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
try:
    lim = [json.loads(l) for l in open(sys.argv[3]) if l.strip()]
except Exception:
    lim = []
try:
    deap = json.load(open(sys.argv[2]))
except Exception:
    deap = None
by = {r["threads"]: r for r in ours}
for t in sorted(by):
    r = by[t]
    print("crashpulse nsga2  %d thread%s  %7.2f s  %6d evaluations (%d simulated)  "
          "%3d front points  hypervolume %.4f" % (
              t, "" if t == 1 else "s", r["wall_s"], r["evaluations"],
              r["simulations"], len(r["front"]), r["hypervolume"]))
if 1 in by and 2 in by:
    print("speed-up 1 -> 2 threads: %.2fx" % (by[1]["wall_s"] / by[2]["wall_s"]))
if 2 in by:
    print("target < 1.5 s on 2 cores: %s (%.2f s)" % (
        "met" if by[2]["wall_s"] < 1.5 else "NOT met", by[2]["wall_s"]))
for r in lim:
    same = 2 in by and r["front"] == by[2]["front"]
    print("crashpulse nsga2  2 threads, \"metrics\": [\"hic15\"]  %7.2f s  %6d evaluations  "
          "hypervolume %.4f  front %s  (target < 1.5 s: %s)" % (
              r["wall_s"], r["evaluations"], r["hypervolume"],
              "the same" if same else "DIFFERS", "met" if r["wall_s"] < 1.5 else "NOT met"))
if deap:
    print("%s  %d processes  %7.2f s  %6d evaluations  %3d front points  "
          "hypervolume %.4f" % (deap["peer"], deap["workers"], deap["wall_s"],
                                deap["evaluations"], len(deap["front"]),
                                deap["hypervolume"]))
    if 2 in by:
        r = by[2]
        print("time ratio DEAP/SciPy : crashpulse (2 cores each): %.1fx" % (
            deap["wall_s"] / r["wall_s"]))
        print("hypervolume crashpulse / DEAP: %.4f (target >= 1: %s); reference point %s" % (
            r["hypervolume"] / deap["hypervolume"] if deap["hypervolume"] else float("inf"),
            "met" if r["hypervolume"] >= deap["hypervolume"] else "NOT met",
            r["reference_point"]))
PY
exit 0
