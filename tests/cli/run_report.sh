#!/usr/bin/env bash
# crashpulse report RESULT: the HTML report of a result file or stdin.
#  - a result without its pulse is simulated again for the plots; one with
#    its pulse is drawn from it: the two pages' plots are the same bytes;
#  - the page holds the id, both versions, every metric of the metric
#    table (value as printed, 6 significant digits), the warnings of an
#    invalid run, inline SVG plots, and loads nothing (no script, link, src);
#  - bad input: exit 2 naming the problem, stdout empty.
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
PY=/usr/bin/python3
. tests/lib/suite.sh
need_tmp

echo '{"model":"eidv","speed_kmh":56,"vehicle_mass_kg":1200}' | "$CP" run - >"$tmp/r.json"
echo '{"model":"eidv","speed_kmh":56,"vehicle_mass_kg":1200,"pulse":true}' | "$CP" run - >"$tmp/rp.json"
timeout 60 "$CP" report "$tmp/r.json" >"$tmp/r.html"
check '[ $? -eq 0 ] && [ -s "$tmp/r.html" ]' "report of a result file exits 0"
timeout 60 "$CP" report - <"$tmp/rp.json" >"$tmp/rp.html"
check '[ $? -eq 0 ]' "report from stdin exits 0"
$PY - "$tmp/r.json" "$tmp/r.html" "$tmp/rp.html" <<'PYEOF' >"$tmp/py.out" 2>&1
import json, re, sys
res = json.load(open(sys.argv[1]))
page = open(sys.argv[2], encoding="utf-8").read()
pagep = open(sys.argv[3], encoding="utf-8").read()
bad = []
# plots from the re-run equal the plots from the stored pulse
plots = lambda p: re.findall(r'<svg id="plot-[^"]+".*?</svg>', p, re.S)
# eidv: vehicle and occupant, its bumper mass, deformation
if plots(page) != plots(pagep) or len(plots(page)) != 3:
    bad.append("plots differ between stored and re-simulated pulse (%d, %d)" % (len(plots(page)), len(plots(pagep))))
for k in ("id", "version", "model_version"):
    if res[k] not in page:
        bad.append("%s missing" % k)
for name, v in res["metrics"].items():
    if isinstance(v, float) and ">%s<" % ("%.6g" % v) not in page:
        bad.append("metric %s = %.6g missing" % (name, v))
if "1200 kg" not in page:
    bad.append("mass not in shortest form")
for t in ("<script", "<link", " src="):
    if t in page:
        bad.append("page loads something: " + t)
if page.count("<svg") < 3:
    bad.append("too few SVG plots")
print("\n".join(bad) or "ok")
PYEOF
check '[ "$(cat "$tmp/py.out")" = ok ]' "report content: $(head -c 300 "$tmp/py.out")"

# an invalid run: its warnings are in the page
echo '{"model":"bl","speed_kmh":56,"end_time_s":0.02}' | "$CP" run - >"$tmp/bad.json" 2>/dev/null
"$CP" report "$tmp/bad.json" >"$tmp/bad.html"
check 'grep -q "crash_unfinished" "$tmp/bad.html" && grep -q "badge bad\">invalid" "$tmp/bad.html"' "invalid run's warnings in the report"

# bad input
for arg in "$tmp/none.json" ; do
	"$CP" report "$arg" >"$tmp/out" 2>"$tmp/err"
	check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "cannot open" "$tmp/err"' "missing file -> exit 2"
done
echo '{"model":"bl","speed_kmh":50}' >"$tmp/sc.json"
"$CP" report "$tmp/sc.json" >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "not a result" "$tmp/err"' "a scenario is not a result -> exit 2"
echo '{"metrics":{}}' >"$tmp/ns.json"
"$CP" report "$tmp/ns.json" >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "scenario" "$tmp/err"' "a result without its scenario -> exit 2"
"$CP" report >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && grep -q usage "$tmp/err"' "no argument -> usage, exit 2"

finish
