#!/usr/bin/env bash
# Optimiser quality (issue 24): per algorithm, how often it reaches the
# best-known answer within a stated tolerance, and its evaluations.
#  1. The docs' "most energy absorbed" problem (docs/optim.md: eidv, lambda1,
#     lambda2 in [0.1, 0.3], mu1 in [0.1, 2], mu2 in [0.1, 5], HIC15 <= 350,
#     deformation <= 0.55 m, maximise addon_energy_ratio) at several speeds.
#     The best-known comes from dense grids run here (part of the bench):
#     a coarse 4-D grid (5 x 5 x 11 x 99 = 27,225 runs), then a fine grid of
#     5 x 5 x 6 x 51 = 7,650 runs one coarse step around its best; the
#     best-known is the better of the fine grid and every run below.
#     "reached": feasible and valid, muE >= best-known - TOL (0.02 points).
#  2. Analytic problems with known optima and NSGA-II's fronts against the
#     true fronts of ZDT1, ZDT2 and DTLZ2 (bench/optim_quality.c).
# Never fails.
#   OPTQ_SPEEDS ("40 50 60")  OPTQ_SEEDS (3)  OPTQ_TOL (0.02)
#   OPTQ_ALGOS ("sqp ga hybrid de")  OPTQ_WORKERS (nproc)
set -u
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
SPEEDS=${OPTQ_SPEEDS:-40 50 60}
SEEDS=${OPTQ_SEEDS:-3}
TOL=${OPTQ_TOL:-0.02}
ALGOS=${OPTQ_ALGOS:-sqp ga hybrid de}
W=${OPTQ_WORKERS:-$(nproc)}
PY=/usr/bin/python3
CP="$BUILD/crashpulse"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "-- optimiser quality: analytic problems and fronts (bench/optim_quality.c) --"
if [ -x "$BUILD/bench/optim_quality" ]; then
	"$BUILD/bench/optim_quality" 5 || echo "optim_quality: failed"
else
	echo "optim_quality: $BUILD/bench/optim_quality missing (make binaries)"
fi
echo
echo "-- optimiser quality: the docs' energy problem (eidv, maximise addon_energy_ratio), speeds $SPEEDS km/h, seeds 1..$SEEDS, tolerance $TOL points --"
[ -x "$CP" ] || { echo "optim_quality: $CP missing"; exit 0; }
best_of() { # best_of FILE.jsonl: "muE l1 l2 m1 m2" of the best feasible valid row
	$PY -c '
import json, sys
b = None
for l in open(sys.argv[1]):
    r = json.loads(l); m = r["metrics"]; s = r["scenario"]
    if r["valid"] and m["hic15"] <= 350 and m["max_deformation_m"] <= 0.55:
        if b is None or m["addon_energy_ratio"] > b[0]:
            b = (m["addon_energy_ratio"], s["lambda1"], s["lambda2"], s["mu1"], s["mu2"])
print(" ".join(repr(v) for v in b) if b else "nan 0 0 0 0")' "$1"
}
for v in $SPEEDS; do
	t0=$(date +%s.%N)
	cat >"$tmp/coarse.json" <<J
{"model":"eidv","speed_kmh":$v,"grid":{"lambda1":{"from":0.1,"to":0.3,"step":0.05},"lambda2":{"from":0.1,"to":0.3,"step":0.05},"mu1":{"from":0.1,"to":2,"step":0.19},"mu2":{"from":0.1,"to":5,"step":0.05}}}
J
	"$CP" sweep "$tmp/coarse.json" --workers "$W" >"$tmp/coarse.jsonl" 2>/dev/null
	read -r c_mu c_l1 c_l2 c_m1 c_m2 <<<"$(best_of "$tmp/coarse.jsonl")"
	# the fine grid: one coarse step either side, clipped to the box
	$PY - "$v" "$c_l1" "$c_l2" "$c_m1" "$c_m2" >"$tmp/fine.json" <<'PY'
import json, sys
v, l1, l2, m1, m2 = map(float, sys.argv[1:])
def ax(c, h, lo, hi, n):
    a, b = max(lo, c - h), min(hi, c + h)
    return [a + (b - a) * k / (n - 1) for k in range(n)]
print(json.dumps({"model": "eidv", "speed_kmh": v, "grid": {
    "lambda1": ax(l1, 0.05, 0.1, 0.3, 5), "lambda2": ax(l2, 0.05, 0.1, 0.3, 5),
    "mu1": ax(m1, 0.19, 0.1, 2, 6), "mu2": ax(m2, 0.05, 0.1, 5, 51)}}))
PY
	"$CP" sweep "$tmp/fine.json" --workers "$W" >"$tmp/fine.jsonl" 2>/dev/null
	read -r g_mu g_l1 g_l2 g_m1 g_m2 <<<"$(best_of "$tmp/fine.jsonl")"
	t1=$(date +%s.%N)
	awk -v v="$v" -v c="$c_mu" -v g="$g_mu" -v a="$g_l1" -v b="$g_l2" -v m="$g_m1" -v n="$g_m2" -v s="$t0" -v e="$t1" 'BEGIN{
		printf "%s km/h grids: coarse best muE %.4f %%, fine best %.4f %% at lambda1 %.4g lambda2 %.4g mu1 %.4g mu2 %.4g (34,875 runs, %.1f s)\n", v, c, g, a, b, m, n, e-s}'
	for a in $ALGOS; do
		for s in $(seq 1 "$SEEDS"); do
			cat >"$tmp/p.json" <<J
{"model":"eidv","speed_kmh":$v,"algorithm":"$a","seed":$s,"objectives":["-addon_energy_ratio"],
 "variables":{"lambda1":[0.1,0.3],"lambda2":[0.1,0.3],"mu1":[0.1,2],"mu2":[0.1,5]},
 "constraints":[{"metric":"hic15","max":350},{"metric":"max_deformation_m","max":0.55}]}
J
			ts=$(date +%s.%N)
			"$CP" optimize "$tmp/p.json" --workers "$W" 2>/dev/null >"$tmp/r.json"
			te=$(date +%s.%N)
			$PY -c '
import json, sys
r = json.load(open(sys.argv[1])); b = r["best"]; d = b["design"]
print(sys.argv[2], sys.argv[3], repr(b["metrics"]["addon_energy_ratio"] if b["feasible"] and b["valid"] else float("nan")),
      r["evaluations"], r["simulations"], d["mu2"], float(sys.argv[5]) - float(sys.argv[4]))' \
				"$tmp/r.json" "$a" "$s" "$ts" "$te" >>"$tmp/runs.$v" 2>/dev/null ||
				echo "$a $s nan 0 0 0 0" >>"$tmp/runs.$v"
		done
	done
	$PY - "$tmp/runs.$v" "$g_mu" "$TOL" "$v" <<'PY'
import math, sys
rows = [l.split() for l in open(sys.argv[1])]
grid, tol, v = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
best = max([grid] + [float(r[2]) for r in rows if not math.isnan(float(r[2]))])
print(f"{v} km/h best-known muE {best:.4f} % (fine grid {grid:.4f} %); reached: >= {best - tol:.4f} %")
algos = []
for r in rows:
    if r[0] not in algos: algos.append(r[0])
for a in algos:
    rs = [r for r in rows if r[0] == a]
    mu = [float(r[2]) for r in rs]
    hit = sum(1 for m in mu if not math.isnan(m) and m >= best - tol)
    ev = sum(int(r[3]) for r in rs) / len(rs)
    sims = sum(int(r[4]) for r in rs) / len(rs)
    wall = sum(float(r[6]) for r in rs) / len(rs)
    print(f"{v} km/h {a:7s} reached {hit}/{len(rs)}  muE " + " ".join(f"{m:.4f}" for m in mu) +
          f"  mu2 " + " ".join(f"{float(r[5]):.3f}" for r in rs) +
          f"  evaluations {ev:.0f} (simulations {sims:.0f}), {wall:.1f} s a run")
PY
done
exit 0
