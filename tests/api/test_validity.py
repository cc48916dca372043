#!/usr/bin/env python3
"""Validity on the wire (issue 11): require_valid in optimisations (the
default in no canonical problem, a boolean only) and the valid column of
a sweep's CSV.
The real daemon on a free loopback port with a temporary database
(daemon.py).  Ends with "N passed, N failed"."""

import json
import sys

import daemon
from daemon import check, is_problem, post, run_job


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


def test_sweep_metrics(d):
    # issue 24: "metrics" limits a sweep job's rows (JSON Lines and CSV) to
    # the listed metrics; an unknown name is a 400 naming it
    body = {"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [40, 56]},
            "metrics": ["max_deformation_m", "hic15"]}
    st, j = run_job(d, "/api/v1/sweeps", body)
    st1, h, data = d.req("GET", "/api/v1/jobs/%s/result.jsonl" % j["id"])
    rows = [json.loads(l) for l in data.decode().splitlines()]
    check(st1 == 200 and len(rows) == 2 and all(
        sorted(r["metrics"]) == ["hic15", "max_deformation_m"] and "valid" in r for r in rows),
        "a sweep job's rows carry the listed metrics only (%s)" % [sorted(r["metrics"]) for r in rows])
    check(j["problem"].get("metrics") == ["hic15", "max_deformation_m"],
          "the canonical problem lists them in the table's order (%s)" % j["problem"].get("metrics"))
    st2, h, data = d.req("GET", "/api/v1/jobs/%s/result.csv" % j["id"])
    head = data.decode().splitlines()[0].split(",")
    check(st2 == 200 and "metrics.hic15" in head and "metrics.olc_g" not in head,
          "and so do its CSV columns (%s)" % head)
    st, h, e = post(d, "/api/v1/sweeps", dict(body, metrics=["hic15", "hic99"]))
    check(is_problem(st, h, e, 400, "metrics[1]"), "an unknown metric: 400 naming metrics[1] (%s)" % st)


if __name__ == "__main__":
    sys.exit(daemon.run("validity", (test_require_valid, test_sweep_csv, test_sweep_metrics),
                        "--quiet"))
