#!/usr/bin/env python3
"""Hardening tests of crashpulsed (issue "no small request may kill, stall
or bloat the daemon"): access control, the Host check, security headers of
the web files.  The real daemon on a free loopback port with a temporary
database (the Daemon helper of daemon.py); every request goes to the
loopback range only; loops are bounded.  Ends with "N passed, N failed"."""

import http.client
import json
import os
import sys
import tempfile

import daemon
from daemon import Daemon, Tmpfs, check, fill, is_problem, sim_body

SIM = '{"model":"bl","speed_kmh":50,"end_time_s":0.05}'
TOKEN = "s3cret-token-0123456789"


def auth(tok=TOKEN):
    return {"Authorization": "Bearer " + tok}


def test_token(tmp):
    tf = os.path.join(tmp, "token")
    with open(tf, "w") as f:
        f.write(TOKEN + "\n")
    d = Daemon(os.path.join(tmp, "tok.db"), "--token-file", tf, test_jobs=True)
    try:
        st, h, j = d.json("POST", "/api/v1/simulations", SIM)
        check(is_problem(st, h, j, 401, "Authorization"), "POST without a token -> 401 (%s)" % st)
        check("bearer" in h.get("www-authenticate", "").lower(), "401 names the Bearer scheme")
        st, h, j = d.json("POST", "/api/v1/simulations", SIM, auth("wrong-token-0123456789"))
        check(is_problem(st, h, j, 401), "POST with a wrong token -> 401 (%s)" % st)
        st, h, j = d.json("POST", "/api/v1/simulations", SIM, auth())
        check(st == 200, "POST with the token -> 200 (%s)" % st)
        st, h, j = d.json("GET", "/api/v1/simulations")
        check(st == 200, "reads stay open without --token-reads (%s)" % st)
        st, h, j = d.json("GET", "/api/v1/jobs")
        check(is_problem(st, h, j, 401), "job list needs the token (%s)" % st)
        st, h, j = d.json("GET", "/api/v1/jobs", headers=auth())
        check(st == 200, "job list with the token (%s)" % st)
        st, h, j = d.json("DELETE", "/api/v1/jobs/" + "0" * 64)
        check(is_problem(st, h, j, 401), "cancel needs the token (%s)" % st)
        st, h, j = d.json("GET", "/healthz")
        check(st == 200, "/healthz stays open (%s)" % st)
        check(db_rows(d) == 1, "nothing stored by refused writes")
    finally:
        check(d.stop() == 0, "token daemon stops cleanly")
    d = Daemon(os.path.join(tmp, "tok2.db"), "--token-file", tf, "--token-reads")
    try:
        st, h, j = d.json("GET", "/api/v1/models")
        check(is_problem(st, h, j, 401), "--token-reads: reads need it (%s)" % st)
        st, h, j = d.json("GET", "/api/v1/models", headers=auth())
        check(st == 200, "--token-reads: with the token (%s)" % st)
    finally:
        d.stop()


def db_rows(d):
    return daemon.db_count(d.db)


def test_bad_token_file(tmp):
    import subprocess
    short = os.path.join(tmp, "short")
    with open(short, "w") as f:
        f.write("abc\n")
    for args, what in ((["--token-file", short], "a short token"),
                       (["--token-file", os.path.join(tmp, "missing")], "a missing file")):
        r = subprocess.run([daemon.DAEMON, "--listen", "127.0.0.1:0", "--db",
                            os.path.join(tmp, "x.db"), *args],
                           capture_output=True, text=True, timeout=10)
        check(r.returncode == 2 and "token" in r.stderr, "%s: exit 2 naming the token (%s %r)"
              % (what, r.returncode, r.stderr[-200:]))


def test_external_needs_token(tmp):
    """A daemon that may run processes for a job (external solvers:
    commands named in the job; the Slurm executor: sbatch) starts only with
    a token: a rebinding or cross-site page can then run no process."""
    import subprocess
    env = dict(os.environ, CRASHPULSE_ALLOW_EXTERNAL="1")
    env.pop("CRASHPULSE_TOKEN_FILE", None)
    r = subprocess.run([daemon.DAEMON, "--listen", "127.0.0.1:0", "--db",
                        os.path.join(tmp, "ext.db")], env=env,
                       capture_output=True, text=True, timeout=10)
    check(r.returncode == 2 and "token" in r.stderr,
          "CRASHPULSE_ALLOW_EXTERNAL=1 without a token: exit 2 naming the token (%s %r)"
          % (r.returncode, r.stderr[-200:]))
    env.pop("CRASHPULSE_ALLOW_EXTERNAL")
    r = subprocess.run([daemon.DAEMON, "--listen", "127.0.0.1:0", "--db",
                        os.path.join(tmp, "slurm.db"), "--executor", "slurm", "--work-dir",
                        os.path.join(tmp, "wd")], env=env,
                       capture_output=True, text=True, timeout=10)
    check(r.returncode == 2 and "token" in r.stderr,
          "--executor slurm (sbatch for every job) without a token: exit 2 naming the token "
          "(%s %r)" % (r.returncode, r.stderr[-200:]))


def test_host(tmp):
    d = Daemon(os.path.join(tmp, "host.db"), "--allow-host", "crash.example")
    try:
        for host, want in (("evil.example", 421), ("evil.example:%d" % d.port, 421),
                           ("127.0.0.1:%d" % d.port, 200), ("localhost:%d" % d.port, 200),
                           ("LOCALHOST", 200), ("[::1]:%d" % d.port, 200),
                           ("crash.example:%d" % d.port, 200), ("10.1.2.3", 421),
                           # DNS rebinding: names that begin like a loopback address
                           ("127.evil.example", 421), ("127.0.0.1.evil.example", 421),
                           ("127.attacker.com:%d" % d.port, 421), ("[::1]evil.example", 421),
                           ("localhost.evil.example", 421), ("127.0.0.1:80x", 421),
                           ("127.0.0.1:", 421), ("[::1", 421), ("::1", 421), ("", 421),
                           # loopback addresses parsed as addresses, one trailing dot
                           ("127.0.0.2:%d" % d.port, 200), ("[0:0:0:0:0:0:0:1]", 200),
                           ("crash.example.", 200), ("CRASH.example.:%d" % d.port, 200),
                           ("localhost.", 200), ("crash.example..", 421)):
            st, h, j = d.json("GET", "/api/v1/models", headers={"Host": host})
            check(st == want and (want == 200 or is_problem(st, h, j, want, "Host")),
                  "Host %s -> %d (%s)" % (host, want, st))
        st, h, data = d.req("GET", "/", headers={"Host": "rebind.example"})
        check(st == 421, "web page for a foreign Host -> 421 (%s)" % st)
    finally:
        d.stop()


def test_wide_listen_warns(tmp):
    import re
    d = Daemon(os.path.join(tmp, "wide.db"), "--quiet", test_jobs=False, listen="0.0.0.0:0")
    text = d.text()
    d.stop()
    check(re.search(r"WARNING.*WITHOUT A TOKEN", text), "0.0.0.0 without a token warns (%r)"
          % text[:200])


def test_web_headers(tmp):
    d = Daemon(os.path.join(tmp, "web.db"))
    try:
        st, h, data = d.req("GET", "/")
        csp = h.get("content-security-policy", "")
        check(st == 200 and "frame-ancestors 'none'" in csp and "script-src 'self'" in csp
              and "unsafe-inline" not in csp, "web page CSP: self scripts, no framing (%r)" % csp)
        check(h.get("referrer-policy") == "no-referrer", "Referrer-Policy no-referrer")
        check(h.get("x-frame-options") == "DENY", "X-Frame-Options DENY")
        check(b"<script>" not in data, "index.html has no inline script (CSP would block it)")
    finally:
        d.stop()


def raw(port, data, timeout=5):
    """Send raw bytes on one connection, return what comes back."""
    import socket
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.sendall(data)
    out = b""
    try:
        while True:
            b = s.recv(65536)
            if not b:
                break
            out += b
    except OSError:
        pass
    s.close()
    return out


def test_framing(tmp):
    d = Daemon(os.path.join(tmp, "frame.db"))
    try:
        body = SIM.encode()
        for hdrs, what in (
                ("Content-Length: %d\r\nContent-Length: %d\r\n" % (len(body), len(body) + 5),
                 "two differing Content-Length"),
                ("Content-Length: %d\r\nTransfer-Encoding: chunked\r\n" % len(body),
                 "Content-Length beside Transfer-Encoding")):
            out = raw(d.port, b"POST /api/v1/simulations HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      b"Content-Type: application/json\r\n" + hdrs.encode() + b"\r\n" + body)
            head = out.split(b"\r\n", 1)[0]
            check(out.startswith(b"HTTP/1.1 400") and b"application/problem+json" in out,
                  "%s -> 400 problem+json (%r)" % (what, head))
            check(b"connection: close" in out.lower(), "%s: connection closed" % what)
        check(db_rows(d) == 0, "ambiguous bodies stored nothing")
        check(d.alive(), "daemon alive after framing attacks")
    finally:
        d.stop()


def healthz_latency(port, n, gap):
    """n timed GET /healthz from 127.0.0.1, gap seconds apart."""
    import time
    lat = []
    for _ in range(n):
        t0 = time.time()
        try:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
            c.request("GET", "/healthz")
            ok = c.getresponse().status == 200
            c.close()
        except OSError:
            ok = False
        lat.append(time.time() - t0 if ok else 99.0)
        time.sleep(gap)
    return sorted(lat)


def test_slowloris(tmp):
    """4,200 connections from 127.0.0.2 sending a header byte now and then:
    the per-address limit keeps most of them out, the head deadline closes
    the rest, and /healthz from 127.0.0.1 answers within 1 s throughout."""
    import socket
    import time
    d = Daemon(os.path.join(tmp, "slow.db"), "--quiet", "--head-timeout", "3",
               "--max-conns-per-ip", "128")
    socks = []
    try:
        t_start = time.time()
        for i in range(4200):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.setblocking(False)
            try:
                s.bind(("127.0.0.2", 0))
                s.connect_ex(("127.0.0.1", d.port))
            except OSError:
                s.close()
                continue
            socks.append(s)
        time.sleep(0.5)
        for s in socks:
            try:
                s.send(b"GET /healthz HTTP/1.1\r\nX-a: ")
            except OSError:
                pass
        lat = healthz_latency(d.port, 20, 0.1)
        # a byte a second keeps each idle timer alive; only the deadline ends them
        for _ in range(3):
            for s in socks:
                try:
                    s.send(b"a")
                except OSError:
                    pass
            lat += healthz_latency(d.port, 5, 0.15)
        lat.sort()
        p99 = lat[int(0.99 * (len(lat) - 1))]
        check(p99 < 1.0, "healthz p99 %.3f s under 4,200 slow connections (< 1 s)" % p99)
        print("slowloris: healthz p50 %.4f s, p99 %.4f s over %d probes"
              % (lat[len(lat) // 2], p99, len(lat)))
        # A connection the kernel's backlog held back (its SYN retried 1 s and
        # 3 s later) is accepted late and its deadline runs from then, so wait
        # for every socket to be closed, up to the deadline past the last SYN
        # retry (7 s) plus a margin, polling them all at once.
        import select
        open_socks = {s.fileno(): s for s in socks}
        poller = select.poll()
        for fd in open_socks:
            poller.register(fd, select.POLLIN)
        t_end = t_start + 7 + 3 + 5
        while open_socks and time.time() < t_end:
            for fd, ev in poller.poll(200):
                s = open_socks.get(fd)
                if s is None:
                    continue
                try:
                    if ev & select.POLLIN and s.recv(4096) != b"":
                        continue
                except BlockingIOError:
                    continue
                except OSError:
                    pass
                poller.unregister(fd)
                del open_socks[fd]
        check(not open_socks, "every slow connection closed past the head deadline (%d open, "
              "%.1f s after the first)" % (len(open_socks), time.time() - t_start))
        print("slowloris: the last slow connection closed %.1f s after the first"
              % (time.time() - t_start))
        check(d.alive(), "daemon alive after the slow connections")
    finally:
        for s in socks:
            s.close()
        d.stop()


def test_disk_full(tmp):
    fs = Tmpfs(os.path.join(tmp, "full"))
    if not fs.ok:
        print("SKIP disk full: cannot mount a tmpfs here (%s)" % fs.why)
        return
    try:
        d = Daemon(os.path.join(fs.path, "full.db"), "--quiet")
        try:
            st, h, j = d.json("POST", "/api/v1/simulations", sim_body(0))
            check(st == 200, "a write before the disk fills (%s)" % st)
            filler = fill(fs.path)
            codes = []
            for i in range(1, 40):
                st, h, j = d.json("POST", "/api/v1/simulations", sim_body(i))
                codes.append(st)
                if st == 507:
                    check(is_problem(st, h, j, 507), "disk full -> 507 problem+json")
                    break
            check(507 in codes and 500 not in codes, "disk full answers 507, never 500 (%s)"
                  % codes)
            st, h, j = d.json("GET", "/api/v1/simulations")
            check(st == 200 and j["total"] >= 1, "reads keep working on a full disk (%s)" % st)
            st, h, j = d.json("GET", "/healthz")
            check(st == 503 and "writes" in j.get("detail", ""),
                  "healthz: the store is not writable (%s %s)" % (st, j))
            os.remove(filler)
            st, h, j = d.json("POST", "/api/v1/simulations", sim_body(77))
            check(st == 200, "writes resume once space is back, no restart (%s)" % st)
            st, h, j = d.json("GET", "/healthz")
            check(st == 200, "healthz ok again (%s)" % st)
        finally:
            rc = d.stop()
        wal = os.path.join(fs.path, "full.db-wal")
        size = os.path.getsize(wal) if os.path.exists(wal) else 0
        check(rc == 0 and "stopped cleanly" in d.text() and size == 0,
              "stopped cleanly with the WAL truncated (rc %s, WAL %d bytes)" % (rc, size))
        # restart on a full disk with a WAL left behind: it starts, reads work
        d = Daemon(os.path.join(fs.path, "full.db"), "--quiet")
        try:
            st, h, j = d.json("POST", "/api/v1/simulations", sim_body(78))
            filler = fill(fs.path)
            st, h, j = d.json("GET", "/api/v1/simulations")
            check(st == 200, "reads after a restart on a full disk (%s)" % st)
        finally:
            d.proc.send_signal(__import__("signal").SIGTERM)
            rc = d.proc.wait(timeout=30)
        text = d.text()
        wal_size = os.path.getsize(wal) if os.path.exists(wal) else 0
        check(("stopped cleanly" in text) == (wal_size == 0 and rc == 0),
              "'stopped cleanly' only when the WAL was truncated (rc %s, WAL %d, log %r)"
              % (rc, wal_size, text[-200:]))
        os.remove(filler)
    finally:
        fs.close()


def chattr(flag, path):
    import subprocess
    return subprocess.run(["chattr", flag, path], capture_output=True).returncode == 0


def test_read_only(tmp):
    """The database file made immutable under a running daemon (chattr +i:
    read-only even for root): every write 503 whichever connection takes
    it, reads 200, healthz 503; writable again, writes resume."""
    db = os.path.join(tmp, "ro.db")
    d = Daemon(db, "--quiet", "--workers", "2")
    try:
        st, h, j = d.json("POST", "/api/v1/simulations", sim_body(0))
        if not chattr("+i", db):
            print("SKIP read-only store: chattr +i does not work here")
            return
        codes = [d.json("POST", "/api/v1/simulations", sim_body(i))[0] for i in range(1, 13)]
        check(codes == [503] * 12, "read-only store: every write 503 (%s)" % codes)
        st, h, j = d.json("GET", "/api/v1/simulations")
        check(st == 200 and j["total"] == 1, "reads work on a read-only store (%s)" % st)
        st, h, j = d.json("GET", "/healthz")
        check(st == 503, "healthz 503 on a read-only store (%s)" % st)
        chattr("-i", db)
        st, h, j = d.json("POST", "/api/v1/simulations", sim_body(50))
        check(st == 200, "writes again once writable (%s)" % st)
        st, h, j = d.json("GET", "/healthz")
        check(st == 200, "healthz ok again (%s)" % st)
    finally:
        chattr("-i", db)
        d.stop()
    fs = Tmpfs(os.path.join(tmp, "rofs"))
    if fs.ok:
        import subprocess
        try:
            dd = Daemon(os.path.join(fs.path, "x.db"), "--quiet")
            dd.stop()
            dd.log.close()
            check(fs.remount("ro"), "tmpfs remounted read-only")
            r = subprocess.run([daemon.DAEMON, "--listen", "127.0.0.1:0", "--db",
                                os.path.join(fs.path, "x.db")], capture_output=True,
                               text=True, timeout=20)
            check(r.returncode != 0 and "read-only" in r.stderr,
                  "start on a read-only file system: refused, saying so (%s %r)"
                  % (r.returncode, r.stderr[-200:]))
        finally:
            fs.close()


def test_second_daemon(tmp):
    import subprocess
    db = os.path.join(tmp, "lock.db")
    d = Daemon(db, "--quiet")
    try:
        r = subprocess.run([daemon.DAEMON, "--listen", "127.0.0.1:0", "--db", db],
                           capture_output=True, text=True, timeout=20)
        check(r.returncode != 0 and "in use by another crashpulsed" in r.stderr,
              "a second daemon on the same file refuses to start (%s %r)"
              % (r.returncode, r.stderr[-200:]))
        check(d.alive(), "the first daemon is unaffected")
    finally:
        d.stop()
    d = Daemon(db, "--quiet")
    check(d.alive(), "the file is free again once the first daemon stopped")
    d.stop()


def test_input_edges(tmp):
    d = Daemon(os.path.join(tmp, "edges.db"), "--quiet")
    try:
        a = d.json("POST", "/api/v1/simulations",
                   '{"model":"eidv","speed_kmh":40,"design":{"mu1":0.5},"end_time_s":0.05,'
                   '"params":{"c_o":0}}')
        b = d.json("POST", "/api/v1/simulations",
                   '{"model":"eidv","speed_kmh":40,"design":{"mu1":0.5},"end_time_s":0.05,'
                   '"params":{"c_o":-0.0}}')
        check(a[0] == 200 and b[0] == 200 and a[2]["id"] == b[2]["id"] and b[2]["cached"],
              "-0.0 and 0 are one cache key (%s %s)" % (a[2].get("id", "")[:12],
                                                         b[2].get("id", "")[:12]))
        st, h, j = d.json("GET", "/api/v1/models")
        v = json.load(open(os.path.join(daemon.ROOT, "models", "data", "kamal.json")))
        for mutate, field, what in (
                (lambda v: v["members"]["F1"].__setitem__("between", ["barrier", "barrier"]),
                 "vehicle.members.F1.between", "a member between the barrier and itself"),
                (lambda v: v["members"]["F2"].__setitem__("between", ["body"]),
                 "vehicle.members.F2.between", "a one-ended member"),
                (lambda v: v["members"]["F4"]["load_curve"].__setitem__(
                    "force_N", [0.0] * len(v["members"]["F4"]["load_curve"]["force_N"])),
                 "vehicle.members.F4.load_curve.force_N", "an all-zero force curve"),
                (lambda v: v["members"]["F3"].__setitem__("name", 7),
                 "vehicle.members.F3.name", "a member name that is not a string")):
            w = json.loads(json.dumps(v))
            mutate(w)
            body = json.dumps({"model": "kamal", "speed_kmh": 56, "end_time_s": 0.02,
                               "vehicle": w})
            n0 = db_rows(d)
            st, h, j = d.json("POST", "/api/v1/simulations", body)
            check(is_problem(st, h, j, 400, field) and db_rows(d) == n0,
                  "%s -> 400 naming %s, nothing stored (%s %s)" % (what, field, st,
                                                                 j.get("field")))
        ok = json.loads(json.dumps(v))
        ok["members"]["F1"]["between"] = ["cross_member", "body"]
        st, h, j = d.json("POST", "/api/v1/simulations", json.dumps(
            {"model": "kamal", "speed_kmh": 56, "end_time_s": 0.02, "vehicle": ok}))
        check(st == 200, "the true pair in either order is accepted (%s)" % st)
    finally:
        d.stop()


def computed(d):
    import re
    st, h, data = d.req("GET", "/metrics")
    m = re.search(rb"crashpulse_simulations_computed_total (\d+)", data)
    return int(m.group(1)) if m else -1


def test_single_flight(tmp):
    """16 concurrent identical uncached POSTs simulate once: the later
    callers wait for the first result (and say it was not theirs)."""
    import threading
    d = Daemon(os.path.join(tmp, "flight.db"), "--quiet", "--workers", "2")
    try:
        body = json.dumps({"model": "kamal_eidv", "speed_kmh": 51.5, "end_time_s": 0.15})
        before = computed(d)
        n = 16
        barrier = threading.Barrier(n)
        out = [None] * n

        def one(k):
            barrier.wait(10)
            st, h, j = d.json("POST", "/api/v1/simulations", body)
            out[k] = (st, j.get("id"), j.get("cached"), j.get("metrics", {}).get("hic15"))

        th = [threading.Thread(target=one, args=(k,)) for k in range(n)]
        for t in th:
            t.start()
        for t in th:
            t.join(60)
        ran = computed(d) - before
        check(all(o and o[0] == 200 for o in out) and len({o[1] for o in out}) == 1,
              "16 identical POSTs: all 200, one id")
        check(len({o[3] for o in out}) == 1, "every caller got the same metrics")
        check(ran == 1, "16 concurrent identical POSTs simulated once (%d runs)" % ran)
        check(sum(1 for o in out if o[2] is False) == 1,
              "exactly one answer says cached: false (%s)" % [o[2] for o in out])
    finally:
        d.stop()


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-hard-") as tmp:
        for t in (test_token, test_bad_token_file, test_external_needs_token, test_host, test_wide_listen_warns,
                  test_web_headers, test_framing, test_slowloris, test_disk_full, test_read_only,
                  test_second_daemon, test_input_edges, test_single_flight):
            try:
                t(tmp)
            except Exception as e:
                check(False, "%s raised %r" % (t.__name__, e))
    print("%d passed, %d failed" % (daemon.passed, daemon.failed))
    return 1 if daemon.failed else 0


if __name__ == "__main__":
    sys.exit(main())
