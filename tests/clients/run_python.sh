#!/usr/bin/env bash
# The Python client (clients/python, standard library only) against a real
# daemon: `pip install` into a fresh venv, then each function once --
# simulate (the API's metrics), sweep (rows in grid order, design factors
# under scenario.design), optimise (progress called, the job's result),
# upload_test + calibrate (k_L = 130 kN/m found again from 100 kN/m within
# 0.5 %), wait on a cancelled job (JobCancelled), a bad scenario (ApiError
# naming the field), as_frame without pandas (a clear error).
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
ROOT=$PWD
PY=/usr/bin/python3
SUITE_VERBOSE=1
. tests/lib/suite.sh
. tests/clients/fixtures.sh
need_daemon run_python

if ! $PY -m venv "$tmp/venv" >"$tmp/venv.log" 2>&1; then bad "python3 -m venv: $(tail -c 300 "$tmp/venv.log")"; finish; fi
# a copy, so the build leaves nothing in the repository
cp -r clients/python "$tmp/src"
if "$tmp/venv/bin/pip" install --no-index "$tmp/src" >"$tmp/pip.log" 2>&1; then ok "pip install . (clients/python, no index)"
else bad "pip install: $(tail -c 400 "$tmp/pip.log")"; finish; fi
make_test_tar || { bad "the test fixture"; finish; }
if ! start_daemon "$tmp/py.db" "$tmp/daemon.log" --workers 2 --quiet; then
	bad "crashpulsed did not start: $(head -c 400 "$tmp/daemon.log")"; finish
fi

cd "$tmp"   # the installed module, not the source folder
"$tmp/venv/bin/python" - "$url" "$tmp/bl130.tar" >"$tmp/client.log" 2>&1 <<'PYEOF'
import json, sys, urllib.request
import crashpulse_client as cc
from crashpulse_client import Client, ApiError, JobCancelled

url, tar = sys.argv[1], sys.argv[2]
cp = Client(url)
passed = failed = 0
def check(cond, name, why=""):
    global passed, failed
    if cond:
        passed += 1; print("ok   " + name)
    else:
        failed += 1; print("FAIL %s: %s" % (name, why))

def raw(path, body=None):
    req = urllib.request.Request(url + path, data=json.dumps(body).encode() if body else None,
                                 headers={"Content-Type": "application/json"})
    return json.load(urllib.request.urlopen(req))

check(cp.health(), "health")
r = cp.simulate({"model": "eidv", "speed_kmh": 56})
want = raw("/api/v1/simulations", {"model": "eidv", "speed_kmh": 56})
check(r["id"] == want["id"] and r["metrics"]["hic15"] == want["metrics"]["hic15"], "simulate: the API's result",
      "%s vs %s" % (r.get("id"), want["id"]))
p = cp.pulse(cp.simulate({"model": "bl", "speed_kmh": 50}, pulse=True))
check(len(p) == 2001 and abs(p[1]["t_s"] - 1e-4) < 1e-12 and "vehicle_decel_g" in p[0], "pulse: one dict a sample", "%d rows" % len(p))

rows = cp.sweep({"model": "eidv", "speed_kmh": 50, "grid": {"speed_kmh": [40, 50], "mu2": [0.5, 1, 1.5]}})
check(len(rows) == 6 and [x["index"] for x in rows] == list(range(6)) and
      [x["scenario"]["speed_kmh"] for x in rows] == [40, 40, 40, 50, 50, 50] and
      [x["scenario"]["design"]["mu2"] for x in rows] == [0.5, 1, 1.5] * 2 and all("hic15" in x["metrics"] for x in rows),
      "sweep: rows in grid order, design under scenario.design", json.dumps(rows[:1])[:300])

seen = []
res = cp.optimise({"model": "eidv", "speed_kmh": 56, "variables": {"mu2": [0.1, 0.9]},
                   "objectives": ["hic15", "max_deformation_m"], "algorithm": "nsga2", "population": 16,
                   "generations": 20, "seed": 5}, progress=seen.append)
check(isinstance(res, dict) and len(res.get("front", [])) > 0 and seen and seen[-1]["status"] == "done",
      "optimise: the front, progress called until done", "%d polls, %s" % (len(seen), str(res)[:200]))

t = cp.upload_test(tar)
check(len(t.get("id", "")) == 64 and any(c["code"] == "10VEHC000000ACXP" for c in t["channels"]), "upload_test: the analysis", str(t)[:200])
check(any(x["id"] == t["id"] for x in cp.tests()), "tests: the upload listed")
fit = cp.calibrate({"model": "bl", "speed_kmh": 50, "variables": {"k_L": {"min": 50000, "max": 200000, "start": 100000}},
                    "cases": [{"speed_kmh": 50, "targets": [{"quantity": "pulse", "test": t["id"], "cfc": 60}]}],
                    "max_evaluations": 200})
k = fit["variables"]["k_L"]
check(abs(k - 130000) <= 0.005 * 130000, "calibrate: k_L %.6g N/m (true 130000, 0.5 %%)" % k, str(fit)[:200])

j = cp.submit("optimizations", {"model": "eidv", "speeds_kmh": [40, 50, 60], "speed_kmh": 40, "variables": {"mu2": [0.1, 0.9]},
                                "objectives": ["hic15", "max_deformation_m"], "algorithm": "nsga2", "population": 64,
                                "generations": 300, "seed": 99})
cp.cancel(j["id"])
try:
    cp.wait(j["id"], interval_s=0.2, timeout_s=60)
    check(False, "wait on a cancelled job raises JobCancelled", "it returned")
except JobCancelled:
    check(True, "wait on a cancelled job raises JobCancelled")

try:
    cp.simulate({"model": "eidv", "speed_kmh": 560})
    check(False, "a bad scenario raises ApiError", "no error")
except ApiError as e:
    check(e.status == 400 and e.field == "speed_kmh" and "120" in e.detail, "a bad scenario: ApiError 400 naming speed_kmh", str(e))

try:
    import pandas  # noqa
    df = cp.sweep({"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [30, 40]}}, as_frame=True)
    check(list(df["scenario.speed_kmh"]) == [30, 40], "as_frame: a DataFrame with dotted columns")
except ImportError:
    try:
        cp.sweep({"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [30, 40]}}, as_frame=True)
        check(False, "as_frame without pandas says so", "no error")
    except RuntimeError as e:
        check("pandas" in str(e), "as_frame without pandas: a clear error", str(e))
try:
    Client("http://127.0.0.1:9").models()
    check(False, "no daemon: ApiError 0")
except ApiError as e:
    check(e.status == 0 and "cannot reach" in e.detail, "no daemon: ApiError 0 saying so", str(e))
print("%d passed, %d failed" % (passed, failed))
PYEOF
cd "$ROOT"
tally "$tmp/client.log"
finish
