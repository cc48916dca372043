#!/usr/bin/env bash
# The examples of docs/surrogate.md for issue 23 from the command line:
# the sequential kamal_eidv study ends (exit 0) with a feasible verified
# design where the single stage exits 3; the robustness example on eidv
# answers the documented shape (metrics, probabilities with intervals
# holding p, sobol) with the documented figures (P(HIC15 > 35) 0.048,
# the mass driving the crush); a robustness problem with a zero spread
# exits 2 naming the field; `crashpulse doe` with "surface": "auto" says
# which surface each response got.  Bounded: every wait capped.
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp

timeout 120 "$B" optimize docs/examples/sequential_kamal_eidv.json --workers 2 >"$tmp/seq.json" 2>/dev/null
check '[ $? = 0 ]' "sequential kamal_eidv exits 0"
check '$PY -c "import json,sys; r=json.load(open(\"$tmp/seq.json\")); sys.exit(not (r[\"strategy\"] == \"sequential\" and r[\"best\"][\"feasible\"] and len(r[\"iterations\"]) >= 2 and r[\"stop\"].startswith(\"converged\")))"' \
	"sequential: a feasible verified best after >= 2 iterations, converged"
sed 's/"sequential"/"surrogate"/' docs/examples/sequential_kamal_eidv.json >"$tmp/single.json"
timeout 120 "$B" optimize "$tmp/single.json" --workers 2 >/dev/null 2>&1
check '[ $? = 3 ]' "the same single-stage study: exit 3 (no feasible design)"

timeout 120 "$B" robustness docs/examples/robustness_eidv.json --workers 2 >"$tmp/rob.json" 2>"$tmp/rob.err"
check '[ $? = 0 ]' "robustness example exits 0"
check 'grep -q "^robustness: .*evaluations" "$tmp/rob.err"' "robustness progress on stderr"
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/rob.json\"))
h = r[\"metrics\"][\"hic15\"]; p = r[\"probabilities\"][0]; s = r[\"sobol\"][\"max_deformation_m\"]
ok = (set(h) == {\"mean\", \"std\", \"quantiles\"} and p[\"ci95\"][0] <= p[\"p\"] <= p[\"ci95\"][1]
      and abs(p[\"p\"] - 0.048) < 0.005 and s[\"vehicle_mass_kg\"][\"first\"] > s[\"speed_kmh\"][\"first\"]
      and r[\"evaluations\"] == 4096 and r[\"failed\"] == 0)
sys.exit(not ok)"' "robustness example: documented shape and figures"

echo '{"model": "eidv", "speed_kmh": 56, "uncertainty": {"speed_kmh": {"normal": [56, 0]}}}' |
	timeout 20 "$B" robustness - >/dev/null 2>"$tmp/err"
check '[ $? = 2 ] && grep -q "uncertainty.speed_kmh" "$tmp/err"' "zero spread: exit 2 naming uncertainty.speed_kmh"

cat >"$tmp/auto.json" <<'J'
{"model": "eidv", "speed_kmh": 56, "objectives": ["hic15"], "algorithm": "sqp",
 "variables": {"lambda1": [0.1, 0.3], "mu1": [0.1, 2], "lambda2": [0.1, 0.3], "mu2": [0.1, 5]},
 "surrogate": {"design": {"type": "d-optimal", "points": 30, "seed": 1}, "surface": "auto"}}
J
timeout 60 "$B" doe "$tmp/auto.json" --workers 2 >"$tmp/auto.out" 2>/dev/null
check '[ "$($PY -c "import json; print(json.load(open(\"$tmp/auto.out\"))[\"fit\"][\"hic15\"][\"surface\"])")" = kriging ]' \
	"doe with auto: hic15 gets kriging over the wide box"
# The views' data (the web can evaluate neither surface): a kriging
# study's fit carries cuts through the optimum and grids over each pair;
# the cut's value at the optimum is the study's own prediction there (to
# the 6 significant digits written), the deviation is >= 0 and near 0 at
# a design point (kriging interpolates: the optimum sits on a corner the
# d-optimal design holds, so below 1e-3 of the responses' range); RBF
# gives no deviation.  In a sequential study only the best iteration has
# grids.
for sf in kriging rbf; do
	sed "s/\"quadratic\"/\"$sf\"/" docs/examples/sequential_kamal_eidv.json |
		sed 's/"sequential"/"surrogate"/' >"$tmp/p_$sf.json"
	timeout 60 "$B" optimize "$tmp/p_$sf.json" --workers 2 >"$tmp/p_$sf.out" 2>/dev/null
done
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/p_kriging.out\")); q = json.load(open(\"$tmp/p_rbf.out\"))
ok = True
for res, krig in ((r, True), (q, False)):
    at = res[\"best\"][\"design\"]
    for m, f in res[\"fit\"].items():
        p = f[\"prediction\"]; pred = res[\"best\"][\"predicted\"][m]
        ok &= abs(p[\"at_mean\"] - pred) <= 1e-5 * abs(pred) and (\"at_sd\" in p) == krig
        ok &= len(p[\"grids\"]) == 6 and all(len(g[\"mean\"]) == g[\"n\"] ** 2 for g in p[\"grids\"])
        for v, c in p[\"cuts\"].items():
            lo, hi = p[\"region\"][v]; i = min(range(len(c[\"x\"])), key=lambda k: abs(c[\"x\"][k] - at[v]))
            if abs(c[\"x\"][i] - at[v]) < 1e-9 * (hi - lo) + 1e-12:
                ok &= abs(c[\"mean\"][i] - pred) <= 1e-5 * abs(pred)
            ok &= (\"sd\" in c) == krig and all(s >= 0 for s in c.get(\"sd\", []))
vals = [y[\"hic15\"] for y in r[\"responses\"] if y]
ok &= min(r[\"fit\"][\"hic15\"][\"prediction\"][\"cuts\"][\"mu2\"][\"sd\"]) < 1e-3 * (max(vals) - min(vals))
sys.exit(not ok)"' "kriging/rbf fits carry cuts and grids through the optimum that agree with its prediction"
sed 's/"quadratic"/"kriging"/' docs/examples/sequential_kamal_eidv.json >"$tmp/sk.json"
timeout 120 "$B" optimize "$tmp/sk.json" --workers 2 >"$tmp/sk.out" 2>/dev/null
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/sk.out\")); b = r[\"best_iteration\"]
ok = len(r[\"iterations\"]) >= 2
for it in r[\"iterations\"]:
    for f in it[\"fit\"].values():
        p = f[\"prediction\"]; ok &= p[\"region\"] == it[\"region\"] and ((\"grids\" in p) == (it[\"iteration\"] == b))
sys.exit(not ok)"' "sequential kriging: every iteration's cuts over its region, grids in the best only"

# "sample_metrics": the samples beside the statistics; their mean is the
# result's mean, their exceedance count its p; sobol lists A and B (2 N)
cat >"$tmp/rs.json" <<'J'
{"model": "eidv", "speed_kmh": 56, "uncertainty": {"speed_kmh": {"normal": [56, 1.5]},
 "vehicle_mass_kg": {"uniform": [1350, 1650]}}, "samples": 64, "method": "sobol", "seed": 1,
 "sample_metrics": ["hic15"], "limits": [{"metric": "hic15", "max": 30}]}
J
timeout 60 "$B" robustness "$tmp/rs.json" --workers 2 >"$tmp/rs.out" 2>/dev/null
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/rs.out\")); s = r[\"sample_values\"]; y = s[\"metrics\"][\"hic15\"]
sp = s[\"inputs\"][\"speed_kmh\"]; ms = s[\"inputs\"][\"vehicle_mass_kg\"]
ok = (s[\"rows\"] == 128 == len(y) == len(sp) and r[\"samples\"] == 64 and abs(sum(y) / len(y) - r[\"metrics\"][\"hic15\"][\"mean\"]) < 1e-9 * abs(r[\"metrics\"][\"hic15\"][\"mean\"])
      and abs(sum(v > 30 for v in y) / len(y) - r[\"probabilities\"][0][\"p\"]) < 1e-12
      and 1350 <= min(ms) and max(ms) <= 1650 and abs(sum(sp) / len(sp) - 56) < 0.3)
sys.exit(not ok)"' "robustness sample_metrics: samples whose mean and exceedance match the result"
echo '{"model": "eidv", "speed_kmh": 56, "uncertainty": {"speed_kmh": {"normal": [56, 1]}}, "sample_metrics": ["hic15", "nope"]}' |
	timeout 20 "$B" robustness - >/dev/null 2>"$tmp/err"
check '[ $? = 2 ] && grep -q "sample_metrics\[1\]" "$tmp/err"' "sample_metrics: an unknown metric exits 2 naming sample_metrics[1]"
# on a surface: the samples it was asked at and its predictions there
# (20 runs for 128 samples); their mean and exceedance are the result's
cat >"$tmp/rss.json" <<'J'
{"model": "eidv", "speed_kmh": 56, "scale_with_mass": false, "uncertainty": {"speed_kmh": {"normal": [56, 1.5]},
 "vehicle_mass_kg": {"uniform": [1350, 1650]}}, "samples": 64, "method": "sobol", "seed": 1,
 "surface": "kriging", "surface_points": 20, "sample_metrics": ["hic15", "max_deformation_m"],
 "limits": [{"metric": "hic15", "max": 30}]}
J
timeout 60 "$B" robustness "$tmp/rss.json" --workers 2 >"$tmp/rss.out" 2>/dev/null
check '$PY -c "
import json, sys
r = json.load(open(\"$tmp/rss.out\")); s = r[\"sample_values\"]; y = s[\"metrics\"][\"hic15\"]
d = s[\"metrics\"][\"max_deformation_m\"]; ms = s[\"inputs\"][\"vehicle_mass_kg\"]
ok = (s.get(\"on_surface\") is True and s[\"rows\"] == 128 == len(y) == len(d) and r[\"evaluations\"] == 20
      and abs(sum(y) / len(y) - r[\"metrics\"][\"hic15\"][\"mean\"]) < 1e-9 * abs(r[\"metrics\"][\"hic15\"][\"mean\"])
      and abs(sum(d) / len(d) - r[\"metrics\"][\"max_deformation_m\"][\"mean\"]) < 1e-9
      and abs(sum(v > 30 for v in y) / len(y) - r[\"probabilities\"][0][\"p\"]) < 1e-12
      and 1350 <= min(ms) and max(ms) <= 1650)
sys.exit(not ok)"' "robustness sample_metrics on a surface: its predictions at the samples, mean and exceedance the result's"
echo '{"model": "eidv", "speed_kmh": 56, "uncertainty": {"speed_kmh": {"normal": [56, 1]}}, "samples": 30000, "sample_metrics": ["hic15"]}' |
	timeout 20 "$B" robustness - >/dev/null 2>"$tmp/err"
check '[ $? = 2 ] && grep -q "at most 20000" "$tmp/err"' "sample_metrics over 20000 samples exits 2 saying the limit"
finish
