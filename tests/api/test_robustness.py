#!/usr/bin/env python3
"""Robustness studies through the daemon (issue 23, SPEC 14): POST
/api/v1/robustness runs as a job and answers the statistics, the
exceedance probability with its interval and the Sobol' indices; bad
input is a problem+json naming the field.  A sequential (SRSM) study and
a kriging surface run as optimisation jobs and answer their iterations
and fits.  The real daemon on a free
loopback port with a temporary database (daemon.py).  Ends with "N
passed, N failed"."""

import sys

import daemon
from daemon import Daemon, check, is_problem, post, run_job

BODY = {"model": "eidv", "speed_kmh": 56, "vehicle_mass_kg": 1500, "scale_with_mass": False,
        "uncertainty": {"speed_kmh": {"normal": [56, 1.5]},
                        "vehicle_mass_kg": {"normal_rel": 0.1}},
        "samples": 64, "method": "sobol", "seed": 1,
        "limits": [{"metric": "hic15", "max": 35}]}


def test_robustness(d):
    st, j = run_job(d, "/api/v1/robustness", BODY)
    check(j and j.get("status") == "done", "a robustness job runs to done (%s)" % st)
    r = (j or {}).get("result") or {}
    h = r.get("metrics", {}).get("hic15", {})
    check(all(k in h for k in ("mean", "std", "quantiles")) and
          set(h.get("quantiles", {})) == {"p05", "p50", "p95"},
          "metrics.hic15 has mean, std and p05/p50/p95 (%s)" % sorted(h))
    p = (r.get("probabilities") or [{}])[0]
    check(p.get("metric") == "hic15" and p.get("max") == 35 and 0 <= p.get("p", -1) <= 1 and
          len(p.get("ci95", [])) == 2 and p["ci95"][0] <= p["p"] <= p["ci95"][1],
          "P(hic15 > 35) with its 95 %% interval (%s)" % p)
    s = r.get("sobol", {}).get("hic15", {}).get("speed_kmh", {})
    check(all(k in s for k in ("first", "total", "first_ci95", "total_ci95")),
          "sobol.hic15.speed_kmh has first, total and their intervals (%s)" % sorted(s))
    check(r.get("evaluations") == 64 * 4, "64 base rows, 2 inputs: 256 runs (%s)" % r.get("evaluations"))


def test_bad(d):
    bad = dict(BODY, uncertainty={"speed_kmh": {"normal": [56, 0]}})
    st, h, e = post(d, "/api/v1/robustness", bad)
    check(is_problem(st, h, e, 422, "uncertainty.speed_kmh"),
          "a zero deviation -> 422 naming uncertainty.speed_kmh (%s %s)" % (st, (e or {}).get("field")))
    bad = dict(BODY, uncertainty={"mu2": {"uniform": [4, 2]}})
    st, h, e = post(d, "/api/v1/robustness", bad)
    check(is_problem(st, h, e, 422, "uncertainty.mu2"),
          "crossed bounds -> 422 naming uncertainty.mu2 (%s)" % st)
    bad = dict(BODY, samples=90000)
    st, h, e = post(d, "/api/v1/robustness", bad)
    check(is_problem(st, h, e, 413, "samples"), "too many sobol runs -> 413 naming samples (%s)" % st)


def test_sequential(d):
    body = {"model": "eidv", "speed_kmh": 56, "strategy": "sequential", "algorithm": "sqp",
            "variables": {"mu2": [0.5, 4], "lambda2": [0.1, 0.3]}, "objectives": ["hic15"],
            "constraints": [{"metric": "max_deformation_m", "max": 0.40}],
            "surrogate": {"design": {"type": "d-optimal", "points": 12, "seed": 1},
                          "surface": "kriging", "iterations": 3}}
    st, j = run_job(d, "/api/v1/optimizations", body)
    r = (j or {}).get("result") or {}
    its = r.get("iterations", [])
    check(j and j.get("status") == "done" and r.get("strategy") == "sequential" and 1 <= len(its) <= 3,
          "a sequential job runs to done with its iterations (%s, %d)" % (st, len(its)))
    check(all("region" in i and "best" in i and len(i.get("design", [])) == 12 for i in its),
          "each iteration has its region, 12 design points and its verified best")
    check(r.get("fit", None) is None and its and its[0]["fit"]["hic15"].get("surface") == "kriging",
          "the iterations' fits are kriging")
    bad = dict(body, surrogate=dict(body["surrogate"], iterations=0))
    st, h, e = post(d, "/api/v1/optimizations", bad)
    check(is_problem(st, h, e, 422, "surrogate.iterations"), "iterations 0 -> 422 naming it (%s)" % st)


if __name__ == "__main__":
    sys.exit(daemon.run("robustness", (test_robustness, test_bad, test_sequential), "--quiet"))
