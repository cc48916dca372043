#!/usr/bin/env bash
# crashpulse report RESULT: the HTML report of a result file or stdin.
#  - a result without its pulse is simulated again for the plots; one with
#    its pulse is drawn from it: the two pages' plots are the same bytes;
#  - the page holds the id, both versions, every metric of the metric
#    table (its exact value in data-value, the text by unit: tests/lib/
#    report_cells.py), the warnings of an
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
sys.path.insert(0, "tests/lib")
from report_cells import metric_cell
for name, v in res["metrics"].items():
    why = metric_cell(page, name, v) if isinstance(v, (int, float)) or v is None else None
    if why:
        bad.append("metric " + why)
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

# issue 25: the HIC15 window shaded on the deceleration plot, the end
# stops reached listed, and the other masses' plot not flattened by the
# bumper's spike (eidv: ~2,400 g beside ~30): its axis clipped to a robust
# range, said under it; a plot without a spike (bl) is not clipped
echo '{"model":"bl","speed_kmh":56}' | "$CP" run - >"$tmp/bl.json"
"$CP" report "$tmp/bl.json" >"$tmp/bl.html"
$PY - "$tmp/rp.json" "$tmp/rp.html" "$tmp/bl.json" "$tmp/bl.html" <<'PYEOF' >"$tmp/py25.out" 2>&1
import json, re, sys
bad = []
for rj, ph in ((sys.argv[1], sys.argv[2]), (sys.argv[3], sys.argv[4])):
    res, page = json.load(open(rj)), open(ph, encoding="utf-8").read()
    m = res["metrics"]
    decel = re.search(r'<svg id="plot-decel".*?</svg>', page, re.S).group(0)
    w = re.search(r'<rect class="window" x="([\d.]+)" y="[\d.]+" width="([\d.]+)"', decel)
    # the plot maps 0..end ms onto x 52..668 (680 wide, margins 52 and 12)
    end_ms = 1000 * res["scenario"]["end_time_s"]
    x = lambda t: 52 + 1000 * t / end_ms * (680 - 52 - 12)
    if not w or abs(float(w.group(1)) - x(m["hic15_t1_s"])) > 0.15 or \
       abs(float(w.group(1)) + float(w.group(2)) - x(m["hic15_t2_s"])) > 0.3:
        bad.append("%s: HIC15 window not shaded at %g-%g s: %s" % (res["scenario"]["model"], m["hic15_t1_s"], m["hic15_t2_s"], w and w.group(0)))
    stops = sorted(k for k, v in m["stops_reached"].items() if v)
    st = re.search(r'<p class="sub" id="stops">(.*?)</p>', page)
    want = "End stops reached: %s." % ", ".join(stops) if stops else "No end stop reached."
    if not st or st.group(1) != want:
        bad.append("stops paragraph %r, want %r" % (st and st.group(1), want))
    masses = re.search(r'<svg id="plot-decel-masses".*?</svg>\n(<p class="sub clipped"[^\n]*)?', page, re.S)
    if res["scenario"]["model"] == "eidv":
        ticks = [float(t) for t in re.findall(r'text-anchor="end">(-?[\d.e+]+)<', masses.group(0))]
        peak = max(abs(v) for v in res["pulse"]["bumper_decel_g"])
        said = re.search(r"the peak of ([\d.e+]+)", masses.group(1) or "")
        if not masses.group(1) or max(ticks) > 100 or peak < 1000 or not said or abs(float(said.group(1)) - peak) > 1e-5 * peak:
            bad.append("eidv masses plot not clipped: ticks %s, note %r" % (ticks, masses.group(1)))
    elif "clipped" in page:
        bad.append("bl page says clipped")
print("\n".join(bad) or "ok")
PYEOF
check '[ "$(cat "$tmp/py25.out")" = ok ]' "report: HIC window shaded, end stops listed, spike clipped and said: $(head -c 400 "$tmp/py25.out")"

# --test (SPEC 13): the run rated against a test by ISO/TS 18571 in a
# section of its own: the scores are `crashpulse correlate TEST RESULT`'s
# to the last digit; the corridors drawn are 0.05 and 0.5 of the test's
# largest |value| (here its CFC 60 peak deceleration, from analyze, within
# 0.1 %: the grid resamples the same 10 kHz samples); without --test no
# such section; --channel / --cfc without --test, a bad CFC: exit 2
echo '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true,"end_time_s":0.2}' | "$CP" run - >"$tmp/truth.json"
"$CP" export "$tmp/truth.json" --isomme "$tmp/T" >/dev/null
echo '{"model":"bl","speed_kmh":50,"params":{"k_L":90000},"end_time_s":0.2}' | "$CP" run - >"$tmp/k90.json"
"$CP" report "$tmp/k90.json" --test "$tmp/T" --cfc 60 >"$tmp/corr.html" 2>"$tmp/err"
check '[ $? -eq 0 ]' "report --test exits 0: $(head -c 200 "$tmp/err")"
"$CP" correlate "$tmp/T" "$tmp/k90.json" --cfc 60 >"$tmp/corr.json"
"$CP" analyze "$tmp/T" >"$tmp/an.json"
$PY - "$tmp/corr.html" "$tmp/corr.json" "$tmp/an.json" "$tmp/r.html" <<'PYEOF' >"$tmp/pyc.out" 2>&1
import json, re, sys
page = open(sys.argv[1], encoding="utf-8").read()
c = json.load(open(sys.argv[2]))
peak = json.load(open(sys.argv[3]))["vehicle"]["peak_decel_g"]
bad = []
sec = re.search(r'<section id="correlation">.*?</section>', page, re.S)
if not sec:
    bad.append("no correlation section")
else:
    s = sec.group(0)
    for k in ("corridor", "phase", "magnitude", "slope", "overall"):
        m = re.search(r'data-score="%s" data-value="([^"]+)"' % k, s)
        if not m or float(m.group(1)) != c[k]:
            bad.append("%s %s, correlate %s" % (k, m and m.group(1), c[k]))
    if '<th class="num">%s</th>' % c["grade"] not in s:
        bad.append("grade %s missing" % c["grade"])
    m = re.search(r'data-inner="([^"]+)" data-outer="([^"]+)"', s)
    if not m or abs(float(m.group(1)) - 0.05 * peak) > 1e-3 * 0.05 * peak or \
       abs(float(m.group(2)) - 10 * float(m.group(1))) > 1e-12 * float(m.group(2)):
        bad.append("corridors %s, want 0.05 and 0.5 of %g g" % (m and m.groups(), peak))
    if s.count("<polygon") != 2 or 'class="inner"' not in s or 'class="outer"' not in s:
        bad.append("the two corridor bands are not drawn")
    print("report --test: overall %.6f (%s), corridors %s g" % (c["overall"], c["grade"], m and m.groups()), file=sys.stderr)
if 'id="correlation"' in open(sys.argv[4], encoding="utf-8").read():
    bad.append("a page without --test has a correlation section")
print("\n".join(bad) or "ok")
PYEOF
check '[ "$(tail -1 "$tmp/pyc.out")" = ok ]' "report --test: the rating and the corridors: $(head -c 400 "$tmp/pyc.out")"
"$CP" report "$tmp/k90.json" --cfc 60 >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "give --test" "$tmp/err"' "report --cfc without --test -> exit 2"
"$CP" report "$tmp/k90.json" --test "$tmp/T" --cfc 61 >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "unknown CFC" "$tmp/err"' "report --test with a bad CFC -> exit 2"
"$CP" report "$tmp/k90.json" --test "$tmp/nope" >"$tmp/out" 2>"$tmp/err"
check '[ $? -eq 2 ] && [ ! -s "$tmp/out" ]' "report --test naming no test -> exit 2"

finish
