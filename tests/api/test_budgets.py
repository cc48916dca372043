#!/usr/bin/env python3
"""Budget tests of crashpulsed and crashpulse (issue 10, api/budget.h): every
limit of the budget table refuses at POST with 413 (the queue: 429) naming
the field and the limit, each one's daemon flag and environment variable
move it; the issue's crash loop (population 100,000) is a 413, not an
abort; the hypervolume says how it was computed; a DELETE during a long
exact 4-objective hypervolume ends the job cancelled, and SIGTERM stops the
daemon within 2 s.  The real daemon on a free loopback port with a
temporary database (daemon.Daemon); loops are bounded.  Ends with
"N passed, N failed"."""

import json
import os
import subprocess
import sys
import tempfile
import time

import daemon
from daemon import Daemon, check, is_problem, wait_job

CLI = os.path.join(os.path.dirname(daemon.DAEMON), "crashpulse")

# issue 10, item 1, verbatim
CRASH_LOOP = {"model": "bl", "speed_kmh": 50, "end_time_s": 0.02, "sample_rate_hz": 1000,
              "algorithm": "nsga2", "variables": {"speed_kmh": [10, 60], "k_L": [50000, 150000]},
              "objectives": ["max_deformation_m", "peak_vehicle_decel_g"],
              "population": 100000, "generations": 0}

FOUR = ["max_deformation_m", "peak_vehicle_decel_g", "hic15", "peak_occupant_decel_g"]


def problem(**kw):
    """CRASH_LOOP changed by kw.  Its runs end at 0.02 s on purpose (a
    cheap run), before the crash is over, so every run is invalid:
    require_valid off lets them count as feasible designs, as the budget
    and hypervolume checks need."""
    p = dict(CRASH_LOOP)
    p["require_valid"] = False
    p.update(kw)
    return p


def post(d, path, body):
    return d.json("POST", path, json.dumps(body))


def test_crash_loop(tmp):
    d = Daemon(os.path.join(tmp, "loop.db"), "--quiet", test_jobs=False)
    try:
        st, h, j = post(d, "/api/v1/optimizations", CRASH_LOOP)
        check(is_problem(st, h, j, 413, "population") and "10000" in j["detail"]
              and "--max-population" in j["detail"],
              "population 100,000 -> 413 naming population and the limit (%s %s)"
              % (st, (j or {}).get("detail")))
        st, h, j = d.json("GET", "/api/v1/jobs")
        check(st == 200 and not j.get("jobs"), "no job was stored (%s)" % j)
        st, h, j = post(d, "/api/v1/optimizations", problem(population=1000, generations=5000))
        check(is_problem(st, h, j, 413, "generations"),
              "population 1,000 x 5,001 generations -> 413 naming generations (%s)" % st)
        check(d.alive(), "the daemon is alive")
    finally:
        d.stop()
    d = Daemon(os.path.join(tmp, "loop2.db"), "--quiet", "--max-population", "50",
               test_jobs=False)
    try:
        st, h, j = post(d, "/api/v1/optimizations", problem(population=60))
        check(is_problem(st, h, j, 413, "population") and "50" in j["detail"],
              "--max-population 50: population 60 -> 413 (%s)" % st)
        st, h, j = post(d, "/api/v1/optimizations", problem(population=40, generations=1))
        check(st == 202, "--max-population 50: population 40 -> 202 (%s)" % st)
    finally:
        d.stop()
    r = subprocess.run([daemon.DAEMON, "--max-population", "2"], capture_output=True,
                       text=True, timeout=10)
    check(r.returncode == 2 and "--max-population" in r.stderr,
          "--max-population 2 (below the row's range) -> exit 2 (%s)" % r.returncode)


def run_cli(body, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([CLI, "optimize", "-"], input=json.dumps(body), capture_output=True,
                          text=True, timeout=60, env=e)


def test_cli(tmp):
    r = run_cli(CRASH_LOOP)
    check(r.returncode == 2 and "population" in r.stderr,
          "CLI: the crash loop -> exit 2 naming population (%s %r)"
          % (r.returncode, r.stderr[-160:]))
    r = run_cli(problem(population=40, generations=1),
                {"CRASHPULSE_MAX_POPULATION": "30"})
    check(r.returncode == 2 and "30" in r.stderr,
          "CLI: CRASHPULSE_MAX_POPULATION=30, population 40 -> exit 2 (%s)" % r.returncode)
    r = run_cli(problem(population=40, generations=1))
    check(r.returncode == 0, "CLI: population 40 -> exit 0 (%s %r)"
          % (r.returncode, r.stderr[-160:]))


def test_samples(tmp):
    d = Daemon(os.path.join(tmp, "samples.db"), "--quiet", "--max-pulse-samples", "1000",
               "--max-sweep-samples", "5000", "--max-result-bytes", "2048", test_jobs=False)
    try:
        st, h, j = post(d, "/api/v1/simulations", {"model": "bl", "speed_kmh": 50,
                                                   "end_time_s": 0.2, "sample_rate_hz": 10000})
        check(is_problem(st, h, j, 413, "sample_rate_hz") and "1000" in j["detail"],
              "--max-pulse-samples 1000: 2,001 samples -> 413 (%s)" % st)
        sim = {"model": "bl", "speed_kmh": 50, "end_time_s": 0.05, "sample_rate_hz": 10000}
        st, h, j = post(d, "/api/v1/simulations", sim)
        check(st == 200, "501 samples -> 200 (%s)" % st)
        sid = (j or {}).get("id", "x")
        st, h, data = d.req("GET", "/api/v1/simulations/%s/pulse.csv" % sid)
        check(st == 200 and len(data) > 2048 and data.startswith(b"t_s"),
              "--max-result-bytes 2048: a %d-byte pulse.csv is served" % len(data))
        stored = daemon.db_count(d.db, "SELECT count(*) FROM simulations WHERE "
                                   "pulse_csv IS NOT NULL")
        check(stored == 0, "... but not stored (%d stored)" % stored)
        spec = dict(sim, grid={"speed_kmh": list(range(20, 40))})
        st, h, j = post(d, "/api/v1/sweeps", spec)
        check(is_problem(st, h, j, 413, "grid") and "5000" in j["detail"],
              "--max-sweep-samples 5000: 20 points x 501 samples -> 413 (%s)" % st)
        spec["grid"] = {"speed_kmh": [20, 30]}
        st, h, j = post(d, "/api/v1/sweeps", spec)
        check(st == 202, "2 points x 501 samples -> 202 (%s)" % st)
    finally:
        d.stop()


def test_queue(tmp):
    d = Daemon(os.path.join(tmp, "queue.db"), "--quiet", "--job-workers", "0",
               "--max-queue-jobs", "2", test_jobs=False)
    try:
        out = []
        for k in range(3):
            spec = {"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [20 + k, 40]}}
            out.append(post(d, "/api/v1/sweeps", spec))
        check([o[0] for o in out[:2]] == [202, 202], "two jobs queue (%s)" % [o[0] for o in out])
        check(is_problem(*out[2], 429, "queue") and "2" in out[2][2]["detail"],
              "--max-queue-jobs 2: the third -> 429 naming the queue (%s)" % out[2][0])
    finally:
        d.stop()


def test_hv_method(tmp):
    d = Daemon(os.path.join(tmp, "hv.db"), "--quiet", test_jobs=False)
    try:
        for objs, want in ((FOUR[:2], "exact"), (FOUR, "monte-carlo")):
            st, h, j = post(d, "/api/v1/optimizations",
                            problem(objectives=objs, population=16, generations=1))
            j = wait_job(d, h.get("location", "/x"), timeout=60) if st == 202 else j
            res = (j or {}).get("result") or {}
            got = res.get("hypervolume_method")
            hv = res.get("hypervolume")
            check(got == want and isinstance(hv, float) and hv > 0,
                  "%d objectives: hypervolume %s, method %s (want %s)"
                  % (len(objs), hv, got, want))
    finally:
        d.stop()


# Six parameters of bl and four conflicting objectives: 3,200 random
# designs leave a front of about 900 points, whose exact hypervolume takes
# about 10 s here (issue 10, item 5: 83 s for its front).
HV_PROBLEM = problem(end_time_s=0.1, population=3200, generations=0,
                     variables={"speed_kmh": [10, 60], "k_L": [50000, 150000],
                                "k_o": [10000, 100000], "m_o": [50, 100], "c_o": [100, 2000],
                                "k_NL": [0, 1000000]},
                     objectives=["max_deformation_m", "peak_vehicle_decel_g",
                                 "-peak_occupant_decel_g", "-max_occupant_excursion_m"])


def running_hv(d):
    """HV_PROBLEM and the moment its 3,200 evaluations are done: then only
    the exact hypervolume runs."""
    st, h, j = post(d, "/api/v1/optimizations", HV_PROBLEM)
    loc = h.get("location", "/x")
    deadline = time.time() + 60
    while time.time() < deadline:
        st, _, j = d.json("GET", loc)
        p = (j or {}).get("progress") or {}
        if not j or j["status"] not in ("queued", "running") or p.get("done", 0) >= 3200:
            break
        time.sleep(0.1)
    time.sleep(1.0)
    st, _, j = d.json("GET", loc)
    return st, loc, j


def test_cancel_hv(tmp):
    d = Daemon(os.path.join(tmp, "cancel.db"), "--quiet", "--max-exact-hv-objectives", "4",
               test_jobs=False)
    try:
        st, loc, j = running_hv(d)
        check(j and j["status"] == "running", "the hypervolume is running (%s)"
              % (j or {}).get("status"))
        t0 = time.time()
        st, h, _ = d.json("DELETE", loc)
        j = wait_job(d, loc, timeout=10)
        dt = time.time() - t0
        check(st == 202 and j and j["status"] == "cancelled" and dt < 3,
              "DELETE during the exact hypervolume: %s after %.2f s (want cancelled < 3 s)"
              % ((j or {}).get("status"), dt))
    finally:
        d.stop()


def test_sigterm(tmp):
    d = Daemon(os.path.join(tmp, "term.db"), "--quiet", "--max-exact-hv-objectives", "4",
               test_jobs=False)
    try:
        st, loc, j = running_hv(d)
        check(j and j["status"] == "running", "the hypervolume is running (%s)"
              % (j or {}).get("status"))
        t0 = time.time()
        rc = d.stop(timeout=15)
        dt = time.time() - t0
        check(rc == 0 and dt < 2, "SIGTERM during the exact hypervolume: exit %s after "
              "%.2f s (want 0 within 2 s)" % (rc, dt))
        check("paused for shutdown" in d.text(), "the job was paused, not finished")
    finally:
        d.stop()


def raw(port, data):
    """Send bytes, read the answer until the server closes (bounded)."""
    import socket
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    out = b""
    try:
        s.sendall(data)
        while len(out) < 1 << 20:
            b = s.recv(65536)
            if not b:
                break
            out += b
    except OSError:
        pass
    s.close()
    return out


def test_head_size(tmp):
    """A request head over 32 KiB gets 431 problem+json from us; libmicrohttpd
    answers (in HTML) only heads beyond its pool, now 64 KiB."""
    d = Daemon(os.path.join(tmp, "head.db"), "--quiet")
    try:
        def head(n):
            return (b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Pad: " + b"a" * n +
                    b"\r\nConnection: close\r\n\r\n")
        r = raw(d.port, head(20000))
        check(r.startswith(b"HTTP/1.1 200"), "a 20 KB head -> 200 (%r)" % r[:40])
        r = raw(d.port, head(40000))
        hdr, _, body = r.partition(b"\r\n\r\n")
        try:
            j = json.loads(body)
        except ValueError:
            j = {}
        check(r.startswith(b"HTTP/1.1 431") and b"application/problem+json" in hdr
              and j.get("field") == "headers" and "32768" in j.get("detail", ""),
              "a 40 KB head -> 431 problem+json naming the headers (%r)" % r[:60])
        r = raw(d.port, head(200000))
        check(r.startswith(b"HTTP/1.1 431"), "a 200 KB head -> libmicrohttpd's own 431 (%r)"
              % r[:40])
        check(d.alive(), "the daemon is alive")
    finally:
        d.stop()


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-budget-") as tmp:
        for t in (test_crash_loop, test_cli, test_samples, test_queue, test_hv_method,
                  test_head_size, test_cancel_hv, test_sigterm):
            try:
                t(tmp)
            except Exception as e:
                check(False, "%s raised %r" % (t.__name__, e))
    print("%d passed, %d failed" % (daemon.passed, daemon.failed))
    return 1 if daemon.failed else 0


if __name__ == "__main__":
    sys.exit(main())
