#!/usr/bin/env python3
"""From a result point to its pulse in one request (issue 11): every point
of an optimisation, per speed and of a surrogate study, names
/api/v1/jobs/ID/points/K, which answers 303 to its stored simulation.
The real daemon on a free loopback port with a temporary database
(daemon.py).  Ends with "N passed, N failed"."""

import json
import sys

import daemon
from daemon import Daemon, check, is_problem, run_job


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


if __name__ == "__main__":
    sys.exit(daemon.run("points", (test_points, test_surrogate_points), "--quiet"))
