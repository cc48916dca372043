#!/usr/bin/env bash
# The per-speed table of docs/optim.md: for EIDV (config 1 ranges of SPEC 3:
# lambda1, lambda2 in [0.1, 0.3], mu1 in [0.1, 2], mu2 in [0.1, 5]) at
# 35-80 km/h in steps of 5, the HIC15-optimal and the deformation-optimal
# design under the constraints of the SPEC 6 example (HIC15 <= 350,
# deformation <= 0.55 m), each found by `crashpulse optimize` with
# algorithm hybrid (GA, then SLSQP from its best).  A speed where no
# design meets the constraints is marked and solved without them.
# Prints a Markdown table.  Never fails.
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
run() { # OBJECTIVE with|without
	local cc=$CONS
	[ "$2" = without ] && cc='"constraints": []'
	echo "{\"model\": \"eidv\", \"speeds_kmh\": $SPEEDS, $VARS, $cc, \"algorithm\": \"hybrid\", \"objectives\": [\"$1\"], \"population\": $POP, \"generations\": $GEN, \"seed\": 1}" >"$tmp/$1.$2.json"
	"$BUILD/crashpulse" optimize "$tmp/$1.$2.json" --workers "$W" --quiet \
		>"$tmp/$1.$2.out" 2>"$tmp/$1.$2.err" ||
		echo "optim_speeds: $1 $2 failed: $(tail -n 2 "$tmp/$1.$2.err")" >&2
}
for obj in hic15 max_deformation_m; do
	run $obj with
	# the unconstrained problem only where some speed has no feasible design
	grep -q '"feasible":false' "$tmp/$obj.with.out" && run $obj without
done
$PY - "$tmp" <<'PY'
import json, sys, os
d = sys.argv[1]
def load(n):
    try:
        return json.load(open(os.path.join(d, n)))
    except Exception:
        return None
H, Hn = load("hic15.with.out"), load("hic15.without.out")
D, Dn = load("max_deformation_m.with.out"), load("max_deformation_m.without.out")
if not H or not D:
    print("optim_speeds: no results"); sys.exit(0)
def row(res, resn, i):
    b = res["speeds"][i]["best"]
    mark = ""
    if not b["feasible"] and resn:
        b = resn["speeds"][i]["best"]
        mark = " (infeasible with the constraints: unconstrained)"
    x, m = b["design"], b["metrics"]
    return "%.3f | %.3f | %.3f | %.3f | %.2f | %.4f%s" % (
        x["lambda1"], x["lambda2"], x["mu1"], x["mu2"], m["hic15"],
        m["max_deformation_m"], mark)
print("| km/h | HIC15-optimal: λ1 | λ2 | μ1 | μ2 | HIC15 | def (m) "
      "| deformation-optimal: λ1 | λ2 | μ1 | μ2 | HIC15 | def (m) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for i, s in enumerate(H["speeds"]):
    print("| %g | %s | %s |" % (s["speed_kmh"], row(H, Hn, i), row(D, Dn, i)))
print()
print("evaluations: %d + %d (with constraints), wall %.0f s + %.0f s" % (
    H["evaluations"], D["evaluations"], H["wall_s"], D["wall_s"]))
PY
exit 0
