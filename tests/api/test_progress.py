#!/usr/bin/env python3
"""Honest progress (issue 11): a multi-speed optimisation reports its
stage and a planned count that ends equal to the evaluations;
calibrations and sensitivity studies end with done == planned.
The real daemon on a free loopback port with a temporary database
(daemon.py).  Ends with "N passed, N failed"."""

import sys
import time

import daemon
from daemon import check, post, run_job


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
    # once the last speed is solved and before the job ends (the reported
    # points are completed, stored), the count is final: done == planned ==
    # every speed's evaluations
    final = lambda x: x[0] == 3 and x[1] == x[2] == sum(per)
    bad = [x for x in seen
           if x[3] != 4 or (x[2] != want(x[0]) and not final(x)) or x[1] > x[2]]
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


if __name__ == "__main__":
    sys.exit(daemon.run("progress", (test_progress,), "--quiet"))
