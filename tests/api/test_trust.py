#!/usr/bin/env python3
"""Results an engineer can trust, through the daemon (issue 11): from a
result point to its pulse in one request, require_valid on the wire, the
validity column of a sweep's CSV, both forms of a variable in both job
kinds, and honest progress of a multi-speed optimisation.  The real daemon
on a free loopback port with a temporary database.  Ends with "N passed,
N failed"."""

import json
import os
import sys
import tempfile
import time

import test_api
from test_api import Daemon, check, is_problem, wait_job


def post(d, path, body):
    return d.json("POST", path, json.dumps(body))


def run_job(d, path, body):
    st, h, j = post(d, path, body)
    if st not in (200, 202):
        return st, j
    return st, wait_job(d, h.get("location", "/x"), timeout=120)


PER_SPEED = {"model": "eidv", "speeds_kmh": [40, 56], "speed_kmh": 40, "algorithm": "nsga2",
             "variables": {"mu2": [0.1, 5], "lambda2": [0.1, 0.3]},
             "objectives": ["hic15", "max_deformation_m"], "population": 8,
             "generations": 2, "seed": 1}


def points_of(result):
    """The points with a scenario in the documented order: per speed, best
    then front."""
    out = []
    for r in result.get("speeds", [result]):
        if "scenario" in r.get("best", {}):
            out.append(r["best"])
        out += [p for p in r.get("front", []) if "scenario" in p]
    return out


def test_points(d):
    st, j = run_job(d, "/api/v1/optimizations", PER_SPEED)
    check(j and j.get("status") == "done", "per-speed optimisation done (%s)" % st)
    pts = points_of(j["result"])
    check(len(pts) >= 2 and all(p.get("href") == "/api/v1/jobs/%s/points/%d" % (j["id"], k)
                                for k, p in enumerate(pts)),
          "every front point of every speed names /points/k in order (%d points)" % len(pts))
    k = len(pts) - 1                       # a point of the second speed
    st, h, body = d.req("GET", pts[k]["href"])
    loc = h.get("location", "")
    check(st == 303 and loc.startswith("/api/v1/simulations/"),
          "GET a point -> 303 See Other to its simulation (%s %s)" % (st, loc))
    st, _, r = d.json("GET", loc)
    m, want = (r or {}).get("metrics", {}), pts[k]["metrics"]
    check(st == 200 and r["scenario"]["speed_kmh"] == pts[k]["scenario"]["speed_kmh"] == 56
          and all(abs(m[n] - want[n]) <= 1e-12 * abs(want[n]) for n in ("hic15", "max_deformation_m")),
          "the simulation has the point's speed and metrics (hic15 %s vs %s)"
          % (m.get("hic15"), want.get("hic15")))
    n = len((r or {}).get("pulse", {}).get("t_s", []))
    check(n == 2001, "and its pulse: 0.2 s x 10 kHz + 1 = 2001 samples (%d)" % n)
    st2, h2, _ = d.req("GET", pts[k]["href"])
    check(st2 == 303 and h2.get("location") == loc, "again: the same simulation (stored)")
    st, _, lst = d.json("GET", "/api/v1/simulations?limit=100")
    src = [i["source"] for i in lst["items"] if i["href"] == loc]
    check(src == ["optimizer"], "the list says it came from the optimizer (%s)" % src)
    st, h, e = d.json("GET", "/api/v1/jobs/%s/points/%d" % (j["id"], len(pts)))
    check(is_problem(st, h, e, 404, "k"), "a point past the last -> 404 naming k (%s)" % st)
    st, h, e = d.json("GET", "/api/v1/jobs/%s/points/x1" % j["id"])
    check(is_problem(st, h, e, 404, "k"), "a point that is no number -> 404 (%s)" % st)


def test_surrogate_points(d):
    """A surrogate study's verified points link their runs too: the
    simulation one GET reaches has the verified metrics."""
    body = {"model": "eidv", "speed_kmh": 56, "algorithm": "ga", "strategy": "surrogate",
            "variables": {"mu2": [0.5, 4], "lambda2": [0.1, 0.3]}, "objectives": ["hic15"],
            "population": 8, "generations": 3, "seed": 1,
            "surrogate": {"design": {"type": "d-optimal", "points": 12, "seed": 1},
                          "surface": "quadratic", "verify": True}}
    st, j = run_job(d, "/api/v1/optimizations", body)
    b = ((j or {}).get("result") or {}).get("best", {})
    check(b.get("href") == "/api/v1/jobs/%s/points/0" % (j or {}).get("id"),
          "the surrogate best names /points/0 (%s)" % b.get("href"))
    st, h, _ = d.req("GET", b.get("href", "/x"))
    st2, _, r = d.json("GET", h.get("location", "/x"))
    check(st == 303 and st2 == 200 and
          abs(r["metrics"]["hic15"] - b["metrics"]["hic15"]) <= 1e-12 * b["metrics"]["hic15"],
          "its simulation has the verified HIC15 (%s %s)" % (st, st2))


def test_require_valid(d):
    body = {"model": "bl", "speed_kmh": 50, "algorithm": "ga",
            "variables": {"end_time_s": [0.02, 0.2]}, "objectives": ["hic15"],
            "population": 12, "generations": 4, "seed": 3}
    st, on = run_job(d, "/api/v1/optimizations", body)
    st, off = run_job(d, "/api/v1/optimizations", dict(body, require_valid=False))
    check(on["id"] != off["id"] and "require_valid" not in on["problem"]
          and off["problem"].get("require_valid") is False,
          "require_valid: false is another problem, the default is not in the canonical one")
    b1, b2 = on["result"]["best"], off["result"]["best"]
    check(b1["valid"] and b1["feasible"] and not b2["valid"] and b2["feasible"]
          and b2["metrics"]["hic15"] < b1["metrics"]["hic15"],
          "over the API too: valid best by default, the cut-short run without (%s %s)"
          % (b1["design"], b2["design"]))
    st, h, e = post(d, "/api/v1/optimizations", dict(body, require_valid="yes"))
    check(is_problem(st, h, e, 400, "require_valid"), "require_valid must be a boolean (%s)" % st)


def test_sweep_csv(d):
    st, j = run_job(d, "/api/v1/sweeps", {"model": "bl", "speed_kmh": 50,
                                          "grid": {"end_time_s": [0.03, 0.2]}})
    st, h, data = d.req("GET", "/api/v1/jobs/%s/result.csv" % j["id"])
    lines = data.decode().splitlines()
    col = lines[0].split(",").index("valid") if "valid" in lines[0].split(",") else -1
    vals = [l.split(",")[col] for l in lines[1:]] if col >= 0 else []
    check(st == 200 and vals == ["false", "true"],
          "a sweep's CSV has a valid column: 30 ms unfinished, 200 ms valid (%s)" % vals)


def test_variables(d):
    """[lo, hi] and {min, max, start} in optimisations and calibrations."""
    opt = {"model": "eidv", "speed_kmh": 56, "algorithm": "ga", "objectives": ["hic15"],
           "population": 4, "generations": 0, "seed": 2}
    st1, a = run_job(d, "/api/v1/optimizations", dict(opt, variables={"mu2": [0.5, 4]}))
    st2, h, b = post(d, "/api/v1/optimizations",
                     dict(opt, variables={"mu2": {"min": 0.5, "max": 4, "start": 1}}))
    check(a and a.get("status") == "done" and st2 == 200 and b["id"] == a["id"],
          "optimisation: {min, max, start} is the same problem as [lo, hi] (%s %s)" % (st1, st2))
    st, h, e = post(d, "/api/v1/optimizations", dict(opt, variables={"mu2": {"min": 0.5}}))
    check(is_problem(st, h, e, 400, "variables.mu2"), "optimisation: {min} alone -> 400 naming "
          "variables.mu2 (%s %s)" % (st, (e or {}).get("field")))
    cal = {"model": "bl", "speed_kmh": 50, "max_evaluations": 20,
           "cases": [{"speed_kmh": 50, "targets": [{"quantity": "hic15", "value": 300}]}]}
    st1, a = run_job(d, "/api/v1/calibrations", dict(cal, variables={"k_L": [80000, 120000]}))
    st2, b = run_job(d, "/api/v1/calibrations",
                     dict(cal, variables={"k_L": {"min": 80000, "max": 120000, "start": 100000}}))
    check(a and b and a.get("status") == b.get("status") == "done",
          "calibration: both forms run (%s %s)" % ((a or {}).get("status"), (b or {}).get("status")))
    st, h, e = post(d, "/api/v1/calibrations", dict(cal, variables={"k_L": [80000]}))
    check(is_problem(st, h, e, 400, "variables.k_L"), "calibration: [lo] alone -> 400 naming "
          "variables.k_L (%s %s)" % (st, (e or {}).get("field")))


def test_newtons(d):
    """force_n and unloading_slope_n_per_m, the old force_N and
    unloading_slope_N_per_m still read: the same vehicle, one id."""
    v = json.load(open(os.path.join(test_api.ROOT, "models", "data", "kamal.json")))
    v.pop("about", None)
    v.pop("calibration", None)
    old = json.dumps(v)
    new = old.replace('"force_N"', '"force_n"').replace("_slope_N_per_m", "_slope_n_per_m")
    st1, _, a = d.json("POST", "/api/v1/simulations",
                       '{"model": "kamal", "speed_kmh": 56, "vehicle": %s}' % old)
    st2, _, b = d.json("POST", "/api/v1/simulations",
                       '{"model": "kamal", "speed_kmh": 56, "vehicle": %s}' % new)
    check(st1 == st2 == 200 and a["id"] == b["id"] and b["cached"] is True,
          "a vehicle with force_n and with force_N is one run (%s %s)" % (st1, st2))
    text = json.dumps(a.get("scenario", {}))
    check('"force_N"' not in text and '"force_n"' in text and "_N_per_m" not in text
          and '"unloading_slope_n_per_m"' in text,
          "the canonical vehicle spells force_n and unloading_slope_n_per_m")


def test_progress(d):
    """A multi-speed optimisation's progress: the speed index (stage) and a
    planned count of the evaluations the solved speeds took plus the plan
    of the rest (a GA stops on stall before its plan); once finished,
    done == planned == the result's evaluations.  Calibrations and
    sensitivity studies end with done == planned too."""
    body = {"model": "eidv", "speeds_kmh": [40, 48, 56, 64], "speed_kmh": 40,
            "algorithm": "ga", "variables": {"mu2": [0.1, 5], "mu1": [0.1, 2],
                                             "lambda1": [0.1, 0.3], "lambda2": [0.1, 0.3]},
            "objectives": ["hic15"], "population": 60, "generations": 300,
            "stall_generations": 12, "seed": 1}
    st, h, j = post(d, "/api/v1/optimizations", body)
    loc, seen, deadline = h.get("location", "/x"), [], time.time() + 120
    while time.time() < deadline:
        st, _, j = d.json("GET", loc)
        if j["status"] != "running" and j["status"] != "queued":
            break
        p = j.get("progress") or {}
        if "stage" in p:
            seen.append((p["stage"], p["done"], p["planned"], p["n_stages"]))
        time.sleep(0.02)
    check(j["status"] == "done", "the optimisation finished (%s)" % j["status"])
    per = [s["evaluations"] for s in j["result"]["speeds"]]
    plan = 60 * 301                          # population x (generations + 1)
    want = lambda k: sum(per[:k]) + (4 - k) * plan
    bad = [x for x in seen if x[3] != 4 or x[2] != want(x[0]) or x[1] > x[2]]
    check(seen and not bad and max(x[0] for x in seen) >= 1,
          "running: stage = speed index, planned = speeds solved + plan of the rest "
          "(%d samples, stages %s, wrong %s)" % (len(seen), sorted({x[0] for x in seen}), bad[:2]))
    p = j["progress"]
    check(p["done"] == p["planned"] == j["result"]["evaluations"] and p["stage"] == 3
          and p["n_stages"] == 4, "done: done == planned == evaluations (%s)" % p)
    st, c = run_job(d, "/api/v1/calibrations", {"model": "bl", "speed_kmh": 50,
        "variables": {"k_L": [80000, 120000]}, "max_evaluations": 200,
        "cases": [{"speed_kmh": 50, "targets": [{"quantity": "hic15", "value": 300}]}]})
    p = c["progress"]
    check(p["done"] == p["planned"] == c["result"]["evaluations"],
          "a finished calibration: done == planned == evaluations (%s)" % p)
    st, s = run_job(d, "/api/v1/sensitivities", {"model": "eidv", "speed_kmh": 56,
                                                 "speeds_kmh": [40, 56]})
    p = s["progress"]
    check(p["done"] == p["planned"] == s["result"]["runs"] == 2 * 4 * 7 and p["stage"] == 1,
          "a finished sensitivity study: done == planned == runs (%s)" % p)


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-trust-") as tmp:
        d = Daemon(os.path.join(tmp, "trust.db"), "--quiet", test_jobs=False)
        try:
            for t in (test_points, test_surrogate_points, test_require_valid, test_sweep_csv, test_variables,
                      test_newtons, test_progress):
                try:
                    t(d)
                except Exception as e:
                    check(False, "%s raised %r" % (t.__name__, e))
        finally:
            d.stop()
    print("%d passed, %d failed" % (test_api.passed, test_api.failed))
    return 1 if test_api.failed else 0


if __name__ == "__main__":
    sys.exit(main())
