#!/usr/bin/env python3
"""The spellings a problem may use (issue 11): a variable as [lo, hi] or
{min, max, start} in optimisations and calibrations, one problem either
way; a vehicle's force_n and the old force_N, one run.
The real daemon on a free loopback port with a temporary database
(daemon.py).  Ends with "N passed, N failed"."""

import json
import os
import sys

import daemon
from daemon import check, is_problem, post, run_job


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
    v = json.load(open(os.path.join(daemon.ROOT, "models", "data", "kamal.json")))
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


if __name__ == "__main__":
    sys.exit(daemon.run("forms", (test_variables, test_newtons), "--quiet"))
