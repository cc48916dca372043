#!/usr/bin/env python3
"""Measured tests in the daemon (SPEC 9, issue "measured crash tests in"):
POST /api/v1/tests with a CSV body, a tar and a zip of an ISO-MME folder
(the generated test of tests/signal/gen_test.py, whose figures are known in
closed form), GET the list, the test with its figures, a channel as CSV
raw and filtered; malformed uploads answer 4xx naming the problem and store
nothing.  The real daemon on a free loopback port.  Ends with "N passed,
N failed"."""

import io
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
import zipfile

import daemon
from daemon import Daemon, check, is_problem

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "..", "signal", "gen_test.py")
V0 = 50.0
# the vehicle pulse of gen_test.py: a = -30 g sin(pi t / 0.1) on [0, 0.1 s]
G = 9.81
DV = 30 * G * 2 * 0.1 / math.pi * 3.6            # km/h, the integral of a


def folder(tmp, name="iso"):
    d = os.path.join(tmp, name)
    subprocess.run([sys.executable, GEN, d], check=True)
    return d


def tar_of(d):
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode="w") as t:
        t.add(d, arcname="T1")
    return b.getvalue()


def zip_of(d, method=zipfile.ZIP_DEFLATED):
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w", method) as z:
        for root, _, files in os.walk(d):
            for f in files:
                p = os.path.join(root, f)
                z.write(p, os.path.relpath(p, d))
    return b.getvalue()


def csv_of(d):
    """The vehicle channel of the folder as a CSV test."""
    import glob
    chn = glob.glob(os.path.join(d, "Channel", "*.001"))[0]
    vals, dt, t0 = [], None, None
    for line in open(chn, encoding="latin-1"):
        if ":" in line and not line[0].isdigit() and not line[0] == "-":
            k, v = line.split(":", 1)
            if k.strip() == "Sampling interval":
                dt = float(v)
            if k.strip() == "Time of first sample":
                t0 = float(v)
        else:
            try:
                vals.append(float(line))
            except ValueError:
                pass
    rows = ["time_s,10VEHC000000ACXP[m/s**2]"]
    rows += ["%.10g,%.10g" % (t0 + i * dt, v) for i, v in enumerate(vals)]
    return ("\n".join(rows) + "\n").encode()


def post(d, body, ctype, query=""):
    return d.json("POST", "/api/v1/tests" + query, body, {"Content-Type": ctype})


def count(d):
    st, h, j = d.json("GET", "/api/v1/tests")
    return j.get("total", -1) if st == 200 else -1


def test_uploads(d, tmp):
    src = folder(tmp)
    st, h, j = post(d, tar_of(src), "application/x-tar")
    check(st == 201 and j.get("format") == "isomme", "tar of an ISO-MME folder -> 201 (%s %s)"
          % (st, j.get("detail")))
    veh = j.get("vehicle") or {}
    check(abs(veh.get("peak_decel_g", 0) - 30) < 0.03, "stored figures: peak 30 g (%s)"
          % veh.get("peak_decel_g"))
    check(abs(veh.get("delta_v_kmh", 0) - DV) < 0.01 * DV, "delta-v %.3f km/h (%s)"
          % (DV, veh.get("delta_v_kmh")))
    head = j.get("head") or {}
    check(head.get("hic15", 0) > 100, "head figures stored (HIC15 %s)" % head.get("hic15"))
    tid = j.get("id", "")
    check(h.get("location") == "/api/v1/tests/" + tid, "Location names the test")
    st, h, j2 = post(d, tar_of(src), "application/x-tar")
    check(st == 200 and j2.get("id") == tid and j2.get("stored") is False,
          "the same upload again: same id, not stored twice (%s)" % st)
    st, h, jz = post(d, zip_of(src), "application/zip")
    check(st == 201 and abs((jz.get("vehicle") or {}).get("peak_decel_g", 0) - 30) < 0.03,
          "zip (deflate) of the folder -> 201, same figures (%s %s)" % (st, jz.get("detail")))
    st, h, js = post(d, zip_of(src, zipfile.ZIP_STORED), "application/zip")
    check(st == 201, "zip (stored) -> 201 (%s %s)" % (st, js.get("detail")))
    st, h, jc = post(d, csv_of(src), "text/csv", "?speed_kmh=50&name=sled")
    check(st == 201 and jc.get("name") == "sled" and jc.get("format") == "csv",
          "CSV body with speed_kmh -> 201 (%s %s)" % (st, jc.get("detail")))
    check(abs((jc.get("vehicle") or {}).get("dynamic_crush_m", 0) -
              veh.get("dynamic_crush_m", -1)) < 1e-6, "CSV and ISO-MME give the same crush")
    st, h, jl = d.json("GET", "/api/v1/tests")
    check(st == 200 and jl["total"] == 4 and all("href" in i for i in jl["items"]),
          "list: 4 tests with links (%s)" % jl.get("total"))
    st, h, jg = d.json("GET", "/api/v1/tests/" + tid)
    check(st == 200 and jg["test"] and len(jg["channels"]) >= 4, "GET a test: header and channels")
    st, h, raw = d.req("GET", "/api/v1/tests/%s/channels/10VEHC000000ACXP.csv" % tid)
    lines = raw.decode().splitlines()
    check(st == 200 and lines[0].startswith("time_s,value_") and len(lines) > 2000,
          "channel CSV raw (%s, %d lines)" % (st, len(lines)))
    st, h, filt = d.req("GET", "/api/v1/tests/%s/channels/10VEHC000000ACXP.csv?cfc=60" % tid)
    fl = filt.decode().splitlines()
    check(st == 200 and len(fl) == len(lines) and fl[1000] != lines[1000],
          "channel CSV filtered with CFC 60 differs from raw (%s)" % st)
    for q, want, field in (("?cfc=61", 400, "cfc"), ("?bogus=1", 400, None)):
        st, h, jj = d.json("GET", "/api/v1/tests/%s/channels/10VEHC000000ACXP.csv%s" % (tid, q))
        check(is_problem(st, h, jj, want, field), "channel CSV %s -> %d (%s)" % (q, want, st))
    st, h, jj = d.json("GET", "/api/v1/tests/%s/channels/10NOPE000000ACXP.csv" % tid)
    check(is_problem(st, h, jj, 404), "unknown channel -> 404 (%s)" % st)
    st, h, jj = d.json("GET", "/api/v1/tests/" + "0" * 64)
    check(is_problem(st, h, jj, 404), "unknown test -> 404 (%s)" % st)
    # a stored test as the target pulse of delta_err
    sc = {"model": "bl", "speed_kmh": 50, "end_time_s": 0.15, "target": {"test": tid}}
    st, h, js = d.json("POST", "/api/v1/simulations", json.dumps(sc))
    tg = (js.get("scenario") or {}).get("target", {})
    check(st == 200 and len(tg.get("points", [])) == 64 and js["metrics"]["delta_err_g"] > 0,
          "a stored test as the delta_err target: 64 points (%s %s)" % (st, js.get("detail")))
    r = subprocess.run([os.path.join(daemon.ROOT, daemon.BUILD, "crashpulse"), "run", "-"],
                       input=json.dumps(dict(sc, target={"test": src})), capture_output=True,
                       text=True)
    jc = json.loads(r.stdout or "{}")
    check(jc.get("metrics", {}).get("delta_err_g") == js["metrics"]["delta_err_g"],
          "the same test by path in the CLI gives the same delta_err (%s)"
          % jc.get("metrics", {}).get("delta_err_g"))
    st, h, jj = d.json("POST", "/api/v1/simulations", json.dumps(
        dict(sc, target={"test": "f" * 64})))
    check(is_problem(st, h, jj, 400, "target.test"), "an unknown test as target -> 400 (%s)" % st)


def test_paths_refused(d, tmp):
    """A test reference in a daemon request is a stored test's id, never a
    path on the server: an existing file, a missing one, a FIFO, a readable
    CSV (its secret first line), an ISO-MME folder -- each 400 naming the
    field, one detail for all (nothing says whether the path exists or what
    it holds), at once (a FIFO is never opened); a stored id works."""
    src = folder(tmp, "iso3")
    secret = "SECRET-FIRST-LINE-%d" % os.getpid()
    with open(os.path.join(tmp, "secret.csv"), "w") as f:
        f.write(secret + "\n0,1\n0.001,2\n")
    with open(os.path.join(tmp, "plain.txt"), "w") as f:
        f.write("not a test\n")
    fifo = os.path.join(tmp, "block.mme")
    os.mkfifo(fifo)
    paths = [("an existing file", os.path.join(tmp, "plain.txt")),
             ("/etc/passwd", "/etc/passwd"),
             ("a missing path", os.path.join(tmp, "nope.csv")),
             ("a missing folder", os.path.join(tmp, "nope")),
             ("a FIFO", fifo),
             ("a readable CSV", os.path.join(tmp, "secret.csv")),
             ("an ISO-MME folder", src)]
    sc = {"model": "bl", "speed_kmh": 50, "end_time_s": 0.15}

    def calib(target):
        return {"model": "bl", "speed_kmh": 50, "variables": {"k_L": [50000, 200000]},
                "cases": [{"speed_kmh": 50, "targets": [target]}], "max_evaluations": 20}

    kinds = [
        ("simulation target", "/api/v1/simulations", "target.test",
         lambda p: dict(sc, target={"test": p})),
        ("calibration pulse target", "/api/v1/calibrations", "cases[0].targets[0].test",
         lambda p: calib({"quantity": "pulse", "test": p})),
        ("calibration figure target", "/api/v1/calibrations", "cases[0].targets[0].test",
         lambda p: calib({"quantity": "dynamic_crush_m", "test": p})),
        ("calibration target with its csv", "/api/v1/calibrations", "cases[0].targets[0].test",
         lambda p: calib({"quantity": "pulse", "test": p, "csv": "t_s,decel_g\n0,1\n0.1,2\n"})),
    ]
    for kind, route, field, body in kinds:
        details = {}
        for what, p in paths:
            t0 = time.time()
            try:
                st, h, raw = d.req("POST", route, json.dumps(body(p)), timeout=5)
                j = json.loads(raw) if raw else None
            except (OSError, ValueError) as e:
                st, h, raw, j = None, {}, b"", None
                check(False, "%s naming %s: no answer in 5 s (%r)" % (kind, what, e))
                continue
            dt = time.time() - t0
            check(is_problem(st, h, j, 400, field) and j["field"] == field,
                  "%s naming %s -> 400 naming '%s' (%s %s)" % (kind, what, field, st,
                                                               (j or {}).get("field")))
            check(dt < 2, "%s naming %s answered at once (%.2f s)" % (kind, what, dt))
            check(secret.encode() not in raw and b"not a test" not in raw and b"ISO-MME" not in raw
                  and p.encode() not in raw,
                  "%s naming %s: the answer echoes neither the path nor its content" % (kind, what))
            details[what] = (j or {}).get("detail")
        check(len(set(details.values())) == 1,
              "%s: one detail, byte-identical, for every path (%s)" % (kind, sorted(set(
                  str(v) for v in details.values()))))
        check(details.get("an existing file") == details.get("a missing path"),
              "%s: existing and missing paths give the same detail" % kind)
    check(d.alive(), "daemon alive after the paths (no thread stuck on the FIFO)")
    # the same test by its stored id: a simulation target and a calibration
    st, h, j = post(d, tar_of(src), "application/x-tar")
    tid = j.get("id", "")
    check(st in (200, 201) and len(tid) == 64, "the test uploaded (%s)" % st)
    st, h, js = d.json("POST", "/api/v1/simulations", json.dumps(dict(sc, target={"test": tid})))
    check(st == 200 and len(js["scenario"]["target"]["points"]) == 64,
          "a stored id as a simulation target (%s %s)" % (st, js.get("detail")))
    for target in ({"quantity": "pulse", "test": tid}, {"quantity": "dynamic_crush_m", "test": tid}):
        st, h, jc = d.json("POST", "/api/v1/calibrations", json.dumps(calib(target)))
        loc = h.get("location", "")
        check(st in (200, 201, 202) and loc, "a stored id as a calibration %s target -> %s (%s)"
              % (target["quantity"], st, (jc or {}).get("detail")))
        jj = daemon.wait_job(d, loc, timeout=60) if loc else None
        check(jj and jj["status"] == "done", "the calibration to the stored test ran (%s)"
              % (jj or {}).get("status"))
    # the problem's "objective": "iso18571" on a calibration to the stored
    # test (SPEC 13): the job maximises the rating, its residual says so;
    # a value that is neither rms nor iso18571 is 422 naming 'objective'
    body = dict(calib({"quantity": "pulse", "test": tid}), objective="iso18571")
    st, h, jc = d.json("POST", "/api/v1/calibrations", json.dumps(body))
    loc = h.get("location", "")
    jj = daemon.wait_job(d, loc, timeout=60) if loc else None
    res = ((((jj or {}).get("result") or {}).get("cases") or [{}])[0].get("residuals") or [{}])[0]
    check(jj and jj["status"] == "done" and res.get("objective") == "iso18571" and
          res.get("iso18571_overall") == (res.get("iso18571") or {}).get("overall"),
          "a calibration with the problem's objective iso18571 (%s %s)" % (st, res))
    for bad, status in (("max", 422), (3, 400)):
        st, h, jb = d.json("POST", "/api/v1/calibrations", json.dumps(dict(body, objective=bad)))
        check(is_problem(st, h, jb, status, "objective"),
              "a calibration objective %r -> %d naming 'objective' (%s %s)" % (bad, status, st, jb))


def test_bad_uploads(d, tmp):
    src = folder(tmp, "iso2")
    n0 = count(d)
    good_tar = tar_of(src)
    bad = [
        (b"", "text/csv", "", 400, "an empty body"),
        (b"\x00\x01garbage\xff" * 10, "application/octet-stream", "", 400, "binary garbage"),
        (b"time_s,10VEHC000000ACXP[g]\n0,1\n0.002,2\n0.001,3\n", "text/csv", "?speed_kmh=50",
         400, "a CSV whose time goes back"),
        (b"time_s,10VEHC000000ACXP[g]\n0,1\n0.001,abc\n", "text/csv", "?speed_kmh=50", 400,
         "a CSV with a non-number"),
        (csv_of(src), "text/csv", "", 400, "a CSV without an impact speed"),
        (csv_of(src), "text/csv", "?speed_kmh=-3", 400, "a negative speed"),
        (good_tar[: len(good_tar) // 2], "application/x-tar", "", 400, "a tar cut in half"),
        (zip_of(src)[:-40], "application/zip", "", 400, "a zip without its directory"),
        (b'{"model": "bl"}', "application/json", "", 415, "JSON"),
        (good_tar, "application/x-tar", "?vehicle=10VEHC000000AC", 400, "a short selector"),
    ]
    # a tar without the .mme file
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode="w") as t:
        t.add(os.path.join(src, "Channel"), arcname="Channel")
    bad.append((b.getvalue(), "application/x-tar", "", 400, "a tar without the .mme file"))
    # a tar missing one channel file
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode="w") as t:
        for root, _, files in os.walk(src):
            for f in files:
                if not f.endswith(".002"):
                    p = os.path.join(root, f)
                    t.add(p, arcname=os.path.relpath(p, src))
    bad.append((b.getvalue(), "application/x-tar", "", 400, "a tar missing a channel file"))
    for body, ctype, q, want, what in bad:
        st, h, j = post(d, body, ctype, q)
        check(is_problem(st, h, j, want) and j.get("detail"),
              "%s -> %d problem+json (%s %s)" % (what, want, st, (j or {}).get("detail")))
    check(count(d) == n0, "no bad upload stored anything (%d -> %d)" % (n0, count(d)))
    check(d.alive(), "daemon alive after the bad uploads")


def test_upload_limit(tmp):
    d = Daemon(os.path.join(tmp, "lim.db"), "--quiet", "--max-upload", "200000")
    try:
        big = b"time_s,10VEHC000000ACXP[g]\n" + b"".join(
            b"%.6f,1\n" % (i * 1e-4) for i in range(30000))
        st, h, j = post(d, big, "text/csv", "?speed_kmh=50")
        check(is_problem(st, h, j, 413, "body"), "an upload over --max-upload -> 413 (%s)" % st)
        st, h, j = post(d, big[:150000].rsplit(b"\n", 1)[0] + b"\n", "text/csv", "?speed_kmh=50")
        check(st == 201, "an upload under --max-upload -> 201 (%s %s)" % (st, j.get("detail")))
    finally:
        d.stop()


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-tests-") as tmp:
        d = Daemon(os.path.join(tmp, "t.db"), "--quiet")
        try:
            for t in (test_uploads, test_bad_uploads):
                try:
                    t(d, tmp)
                except Exception as e:
                    check(False, "%s raised %r" % (t.__name__, e))
        finally:
            d.stop()
        # the real job kinds (a calibration names a test), not --test-jobs
        d = Daemon(os.path.join(tmp, "paths.db"), "--quiet", "--workers", "2", test_jobs=False)
        try:
            test_paths_refused(d, tmp)
        except Exception as e:
            check(False, "test_paths_refused raised %r" % e)
        finally:
            d.stop()
        try:
            test_upload_limit(tmp)
        except Exception as e:
            check(False, "test_upload_limit raised %r" % e)
    print("%d passed, %d failed" % (daemon.passed, daemon.failed))
    return 1 if daemon.failed else 0


if __name__ == "__main__":
    sys.exit(main())
