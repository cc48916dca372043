#!/usr/bin/env python3
"""The daemon's report rated against a stored test (SPEC 13, issue 22):
GET /api/v1/simulations/{id}/report.html?test=ID[&channel=SEL][&cfc=N].

A test is made by the CLI (a bl run at k_L 130000 exported as ISO-MME) and
uploaded; a run at k_L 90000 is stored.  Known answers: the page's ISO/TS
18571 scores equal `crashpulse correlate TEST RESULT` to the last digit
(data-value is %.17g), and the whole page equals `crashpulse report
RESULT --test TEST` byte for byte but for the test's name (a path there,
the stored id here); the run against the test it was exported from
(the same scenario) rates 1 to 1e-9 (every score of identical signals is
1).  Caching: the rated page has an etag of its own (a plain page's etag
never answers 304 for a rated request, nor the other way round), and
plain and rated requests in flight at once each get their own page.  Bad
input: an unknown test 404, a bad selector or CFC 400, each naming its
field.  Ends with "N passed, N failed"."""

import io
import json
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import threading

import daemon
from daemon import CLI, Daemon, check, is_problem

TRUTH = {"model": "bl", "speed_kmh": 50, "params": {"k_L": 130000}, "pulse": True,
         "end_time_s": 0.2}
RUN = {"model": "bl", "speed_kmh": 50, "params": {"k_L": 90000}, "end_time_s": 0.2}
SCORES = ("corridor", "phase", "magnitude", "slope", "overall")


def cli(*args, stdin=None):
    p = subprocess.run([CLI] + list(args), input=stdin, capture_output=True, timeout=120)
    if p.returncode:
        raise RuntimeError("crashpulse %s: %s" % (" ".join(args), p.stderr.decode()[:300]))
    return p.stdout


def tar_of(folder):
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode="w") as t:
        t.add(folder, arcname="T")
    return b.getvalue()


def scores(page):
    """The correlation section's scores and grade, or None."""
    sec = re.search(r'<section id="correlation">.*?</section>', page, re.S)
    if not sec:
        return None
    out = {}
    for k in SCORES:
        m = re.search(r'data-score="%s" data-value="([^"]+)"' % k, sec.group(0))
        out[k] = float(m.group(1)) if m else None
    m = re.search(r'data-score="grade"><th>grade</th><th class="num">([a-z]+)<', sec.group(0))
    out["grade"] = m and m.group(1)
    return out


def get(d, sid, query="", headers=None):
    st, h, body = d.req("GET", "/api/v1/simulations/%s/report.html%s" % (sid, query),
                        headers=headers)
    return st, h, body.decode("utf-8", "replace")


def setup(d, tmp):
    truth = cli("run", "-", stdin=json.dumps(TRUTH).encode())
    open(os.path.join(tmp, "truth.json"), "wb").write(truth)
    cli("export", os.path.join(tmp, "truth.json"), "--isomme", os.path.join(tmp, "T"))
    st, h, j = d.json("POST", "/api/v1/tests", tar_of(os.path.join(tmp, "T")),
                      {"Content-Type": "application/x-tar"})
    check(st == 201, "the exported test is stored (%s %s)" % (st, j.get("detail")))
    st, h, res = d.json("POST", "/api/v1/simulations", json.dumps(RUN).encode(),
                        {"Content-Type": "application/json"})
    check(st == 200, "the run is stored (%s)" % st)
    open(os.path.join(tmp, "run.json"), "w").write(json.dumps(res))
    st, h, tr = d.json("POST", "/api/v1/simulations", json.dumps(TRUTH).encode(),
                       {"Content-Type": "application/json"})
    return j["id"], res["id"], tr["id"]


def test_equals_cli(d, tmp, tid, sid, truth_id):
    run, T = os.path.join(tmp, "run.json"), os.path.join(tmp, "T")
    for query, args in (("&cfc=60", ["--cfc", "60"]), ("", []),
                        ("&channel=10VEHC000000ACX%3F&cfc=180",
                         ["--channel", "10VEHC000000ACX?", "--cfc", "180"])):
        st, h, page = get(d, sid, "?test=%s%s" % (tid, query))
        check(st == 200 and h.get("content-type", "").startswith("text/html"),
              "report.html?test%s: 200 html (%s %s)" % (query, st, page[:200]))
        c = json.loads(cli("correlate", T, run, *args))
        s = scores(page)
        check(s is not None and all(s[k] == c[k] for k in SCORES) and s["grade"] == c["grade"],
              "report.html?test%s: the scores are correlate's: %s vs %s" % (query, s, c))
        mine = cli("report", run, "--test", T, *args).decode()
        same = mine.replace(">%s: " % T, ">test %s: " % tid, 1) == page
        check(same, "report.html?test%s is `crashpulse report --test`'s page but for the "
              "test's name" % query)
        check("test %s" % tid in page and c["reference_channel"] in page,
              "the page names the test's id and its channel")
    st, h, page = get(d, truth_id, "?test=%s&cfc=60" % tid)
    s = scores(page)
    check(st == 200 and s and all(abs(s[k] - 1) < 1e-9 for k in SCORES) and
          s["grade"] == "excellent",
          "the run the test was exported from rates 1 (%s)" % s)


def test_cache(d, tmp, tid, sid, truth_id):
    st, h, plain = get(d, sid)
    e_plain = h.get("etag")
    st2, h2, rated = get(d, sid, "?test=%s" % tid)
    e_rated = h2.get("etag")
    check(st == 200 and 'id="correlation"' not in plain, "the plain page has no rating")
    check(st2 == 200 and 'id="correlation"' in rated, "the rated page has its rating")
    check(e_plain and e_rated and e_plain != e_rated,
          "the rated page has an etag of its own (%s, %s)" % (e_plain, e_rated))
    st, h, p = get(d, sid, "?test=%s" % tid, {"If-None-Match": e_plain})
    check(st == 200 and 'id="correlation"' in p,
          "a plain page's etag gets the rated page, not 304 (%s)" % st)
    st, h, p = get(d, sid, "", {"If-None-Match": e_rated})
    check(st == 200 and 'id="correlation"' not in p,
          "a rated page's etag gets the plain page, not 304 (%s)" % st)
    st, h, p = get(d, sid, "?test=%s" % tid, {"If-None-Match": e_rated})
    check(st == 304, "the rated page's own etag: 304 (%s)" % st)
    st, h, p = get(d, sid, "?test=%s&cfc=60" % tid, {"If-None-Match": e_rated})
    check(st == 200 and h.get("etag") not in (e_plain, e_rated),
          "another CFC is another page (%s %s)" % (st, h.get("etag")))
    # in flight at once: each request its own kind of page
    for sim in (truth_id, sid):
        got = {}

        def one(k, q):
            got[k] = get(d, sim, q)

        qs = {"plain": "", "rated": "?test=%s" % tid, "cfc": "?test=%s&cfc=1000" % tid}
        ts = [threading.Thread(target=one, args=(k, q)) for k, q in qs.items() for _ in (0,)]
        for t in ts:
            t.start()
        for t in ts:
            t.join(120)
        ok = all(got.get(k, (0,))[0] == 200 for k in qs) and \
            'id="correlation"' not in got["plain"][2] and \
            'id="correlation"' in got["rated"][2] and "both CFC 1000" in got["cfc"][2] and \
            "both CFC" not in got["rated"][2]
        check(ok, "plain, rated and filtered pages at once: each its own (%s)" %
              {k: v[0] for k, v in got.items()})


def test_bad(d, tmp, tid, sid, truth_id):
    for query, status, field, what in (
            ("?test=" + "0" * 64, 404, "test", "an unknown test"),
            ("?test=../../etc/passwd", 404, "test", "a path"),
            ("?test=%s&channel=10VEHC" % tid, 400, "channel", "a short selector"),
            ("?test=%s&channel=11HEAD0000H3ACXP" % tid, 400, "channel",
             "a selector matching no channel"),
            ("?test=%s&cfc=61" % tid, 400, "cfc", "a CFC J211 has not"),
            ("?test=%s&cfc=x" % tid, 400, "cfc", "a CFC that is no number"),
            ("?channel=10VEHC000000ACXP", 400, "test", "a channel without a test"),
            ("?cfc=60", 400, "test", "a CFC without a test"),
            ("?tset=%s" % tid, 400, "tset", "an unknown parameter")):
        st, h, j = d.json("GET", "/api/v1/simulations/%s/report.html%s" % (sid, query))
        check(is_problem(st, h, j, status, field),
              "%s -> %d naming %s (%s %s)" % (what, status, field, st, j))
    st, h, j = d.json("GET", "/api/v1/simulations/%s/report.html?test=%s" % ("0" * 64, tid))
    check(is_problem(st, h, j, 404, "id"), "a rated page of an unknown run -> 404 id")


def test_calibration(d, tmp, tid, sid, truth_id):
    """A calibration to the stored test (bl from k_L 90000 to the k_L
    130000 run it was exported from): each case names its fitted run's
    route, each target read off the test the route of that run's report
    rated against the test; following it (303) gives a page whose scores
    are `crashpulse correlate` of the test and `crashpulse run` of the
    case's "scenario"."""
    ch = "10VEHC000000ACX?"
    prob = {"model": "bl", "speed_kmh": 50, "end_time_s": 0.2,
            "variables": {"k_L": {"min": 50000, "max": 200000, "start": 90000}},
            "cases": [{"speed_kmh": 50, "targets": [
                {"quantity": "pulse", "test": tid},
                {"quantity": "pulse", "test": tid, "channel": ch, "cfc": 180, "weight": 0.5}]}],
            "max_evaluations": 60}
    st, j = daemon.run_job(d, "/api/v1/calibrations", prob)
    check(j and j.get("status") == "done", "the calibration runs (%s %s)" % (st, j and j.get("status")))
    case = j["result"]["cases"][0]
    base = "/api/v1/jobs/%s/points/0" % j["id"]
    check(case.get("href") == base and "scenario" in case,
          "the case names its fitted run (%s)" % case.get("href"))
    want = ["%s?test=%s&cfc=60" % (base, tid), "%s?test=%s&cfc=180&channel=10VEHC000000ACX%%3F" % (base, tid)]
    got = [r.get("href") for r in case["residuals"]]
    check(got == want, "each target on the test names the rated report's route (%s)" % got)
    open(os.path.join(tmp, "fit.json"), "wb").write(cli("run", "-", stdin=json.dumps(case["scenario"]).encode()))
    for href, args in zip(want, (["--cfc", "60"], ["--channel", ch, "--cfc", "180"])):
        st, h, body = d.req("GET", href)
        loc = h.get("location", "")
        m = re.match(r"/api/v1/simulations/([0-9a-f]{64})(/report\.html\?test=.*)$", loc)
        check(st == 303 and m and m.group(2) == href[len(base):].replace(
            "?test=", "/report.html?test=", 1),
              "%s: 303 to the rated report (%s %s)" % (href, st, loc))
        if not m:
            continue
        st, h, page = get(d, m.group(1), m.group(2)[len("/report.html"):])
        c = json.loads(cli("correlate", os.path.join(tmp, "T"), os.path.join(tmp, "fit.json"), *args))
        s = scores(page)
        check(st == 200 and s is not None and all(s[k] == c[k] for k in SCORES) and
              s["grade"] == c["grade"],
              "%s: the page's scores are correlate's of the case's scenario: %s vs %s" % (href, s, c))
        r = case["residuals"][want.index(href)]["iso18571"]
        print("calib-report: %s overall %.9f (the fit's own rating %.9f)" %
              (args, s and s["overall"] or float("nan"), r["overall"]))
    for q, status, field, what in (
            ("?test=" + "0" * 64, 404, "test", "an unknown test"),
            ("?test=%s&cfc=61" % tid, 400, "cfc", "a CFC J211 has not"),
            ("?test=%s&channel=10VEHC" % tid, 400, "channel", "a short selector"),
            ("?cfc=60", 400, "test", "a CFC without a test"),
            ("?tset=%s" % tid, 400, "tset", "an unknown parameter")):
        st, h, e = d.json("GET", base + q)
        check(is_problem(st, h, e, status, field),
              "points/0%s: %s -> %d naming %s (%s %s)" % (q, what, status, field, st, e))
    st, h, e = d.json("GET", "/api/v1/jobs/%s/points/1?test=%s" % (j["id"], tid))
    check(is_problem(st, h, e, 404, "k"), "a case the calibration has not -> 404 k (%s)" % st)


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-rating-") as tmp:
        d = Daemon(os.path.join(tmp, "r.db"), "--quiet", test_jobs=False)
        try:
            ids = setup(d, tmp)
            for t in (test_equals_cli, test_cache, test_bad, test_calibration):
                try:
                    t(d, tmp, *ids)
                except Exception as e:
                    check(False, "%s raised %r" % (t.__name__, e))
        except Exception as e:
            check(False, "setup raised %r" % e)
        finally:
            d.stop()
    return daemon.summary()


if __name__ == "__main__":
    sys.exit(main())
