#!/usr/bin/env bash
# The CLI's results agree with the documentation (issue 11):
#  - max_deformation_m as README and `crashpulse models` (metric_notes)
#    define it per model, and README's metrics table names every metric;
#  - the sensitivity example reproduces docs/kamal.md's table.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

# max_deformation_m as documented per model (README, `crashpulse models`
# metric_notes): on eidv x_v - x_b, the extended stroke excluded; on bl x_v.
# Compared with the pulse arrays sample by sample, within 1e-6 relative:
# the pulse arrays are printed to 7 significant digits (api/result.c)
"$B" models >"$tmp/models.json"
for m in eidv bl; do
	echo "{\"model\": \"$m\", \"speed_kmh\": 56, \"pulse\": true}" | "$B" run - >"$tmp/def_$m.json" 2>/dev/null
done
python3 - "$tmp/models.json" "$tmp/def_eidv.json" "$tmp/def_bl.json" README.md <<'PY' && ok || bad "max_deformation_m per model as documented"
import json, sys
models = {m["id"]: m for m in json.load(open(sys.argv[1]))["models"]}
e, b = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
pe, pb = e["pulse"], b["pulse"]
xe = max(v - x for v, x in zip(pe["vehicle_x_m"], pe["bumper_x_m"]))
near = lambda a, w: abs(a - w) <= 1e-6 * abs(w)
ok = (near(e["metrics"]["max_deformation_m"], xe) and near(b["metrics"]["max_deformation_m"], max(pb["vehicle_x_m"]))
      and max(pe["vehicle_x_m"]) > xe + 0.05        # the stroke is really left out
      and "x_vehicle - x_bumper" in models["eidv"]["metric_notes"]["max_deformation_m"]
      and "x_bumper" not in models["bl"]["metric_notes"]["max_deformation_m"])
readme = open(sys.argv[4]).read()
names = [m["name"] for m in json.load(open(sys.argv[1]))["metrics"]]
missing = [n for n in names if not n.endswith(("_t_s", "_t1_s", "_t2_s")) and "`%s`" % n not in readme]
if missing:
    print("README metrics table misses", missing)
sys.exit(0 if ok and not missing else 1)
PY
# the sensitivity example reproduces docs/kamal.md's table: every cell
# within 2e-3 relative (the table prints 4 significant digits)
"$B" sensitivity docs/examples/sensitivity_kamal_eidv.json >"$tmp/sens.json" 2>/dev/null
python3 - "$tmp/sens.json" docs/kamal.md <<'PY' && ok || bad "the sensitivity example gives docs/kamal.md's table"
import json, re, sys
r = json.load(open(sys.argv[1]))
doc = open(sys.argv[2]).read()
table = doc[doc.index("<!-- sens -->"):doc.index("<!-- /sens -->")]
steps = [-15, -10, -5, 0, 5, 10, 15]
got = {(x["factor"], x["step_pct"]): x["metrics"] for x in r["rows"]}
cells = 0
for line in table.splitlines():
    m = re.match(r"\| (\w+) \| (\w+) \| (.*) \|$", line)
    if not m or m.group(1) == "factor":
        continue
    for st, v in zip(steps, m.group(3).split(" | ")):
        want, have = float(v), got[(m.group(1), float(st))][m.group(2)]
        cells += 1
        if abs(have - want) > 2e-3 * abs(want):
            print("%s %s %+d%%: %g, table %g" % (m.group(1), m.group(2), st, have, want))
            sys.exit(1)
sys.exit(0 if cells == 84 and r["invalid_runs"] == 0 else 1)
PY
# `crashpulse --help` lists every exit status cli/cli.h defines and README
# promises: 0, 1, 2, 3 and 130
"$B" --help >"$tmp/help.txt" 2>&1
miss=""
for c in '0 ok' '1 failure' '2 bad input' '3 an optimisation' '130 interrupted'; do
	tr '\n' ' ' <"$tmp/help.txt" | grep -q "$c" || miss="$miss '$c'"
done
[ -z "$miss" ] && ok "--help lists exit statuses 0/1/2/3/130" || bad "--help misses exit statuses:$miss"
# and every row of the algorithm table (optim/algo.c) in optimize's line
miss=""
for a in $(sed -nE 's/^\t\{"([a-z0-9]+)", [0-9].*/\1/p' optim/algo.c); do
	grep -E '^ *crashpulse optimize' "$tmp/help.txt" | grep -qE "[(, ]$a[,;)]" || miss="$miss $a"
done
[ -z "$miss" ] && ok "--help names every algorithm" || bad "--help's optimize line misses:$miss"
finish
