#!/usr/bin/env bash
# The per-speed table of docs/optim.md: for EIDV (config 1 ranges of SPEC 3:
# lambda1, lambda2 in [0.1, 0.3], mu1 in [0.1, 2], mu2 in [0.1, 5]) at
# 35-80 km/h in steps of 5, the HIC15-optimal and the deformation-optimal
# design under the constraints of the SPEC 6 example (HIC15 <= 350,
# deformation <= 0.55 m).  Each is the better of two `crashpulse optimize`
# runs: hybrid (GA, then SLSQP from its best) and sqp (8 random starts) --
# HIC15 is a maximum over windows, so its landscape has kinks where a
# single local search can stall.  A speed where no design meets the
# constraints is marked and solved without them.  Prints a Markdown table.
# Never fails.
#   SPEEDS_POP (40)  SPEEDS_GEN (40)  SPEEDS_WORKERS (all cores)
set -u
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
POP=${SPEEDS_POP:-40}
GEN=${SPEEDS_GEN:-40}
W=${SPEEDS_WORKERS:-$(nproc)}
SPEEDS="[35, 40, 45, 50, 55, 60, 65, 70, 75, 80]"
VARS='"variables": {"lambda1": [0.1, 0.3], "lambda2": [0.1, 0.3], "mu1": [0.1, 2], "mu2": [0.1, 5]}'
CONS='"constraints": [{"metric": "hic15", "max": 350}, {"metric": "max_deformation_m", "max": 0.55}]'
run() { # OBJECTIVE ALGORITHM with|without
	local cc=$CONS
	[ "$3" = without ] && cc='"constraints": []'
	echo "{\"model\": \"eidv\", \"speeds_kmh\": $SPEEDS, $VARS, $cc, \"algorithm\": \"$2\", \"objectives\": [\"$1\"], \"population\": $POP, \"generations\": $GEN, \"seed\": 1}" >"$tmp/$1.$2.$3.json"
	"$BUILD/crashpulse" optimize "$tmp/$1.$2.$3.json" --workers "$W" --quiet \
		>"$tmp/$1.$2.$3.out" 2>"$tmp/$1.$2.$3.err" ||
		echo "optim_speeds: $1 $2 $3 failed: $(tail -n 2 "$tmp/$1.$2.$3.err")" >&2
}
for obj in hic15 max_deformation_m; do
	for alg in hybrid sqp; do
		run $obj $alg with
		# unconstrained only where some speed has no feasible design
		grep -q '"feasible":false' "$tmp/$obj.$alg.with.out" && run $obj $alg without
	done
done
$PY - "$tmp" <<'PY'
import json, sys, os
d = sys.argv[1]
def load(n):
    try:
        return json.load(open(os.path.join(d, n)))
    except Exception:
        return None
res = {(o, a, c): load("%s.%s.%s.out" % (o, a, c)) for o in ("hic15", "max_deformation_m")
       for a in ("hybrid", "sqp") for c in ("with", "without")}
def best(obj, i):
    """The better feasible optimum of hybrid and sqp at speed i."""
    for c in ("with", "without"):
        cand = []
        for a in ("hybrid", "sqp"):
            r = res[(obj, a, c)]
            if r and r["speeds"][i]["best"]["feasible"]:
                cand.append((r["speeds"][i]["best"]["metrics"][obj], a, r["speeds"][i]["best"]))
        if cand:
            v, a, b = min(cand, key=lambda t: t[0])
            return b, a, c
    return None, None, None
def row(obj, i):
    b, a, c = best(obj, i)
    if not b:
        return " | ".join(["–"] * 7)
    x, m = b["design"], b["metrics"]
    mark = "" if c == "with" else " (no feasible design: unconstrained)"
    return "%.3f | %.3f | %.3f | %.3f | %.2f | %.4f | %s%s" % (
        x["lambda1"], x["lambda2"], x["mu1"], x["mu2"], m["hic15"],
        m["max_deformation_m"], a, mark)
H = res[("hic15", "hybrid", "with")] or res[("hic15", "sqp", "with")]
if not H:
    print("optim_speeds: no results"); sys.exit(0)
print("| km/h | HIC15-optimal: λ1 | λ2 | μ1 | μ2 | HIC15 | def (m) | by "
      "| deformation-optimal: λ1 | λ2 | μ1 | μ2 | HIC15 | def (m) | by |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for i, s in enumerate(H["speeds"]):
    print("| %g | %s | %s |" % (s["speed_kmh"], row("hic15", i), row("max_deformation_m", i)))
print()
ev = sum(r["evaluations"] for r in res.values() if r)
wall = sum(r["wall_s"] for r in res.values() if r)
print("%d evaluations in %.0f s" % (ev, wall))
PY
exit 0
