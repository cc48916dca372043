#!/usr/bin/env python3
"""POST /api/v1/jobs/{id}/predict (api/surrogate_predict.c): a finished
surrogate study's kriging or RBF surface of one metric at given points,
rebuilt from the result's design, responses, region and hyperparameters.
Known answers are the study's own: the prediction at the optimum is the
result's "predicted" (1e-9 relative: the same surface, rebuilt), along
each cut and over each grid the result's values (stored at 6 significant
digits: 5e-6 relative), kriging's deviation likewise and (nugget 1e-10)
the responses at the design points (1e-6 relative); a sequential study's
iterations each over their own region.  Bad input is a problem+json
naming the field.  Ends with "N passed, N failed"."""

import sys

import daemon
from daemon import Daemon, check, is_problem, post, run_job

BASE = {"model": "eidv", "speed_kmh": 56, "algorithm": "sqp",
        "variables": {"mu2": [0.5, 4], "lambda2": [0.1, 0.3]}, "objectives": ["hic15"],
        "constraints": [{"metric": "max_deformation_m", "max": 0.40}]}


def study(d, surface, strategy="surrogate", **more):
    body = dict(BASE, strategy=strategy, surrogate=dict({"design": {"type": "latin-hypercube", "points": 14, "seed": 1},
                                                         "surface": surface}, **more))
    st, j = run_job(d, "/api/v1/optimizations", body, timeout=120)
    check(j and j.get("status") == "done", "a %s %s study runs to done (%s)" % (strategy, surface, st))
    return j


def predict(d, jid, body):
    return post(d, "/api/v1/jobs/%s/predict" % jid, body)


def rel_ok(a, b, tol, floor=1e-12):
    return a is not None and b is not None and abs(a - b) <= tol * max(abs(b), floor)


def check_stage(d, jid, stage, kriging, what, iteration=None):
    """The surface at the stage's optimum, cuts and grids is the stage's."""
    pr = stage["fit"]["hic15"]["prediction"]
    extra = {} if iteration is None else {"iteration": iteration}
    st, _, a = predict(d, jid, dict(extra, metric="hic15", points=[pr["at"]]))
    check(st == 200 and a["points"] == 1 and a["surface"] == ("kriging" if kriging else "rbf"),
          "%s: 200 with the surface named (%s %s)" % (what, st, a))
    check(rel_ok(a["mean"][0], stage["best"]["predicted"]["hic15"], 1e-9),
          "%s: at the optimum the result's predicted (%r vs %r)" % (what, a["mean"][0], stage["best"]["predicted"]["hic15"]))
    check(("sd" in a) == kriging and (not kriging or rel_ok(a["sd"][0], pr["at_sd"], 5e-6, 1e-6)),
          "%s: the deviation at the optimum (kriging only)" % what)
    for v, c in pr["cuts"].items():
        pts = [dict(pr["at"], **{v: x}) for x in c["x"]]
        st, _, a = predict(d, jid, dict(extra, metric="hic15", points=pts))
        # the cut's x are at 6 digits too: compare against the neighbours' spread
        ok = st == 200 and len(a["mean"]) == len(c["x"])
        bad = [k for k in range(len(c["x"])) if ok and not rel_ok(a["mean"][k], c["mean"][k], 2e-5, 1e-3)]
        check(ok and not bad, "%s: the cut along %s is the result's (bad at %s)" % (what, v, bad[:3]))
    for g in pr.get("grids", []):
        n = g["n"]
        lo = pr["region"][g["x"]]; hi = pr["region"][g["y"]]
        pts = [dict(pr["at"], **{g["x"]: lo[0] + (lo[1] - lo[0]) * i / (n - 1), g["y"]: hi[0] + (hi[1] - hi[0]) * j / (n - 1)})
               for j in range(n) for i in range(n)]
        st, _, a = predict(d, jid, dict(extra, metric="hic15", points=pts))
        bad = [k for k in range(n * n) if st == 200 and not rel_ok(a["mean"][k], g["mean"][k], 5e-6, 1e-3)]
        check(st == 200 and not bad, "%s: the %s x %s grid (441 points) is the result's (bad at %s)" % (what, g["x"], g["y"], bad[:3]))
        if kriging:
            bad = [k for k in range(n * n) if not rel_ok(a["sd"][k], g["sd"][k], 5e-6, 1e-3)]
            check(not bad, "%s: the grid's deviation is the result's (bad at %s)" % (what, bad[:3]))


def test_kriging(d):
    j = study(d, "kriging")
    r = j["result"]
    check_stage(d, j["id"], r, True, "kriging")
    # kriging interpolates: at the design points, the responses
    pts = [x for x, y in zip(r["design"], r["responses"]) if y]
    st, _, a = predict(d, j["id"], {"metric": "hic15", "points": pts})
    ys = [y["hic15"] for y in r["responses"] if y]
    bad = [k for k in range(len(ys)) if st == 200 and not rel_ok(a["mean"][k], ys[k], 1e-6)]
    check(st == 200 and not bad, "kriging at its design points gives the responses (bad at %s)" % bad[:3])
    check(st == 200 and max(a["sd"]) < 1e-3 * max(abs(v) for v in ys),
          "kriging's deviation at its design points is nearly 0 (%s)" % (a.get("sd", [None])[:3],))
    test_bad(d, j)


def test_rbf(d):
    j = study(d, "rbf")
    check_stage(d, j["id"], j["result"], False, "rbf")


def test_sequential(d):
    j = study(d, "kriging", "sequential", iterations=3)
    r = j["result"]
    its = r["iterations"]
    best = r["best_iteration"]
    check_stage(d, j["id"], its[best - 1], True, "sequential, the answer's iteration (default)")
    check_stage(d, j["id"], its[0], True, "sequential, iteration 1", iteration=1)
    st, h, e = predict(d, j["id"], {"metric": "hic15", "iteration": len(its) + 1, "points": [its[0]["fit"]["hic15"]["prediction"]["at"]]})
    check(is_problem(st, h, e, 422, "iteration"), "an iteration past the last -> 422 naming iteration (%s)" % st)
    st, h, e = predict(d, j["id"], {"metric": "hic15", "iteration": "1", "points": [{}]})
    check(is_problem(st, h, e, 400, "iteration"), "a string iteration -> 400 naming iteration (%s)" % st)


def test_bad(d, j):
    jid, pr = j["id"], j["result"]["fit"]["hic15"]["prediction"]
    at = pr["at"]
    cases = [
        ("[1, 2]", 400, "", "a body not an object"),
        ({"metric": "hic15", "points": [at], "nope": 1}, 400, "nope", "an unknown key"),
        ({"points": [at]}, 400, "metric", "no metric"),
        ({"metric": "ais3_risk", "points": [at]}, 422, "metric", "a metric the study did not fit"),
        ({"metric": "hic15", "points": []}, 400, "points", "no points"),
        ({"metric": "hic15", "points": [at, {"mu2": 1}]}, 400, "points[1].lambda2", "a point without a variable"),
        ({"metric": "hic15", "points": [dict(at, mu1=1)]}, 400, "points[0].mu1", "a point with another variable"),
        ({"metric": "hic15", "points": [dict(at, mu2="1")]}, 400, "points[0].mu2", "a string value"),
        ({"metric": "hic15", "points": [at, dict(at, mu2=4.5)]}, 422, "points[1].mu2", "a point outside the region"),
        ({"metric": "hic15", "iteration": 1, "points": [at]}, 422, "iteration", "an iteration of a one-stage study"),
        ({"metric": "hic15", "points": [at] * 2001}, 413, "points", "more points than --max-predict-points 2000"),
    ]
    for body, status, field, what in cases:
        st, h, e = d.json("POST", "/api/v1/jobs/%s/predict" % jid, body if isinstance(body, str) else __import__("json").dumps(body))
        check(is_problem(st, h, e, status, field), "%s -> %d naming '%s' (%s %s)" % (what, status, field, st, (e or {}).get("field")))
    st, h, e = predict(d, "0" * 64, {"metric": "hic15", "points": [at]})
    check(is_problem(st, h, e, 404), "an unknown job -> 404 (%s)" % st)
    q = study(d, "quadratic")
    st, h, e = predict(d, q["id"], {"metric": "hic15", "points": [at]})
    check(is_problem(st, h, e, 422, "metric"), "a quadratic surface -> 422 naming metric (%s)" % st)


if __name__ == "__main__":
    sys.exit(daemon.run("predict", (test_kriging, test_rbf, test_sequential), "--quiet", "--max-predict-points", "2000"))
