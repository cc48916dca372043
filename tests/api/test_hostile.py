#!/usr/bin/env python3
"""Hostile clients, second round (issue 20, items 3-6 and two of 8): slow
request bodies, decompression bombs, unauthenticated uploads, cross-site
uploads, duplicate channel codes, the 503 detail of a full disk; and a
bounded repeat of the probe's loads, which must keep the daemon under
512 MB and /healthz under 1 s at p99 (the figures are printed; they are
in docs/daemon.md "Security").  The real daemon on 127.0.0.1, port 0, a
temporary database (the Daemon helper of daemon.py); every connection
goes to the loopback range; counts and times are bounded.  Ends with "N
passed, N failed"."""

import http.client
import io
import json
import os
import socket
import struct
import subprocess
import sys
import tarfile
import tempfile
import threading
import time
import zipfile

import daemon
from daemon import Daemon, check, is_problem

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "..", "signal", "gen_test.py")
TOKEN = "h0stile-token-0123456789"
SIM = b'{"model":"bl","speed_kmh":50,"end_time_s":0.05}'
BOMB_BYTES = 240 * 1000 * 1000
MIB = 1 << 20


def auth():
    return {"Authorization": "Bearer " + TOKEN}


def proc_kb(d, key):
    """VmRSS / VmHWM (peak) of the daemon, kB."""
    with open("/proc/%d/status" % d.proc.pid) as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return -1


def rss_mb(d):
    return proc_kb(d, "VmRSS") / 1024.0


def peak_mb(d):
    return proc_kb(d, "VmHWM") / 1024.0


class Healthz(threading.Thread):
    """GET /healthz every gap seconds until stopped: latencies (a failure
    or a timeout counts as 5 s) and the daemon's largest RSS seen."""

    def __init__(self, d, gap=0.1):
        super().__init__(daemon=True)
        self.d, self.gap = d, gap
        self.lat, self.fails, self.max_rss = [], 0, 0.0
        self.stop_ = threading.Event()

    def run(self):
        while not self.stop_.is_set():
            t0 = time.time()
            ok = False
            try:
                c = http.client.HTTPConnection("127.0.0.1", self.d.port, timeout=5)
                c.request("GET", "/healthz")
                ok = c.getresponse().status == 200
                c.close()
            except OSError:
                pass
            self.lat.append(time.time() - t0 if ok else 5.0)
            self.fails += not ok
            try:
                self.max_rss = max(self.max_rss, rss_mb(self.d))
            except OSError:
                pass
            self.stop_.wait(self.gap)

    def finish(self):
        self.stop_.set()
        self.join(10)
        lat = sorted(self.lat) or [99.0]
        return (lat[len(lat) // 2], lat[int(0.99 * (len(lat) - 1))], lat[-1], len(lat),
                self.fails)


def connect(port, src="127.0.0.1", timeout=5):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.settimeout(timeout)
    s.bind((src, 0))
    s.connect(("127.0.0.1", port))
    return s


def head(path, ctype, length, extra=""):
    return ("POST %s HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: %s\r\n"
            "Content-Length: %d\r\n%s\r\n" % (path, ctype, length, extra)).encode()


def read_answer(s, timeout):
    """What comes back within timeout (until the peer closes), b"" if nothing."""
    s.settimeout(timeout)
    out = b""
    end = time.time() + timeout
    try:
        while time.time() < end:
            b = s.recv(65536)
            if not b:
                break
            out += b
            if b"\r\n\r\n" in out:
                hd, _, body = out.partition(b"\r\n\r\n")
                for line in hd.split(b"\r\n"):
                    if line.lower().startswith(b"content-length:"):
                        if len(body) >= int(line.split(b":")[1]):
                            return out
    except OSError:
        pass
    return out


def closed(s):
    """1 if the daemon closed s (end of stream or reset)."""
    try:
        s.setblocking(False)
        b = s.recv(65536)
        while b:
            b = s.recv(65536)
        return 1
    except BlockingIOError:
        return 0
    except OSError:
        return 1


def iso_files(tmp):
    d = os.path.join(tmp, "iso")
    if not os.path.isdir(d):
        subprocess.run([sys.executable, GEN, d], check=True)
    out = {}
    for root, _, files in os.walk(d):
        for f in sorted(files):
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, d)] = fh.read()
    return out


def zip_of(files):
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr("T1/" + name, data)
    return b.getvalue()


def tgz_of(files):
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode="w:gz") as t:
        for name, data in files.items():
            ti = tarfile.TarInfo("T1/" + name)
            ti.size = len(data)
            t.addfile(ti, io.BytesIO(data))
    return b.getvalue()


_bombs = {}


def bomb(tmp, kind="zip"):
    """The test folder with its fifth channel file 240 MB of zeros."""
    if kind not in _bombs:
        files = iso_files(tmp)
        files["Channel/T1.005"] = b"\0" * BOMB_BYTES
        _bombs[kind] = zip_of(files) if kind == "zip" else tgz_of(files)
    return _bombs[kind]


def lying_zip(tmp):
    """The zip bomb whose big entry declares 1,000 bytes (central directory
    and local header): only counting while inflating stops it."""
    z = bytearray(bomb(tmp))
    name = b"T1/Channel/T1.005"
    i = z.find(b"PK\x01\x02")
    while i >= 0:
        nl = struct.unpack_from("<H", z, i + 28)[0]
        if bytes(z[i + 46:i + 46 + nl]) == name:
            struct.pack_into("<I", z, i + 24, 1000)
            lho = struct.unpack_from("<I", z, i + 42)[0]
            struct.pack_into("<I", z, lho + 22, 1000)
        i = z.find(b"PK\x01\x02", i + 4)
    return bytes(z)


def csv_test(codes=("10VEHC000000ACXP",), rows=2000):
    lines = ["time_s," + ",".join("%s[g]" % c for c in codes)]
    for i in range(rows):
        v = -30.0 if i < 1000 else 0.0
        lines.append("%.6f," % (i * 1e-4) + ",".join("%g" % v for _ in codes))
    return ("\n".join(lines) + "\n").encode()


def post(d, path, body, ctype, headers=None):
    h = {"Content-Type": ctype}
    h.update(headers or {})
    return d.json("POST", path, body, h)


def stored(d, headers=None):
    st, _, j = d.json("GET", "/api/v1/tests", None, headers)
    return j["total"] if st == 200 else -1


# -- item 3: slow bodies ---------------------------------------------------

def test_slow_body(tmp):
    """200 connections from 10 addresses, a complete head, then a body byte
    a second: past --max-body-conns they get 503 (or the slowest body is
    closed to make room); the others are closed once --body-timeout has
    passed below --body-min-rate; /healthz answers within 1 s throughout;
    a new upload gets in past slow bodies."""
    d = Daemon(os.path.join(tmp, "slow.db"), "--quiet", "--body-timeout", "3",
               "--body-min-rate", "1000", "--max-body-conns", "64")
    socks = []
    try:
        probe = Healthz(d)
        probe.start()
        for i in range(200):
            try:
                s = connect(d.port, "127.0.0.%d" % (2 + i % 10))
                s.sendall(head("/api/v1/simulations", "application/json", 100000) + b"{")
                socks.append(s)
            except OSError:
                pass
        time.sleep(0.5)
        held = sum(1 - closed(s) for s in socks)
        check(held <= 64, "at most --max-body-conns 64 bodies held (%d of %d; the others "
              "503 or closed as the slowest)" % (held, len(socks)))
        t0 = time.time()
        while time.time() - t0 < 5:
            for s in socks:
                try:
                    s.send(b" ")
                except OSError:
                    pass
            time.sleep(1)
        left = sum(1 - closed(s) for s in socks)
        check(left == 0, "every slow body closed past --body-timeout 3 s (%d open)" % left)
        p50, p99, mx, n, fails = probe.finish()
        print("slow bodies: %d held of 200 after 0.5 s, %d open after 5 s; healthz p50 %.4f s, "
              "p99 %.4f s, max %.4f s, %d failed of %d" % (held, left, p50, p99, mx, fails, n))
        check(p99 < 1.0 and fails == 0, "healthz p99 %.3f s, %d failed of %d under slow bodies"
              % (p99, fails, n))
        # the room is full of slow bodies again: a real upload still gets in
        for i in range(100):
            try:
                s = connect(d.port, "127.0.0.%d" % (2 + i % 10))
                s.sendall(head("/api/v1/simulations", "application/json", 100000) + b"{")
                socks.append(s)
            except OSError:
                pass
        time.sleep(1.5)
        st, h, j = post(d, "/api/v1/tests?speed_kmh=50", csv_test(), "text/csv")
        check(st == 201, "an upload past 64 slow bodies is stored (the slowest closed for "
              "it) (%s %s)" % (st, (j or {}).get("detail")))
        # a body that is slow but above the rate is not cut
        s = connect(d.port)
        body = SIM + b" " * 20000
        s.sendall(head("/api/v1/simulations", "application/json", len(body)))
        for k in range(0, len(body), 1000):
            s.sendall(body[k:k + 1000])
            time.sleep(0.2)
        out = read_answer(s, 20)
        s.close()
        check(out.startswith(b"HTTP/1.1 200"), "a 4 s body at 5 kB/s (above the rate) is "
              "answered (%r)" % out[:40])
        check(d.alive(), "daemon alive after slow bodies")
    finally:
        for s in socks:
            s.close()
        d.stop()


# -- item 4: decompression bombs --------------------------------------------

def test_bombs(tmp):
    d = Daemon(os.path.join(tmp, "bomb.db"), "--quiet")
    try:
        z = bomb(tmp)
        print("zip bomb: %d bytes, inflating to %d" % (len(z), BOMB_BYTES))
        for body, ctype, what in ((z, "application/zip", "a 240 MB zip bomb"),
                                  (lying_zip(tmp), "application/zip",
                                   "a zip bomb that declares 1,000 bytes"),
                                  (bomb(tmp, "tgz"), "application/gzip", "a 240 MB tar.gz bomb")):
            t0 = time.time()
            st, h, j = post(d, "/api/v1/tests?speed_kmh=50", body, ctype)
            dt = time.time() - t0
            check(is_problem(st, h, j, 413, "body") and "upload-bytes" in j.get("detail", ""),
                  "%s -> 413 naming the upload-bytes budget (%s %s)" % (what, st,
                                                                       (j or {}).get("detail")))
            check(dt < 10, "%s refused in %.2f s" % (what, dt))
            print("bomb: %s (%d bytes) -> %s in %.2f s, peak RSS so far %.0f MB"
                  % (what, len(body), st, dt, peak_mb(d)))
        check(stored(d) == 0, "no bomb stored")
        check(peak_mb(d) < 200, "peak RSS %.0f MB after three bombs (< 200 MB)" % peak_mb(d))
        ok = iso_files(tmp)
        st, h, j = post(d, "/api/v1/tests", zip_of(ok), "application/zip")
        check(st == 201, "the real test as a zip is still stored (%s)" % st)
        st, h, j = post(d, "/api/v1/tests", tgz_of(ok), "application/gzip")
        check(st == 201 and j.get("format") == "isomme",
              "and as a tar.gz (%s %s)" % (st, (j or {}).get("detail")))
        if st == 201:
            st, h, body = d.req("GET", "/api/v1/tests/%s/channels/11HEAD0000H3ACXP.csv?cfc=1000"
                                % j["id"])
            check(st == 200 and body.startswith(b"time_s,"), "its channel CSV (%s)" % st)
        d2 = Daemon(os.path.join(tmp, "bomb2.db"), "--quiet", "--max-upload-samples", "5000")
        try:
            st, h, j = post(d2, "/api/v1/tests", zip_of(ok), "application/zip")
            check(is_problem(st, h, j, 413, "body") and "upload-samples" in j["detail"],
                  "--max-upload-samples 5000: a test of more samples -> 413 (%s %s)"
                  % (st, (j or {}).get("detail")))
            st, h, j = post(d2, "/api/v1/tests?speed_kmh=50",
                            csv_test(rows=6000), "text/csv")
            check(is_problem(st, h, j, 413, "body") and "upload-samples" in j["detail"],
                  "and a CSV of 6,000 rows -> 413 (%s)" % st)
        finally:
            d2.stop()
    finally:
        d.stop()


def big_test(tmp, n=780000):
    """The test folder with each of its five channels n samples long."""
    files = iso_files(tmp)
    for k in ("001", "002", "003", "004", "005"):
        c = files["Channel/T1." + k].decode("latin-1").splitlines()
        h = [l for l in c if ":" in l and not l[:1].isdigit() and not l.startswith("-")]
        h = [("Number of samples".ljust(28) + ":%d" % n) if l.startswith("Number of samples")
             else l for l in h]
        files["Channel/T1." + k] = ("\n".join(h) + "\n" + "0.5\n" * n).encode("latin-1")
    return zip_of(files)


def test_off_network(tmp):
    """With one network thread, the analysis of a 3.9-million-sample upload
    and four channel reads of it run on the upload workers: /healthz
    answers meanwhile; SIGTERM with an upload parked answers it and stops
    cleanly."""
    d = Daemon(os.path.join(tmp, "off.db"), "--quiet", "--threads", "1")
    try:
        z = big_test(tmp)
        probe = Healthz(d, 0.05)
        probe.start()
        t0 = time.time()
        st, h, j = post(d, "/api/v1/tests", z, "application/zip")
        t_up = time.time() - t0
        check(st == 201, "a 3.9-million-sample test is stored (%s %s)" % (st, (j or {}).get("detail")))
        res = []

        def get():
            s, _, b = d.req("GET", "/api/v1/tests/%s/channels/10VEHC000000ACXP.csv?cfc=60"
                            % j["id"], timeout=120)
            res.append(s)
        ts = [threading.Thread(target=get) for _ in range(4)]
        t0 = time.time()
        for t in ts:
            t.start()
        for t in ts:
            t.join(120)
        t_get = time.time() - t0
        p50, p99, mx, n, fails = probe.finish()
        print("off the network thread: upload analysed in %.2f s, 4 channel GETs in %.2f s; "
              "healthz on the one network thread p50 %.4f s, p99 %.4f s, max %.4f s, %d failed "
              "of %d; peak RSS %.0f MB" % (t_up, t_get, p50, p99, mx, fails, n, peak_mb(d)))
        check(res == [200] * 4, "4 concurrent channel GETs -> 200 (%s)" % res)
        check(mx < 0.3 and fails == 0, "healthz within 0.3 s while they ran (max %.3f s)" % mx)
        # SIGTERM while an upload is being analysed: answered, then a clean stop
        out = []
        z2 = big_test(tmp, 780001)
        t = threading.Thread(target=lambda: out.append(
            post(d, "/api/v1/tests", z2, "application/zip")[0]))
        t.start()
        time.sleep(0.3)
        rc = d.stop()
        t.join(30)
        check(out == [201] and rc == 0 and "stopped cleanly" in d.text(),
              "SIGTERM with an upload parked: answered %s, exit %s" % (out, rc))
    finally:
        d.stop()


def test_channels_from_store(tmp):
    """A channel is read back from the row stored at upload, never from the
    upload: with the stored upload wiped, every channel CSV (raw and
    filtered) is still answered, byte for byte as before."""
    import sqlite3
    db = os.path.join(tmp, "chan.db")
    d = Daemon(db, "--quiet")
    try:
        st, h, j = post(d, "/api/v1/tests", zip_of(iso_files(tmp)), "application/zip")
        check(st == 201, "stored (%s)" % st)
        codes = [c["code"] for c in j["channels"]]
        urls = ["/api/v1/tests/%s/channels/%s.csv%s" % (j["id"], c, q)
                for c in codes for q in ("", "?cfc=60", "?cfc=1000")]
        before = [d.req("GET", u)[2] for u in urls]
        con = sqlite3.connect(db, timeout=10)
        con.execute("UPDATE crash_tests SET data = x'00' WHERE id = ?", (j["id"],))
        con.commit()
        con.close()
        after = [d.req("GET", u) for u in urls]
        check(all(a[0] == 200 for a in after) and [a[2] for a in after] == before,
              "%d channel CSVs answered from the store, unchanged, with the upload wiped (%s)"
              % (len(urls), sorted(set(a[0] for a in after))))
        st, h, jj = d.json("GET", "/api/v1/tests/%s/channels/10NOPE000000ACXP.csv" % j["id"])
        check(is_problem(st, h, jj, 404, "code"), "an unknown code -> 404 naming code (%s)" % st)
        st, h, body = d.req("GET", "/api/v1/tests/%s/channels/10vehc000000acxp.csv" % j["id"])
        check(st == 404, "a lower-case code is read from the (wiped) upload: 404 (%s)" % st)
    finally:
        d.stop()


# -- item 5: unauthenticated uploads -----------------------------------------

def test_unauthenticated_upload(tmp):
    tok = os.path.join(tmp, "token")
    with open(tok, "w") as f:
        f.write(TOKEN + "\n")
    d = Daemon(os.path.join(tmp, "auth.db"), "--quiet", "--token-file", tok)
    try:
        for extra, want, what in (("", b"HTTP/1.1 401", "no token"),
                                  ("Authorization: Bearer wrong-token-000000\r\n",
                                   b"HTTP/1.1 401", "a wrong token")):
            s = connect(d.port)
            t0 = time.time()
            s.sendall(head("/api/v1/tests", "application/zip", 64 * MIB, extra))
            out = read_answer(s, 3)
            s.close()
            check(out.startswith(want) and b"application/problem+json" in out,
                  "a 64 MiB upload with %s -> 401 from the head, before the body (%r, %.2f s)"
                  % (what, out[:30], time.time() - t0))
        s = connect(d.port)
        s.sendall(head("/api/v1/tests", "text/plain", 64 * MIB,
                       "Authorization: Bearer %s\r\n" % TOKEN))
        out = read_answer(s, 3)
        s.close()
        check(out.startswith(b"HTTP/1.1 415"), "text/plain with the token -> 415 from the head "
              "(%r)" % out[:30])
        # 30 unauthenticated 64 MiB trickles: each is answered and closed
        rss0 = rss_mb(d)
        socks, sent = [], 0
        for i in range(30):
            s = connect(d.port, "127.0.0.%d" % (2 + i % 10))
            s.sendall(head("/api/v1/tests", "application/zip", 64 * MIB))
            socks.append(s)
        chunk = b"\0" * 65536
        for _ in range(64):
            for s in socks:
                try:
                    s.settimeout(0.05)
                    sent += s.send(chunk)
                except OSError:
                    pass
        gone = sum(closed(s) for s in socks)
        for s in socks:
            s.close()
        print("unauthenticated: 30 x 64 MiB uploads, %.1f MiB taken by the sockets before "
              "they closed; RSS %.0f -> %.0f MB, peak %.0f MB" % (sent / MIB, rss0, rss_mb(d),
                                                                 peak_mb(d)))
        check(gone == 30, "30 unauthenticated uploads closed (%d)" % gone)
        check(rss_mb(d) < rss0 + 50 and peak_mb(d) < 200,
              "RSS %.0f -> %.0f MB (peak %.0f MB) after 30 unauthenticated 64 MiB uploads "
              "(%.1f MiB written into their sockets)" % (rss0, rss_mb(d), peak_mb(d), sent / MIB))
        st, h, j = post(d, "/api/v1/tests?speed_kmh=50", csv_test(), "text/csv", auth())
        check(st == 201, "with the token an upload is stored (%s %s)" % (st, (j or {}).get("detail")))
        check(d.alive(), "daemon alive")
    finally:
        d.stop()


# -- item 6: CSRF --------------------------------------------------------------

def test_csrf(tmp):
    d = Daemon(os.path.join(tmp, "csrf.db"), "--quiet")
    try:
        z = zip_of(iso_files(tmp))
        me = "http://127.0.0.1:%d" % d.port
        for body, ctype, hdrs, want, field, what in (
                (z, "text/plain", {}, 415, "Content-Type", "a zip sent as text/plain"),
                (z, "text/plain;charset=UTF-8", {"Origin": "http://evil.example"}, 403, "Origin",
                 "text/plain from another origin"),
                (z, "application/x-www-form-urlencoded", {}, 415, "Content-Type", "a form post"),
                (z, "multipart/form-data; boundary=x", {}, 415, "Content-Type", "a multipart form"),
                (z, "application/zip", {"Origin": "http://evil.example"}, 403, "Origin",
                 "a zip from origin evil.example"),
                (z, "application/zip", {"Origin": "null"}, 403, "Origin", "Origin: null"),
                (z, "application/zip", {"Origin": me + ".evil.example"}, 403, "Origin",
                 "an origin that begins like ours"),
                (z, "application/zip", {"Origin": "http://127.0.0.1:%d" % (d.port + 1)}, 403,
                 "Origin", "another port of ours"),
                (z, "application/zip", {"Sec-Fetch-Site": "cross-site"}, 403, "Sec-Fetch-Site",
                 "Sec-Fetch-Site: cross-site"),
                (z, "", {}, 415, "Content-Type", "no Content-Type")):
            h = dict(hdrs)
            if ctype:
                h["Content-Type"] = ctype
            c = http.client.HTTPConnection("127.0.0.1", d.port, timeout=30)
            c.putrequest("POST", "/api/v1/tests?speed_kmh=50")
            for k, v in h.items():
                c.putheader(k, v)
            c.putheader("Content-Length", str(len(body)))
            c.endheaders(body)
            r = c.getresponse()
            data = r.read()
            c.close()
            try:
                j = json.loads(data)
            except ValueError:
                j = None
            rh = {k.lower(): v for k, v in r.getheaders()}
            check(is_problem(r.status, rh, j, want, field), "%s -> %d naming %s (%s %s)"
                  % (what, want, field, r.status, (j or {}).get("detail")))
            check(not any(k.startswith("access-control-") for k in rh),
                  "%s: no CORS header" % what)
        check(stored(d) == 0, "no cross-site upload stored")
        st, h, j = post(d, "/api/v1/simulations", SIM, "text/plain")
        check(is_problem(st, h, j, 415, "Content-Type"), "a simulation as text/plain -> 415 (%s)" % st)
        st, h, j = d.json("DELETE", "/api/v1/jobs/" + "0" * 64, None,
                          {"Origin": "http://evil.example"})
        check(is_problem(st, h, j, 403, "Origin"), "DELETE from another origin -> 403 (%s)" % st)
        st, h, data = d.req("OPTIONS", "/api/v1/tests", None,
                            {"Origin": "http://evil.example",
                             "Access-Control-Request-Method": "POST",
                             "Access-Control-Request-Headers": "content-type"})
        check(st >= 400 and not any(k.startswith("access-control-") for k in h),
              "a preflight from another origin gets no CORS answer (%s %s)" % (st, sorted(h)))
        st, h, j = post(d, "/api/v1/tests", z, "application/zip",
                        {"Origin": me, "Sec-Fetch-Site": "same-origin"})
        check(st == 201, "the same upload from our own origin -> 201 (%s %s)"
              % (st, (j or {}).get("detail")))
        st, h, j = post(d, "/api/v1/simulations", SIM, "application/json",
                        {"Origin": "http://localhost:%d" % d.port, "Host": "localhost:%d" % d.port})
        check(st == 200, "a simulation from http://localhost:PORT to Host localhost:PORT (%s)" % st)
        st, h, j = d.json("GET", "/api/v1/tests", None, {"Origin": "http://evil.example"})
        check(st == 200 and not any(k.startswith("access-control-") for k in h),
              "a read from another origin is answered, with no CORS header (%s)" % st)
    finally:
        d.stop()


# -- item 8: duplicate codes, the 503 detail -------------------------------------

def test_duplicate_codes(tmp):
    d = Daemon(os.path.join(tmp, "dup.db"), "--quiet")
    try:
        st, h, j = post(d, "/api/v1/tests?speed_kmh=50",
                        csv_test(("10VEHC000000ACXP", "10VEHC000000ACXP")), "text/csv")
        check(is_problem(st, h, j, 400, "body") and "10VEHC000000ACXP" in j.get("detail", ""),
              "two channels of one code -> 400 naming the code (%s %s)"
              % (st, (j or {}).get("detail")))
        files = iso_files(tmp)
        # the fifth channel file given the code of the fourth
        c4 = files["Channel/T1.004"].decode("latin-1")
        c5 = files["Channel/T1.005"].decode("latin-1")
        code4 = [l.split(":", 1)[1].strip() for l in c4.splitlines()
                 if l.startswith("Channel code")][0]
        lines = [("Channel code".ljust(28) + ":" + code4) if l.startswith("Channel code") else l
                 for l in c5.splitlines()]
        files["Channel/T1.005"] = ("\n".join(lines) + "\n").encode("latin-1")
        st, h, j = post(d, "/api/v1/tests", zip_of(files), "application/zip")
        check(is_problem(st, h, j, 400) and code4 in j.get("detail", ""),
              "an ISO-MME folder with a code twice -> 400 naming %s (%s %s)"
              % (code4, st, (j or {}).get("detail")))
        check(stored(d) == 0, "neither stored")
    finally:
        d.stop()


def test_full_disk_detail(tmp):
    from daemon import Tmpfs, fill
    fs = Tmpfs(os.path.join(tmp, "full"))
    if not fs.ok:
        print("SKIP full disk detail: cannot mount a tmpfs here (%s)" % fs.why)
        return
    try:
        d = Daemon(os.path.join(fs.path, "full.db"), "--quiet")
        try:
            filler = fill(fs.path)
            for i in range(40):
                st, _, _ = post(d, "/api/v1/simulations",
                                json.dumps({"model": "bl", "speed_kmh": 30 + i * 0.01,
                                            "end_time_s": 0.05}), "application/json")
                if st == 507:
                    break
            st, h, j = d.json("GET", "/healthz")
            det = (j or {}).get("detail", "")
            check(st == 503 and det.count("reads still work") == 1,
                  "healthz on a full disk: 'reads still work' said once (%s %r)" % (st, det))
            os.remove(filler)
        finally:
            d.stop()
    finally:
        fs.close()


# -- the probe's loads, bounded ------------------------------------------------------

def test_load(tmp):
    """2,000 slow-body connections from 20 addresses for 30 s, 8 concurrent
    zip bombs (4 of them lying about their size, so inflated up to the
    budget) and 30 unauthenticated 64 MiB trickles at once, on a daemon
    with its defaults and a token."""
    tok = os.path.join(tmp, "token")
    with open(tok, "w") as f:
        f.write(TOKEN + "\n")
    zs = [bomb(tmp), lying_zip(tmp)]
    d = Daemon(os.path.join(tmp, "load.db"), "--quiet", "--token-file", tok)
    socks, trick = [], []
    results = []
    try:
        probe = Healthz(d)
        probe.start()
        t_start = time.time()
        for i in range(2000):
            try:
                s = connect(d.port, "127.0.0.%d" % (2 + i % 20))
                s.sendall(head("/api/v1/simulations", "application/json", 100000,
                               "Authorization: Bearer %s\r\n" % TOKEN) + b"{")
                socks.append(s)
            except OSError:
                pass

        def one_bomb(z):
            # a client that honours Retry-After on 503 (bodies all in flight)
            for _ in range(10):
                try:
                    c = http.client.HTTPConnection("127.0.0.1", d.port, timeout=120)
                    c.request("POST", "/api/v1/tests", z, dict(auth(), **{"Content-Type":
                                                                         "application/zip"}))
                    r = c.getresponse()
                    r.read()
                    c.close()
                    if r.status == 503:
                        time.sleep(int(r.getheader("Retry-After", "1")))
                        continue
                    results.append(r.status)
                    return
                except OSError as e:
                    results.append(repr(e))
                    return
            results.append(503)

        # half of them declare their size, half lie (inflated to the budget)
        bombs = [threading.Thread(target=one_bomb, args=(zs[i % 2],)) for i in range(8)]
        for t in bombs:
            t.start()
        for i in range(30):
            try:
                s = connect(d.port, "127.0.0.%d" % (30 + i % 10))
                s.sendall(head("/api/v1/tests", "application/zip", 64 * MIB))
                trick.append(s)
            except OSError:
                pass
        while time.time() - t_start < 30:
            for s in socks + trick:
                try:
                    s.setblocking(False)
                    s.send(b" ")
                except OSError:
                    pass
            time.sleep(5)
        for t in bombs:
            t.join(60)
        busy = sum(1 for s in socks if closed(s))
        p50, p99, mx, n, fails = probe.finish()
        peak = peak_mb(d)
        print("load: %d slow bodies (%d closed: 503 past --max-body-conns or the body "
              "deadline), 8 bombs -> %s, 30 unauthenticated trickles; peak RSS %.0f MB "
              "(largest sampled %.0f MB); healthz p50 %.4f s, p99 %.4f s, max %.4f s, "
              "%d failed of %d" % (len(socks), busy, results, peak, probe.max_rss, p50, p99,
                                   mx, fails, n))
        check(peak < 512, "peak RSS %.0f MB under the loads (< 512 MB)" % peak)
        check(p99 < 1.0 and fails == 0, "healthz p99 %.3f s under the loads (< 1 s), %d failed"
              % (p99, fails))
        check(results.count(413) == 8 or all(r in (413, 429) for r in results),
              "every bomb refused with 413 (or 429) (%s)" % results)
        check(d.alive(), "daemon alive after the loads")
    finally:
        for s in socks + trick:
            s.close()
        d.stop()


def main():
    only = sys.argv[1:]
    with tempfile.TemporaryDirectory(prefix="crashpulse-hostile-") as tmp:
        for t in (test_slow_body, test_bombs, test_off_network, test_channels_from_store,
                  test_unauthenticated_upload, test_csrf,
                  test_duplicate_codes, test_full_disk_detail, test_load):
            if only and t.__name__ not in only:
                continue
            t0 = time.time()
            try:
                t(tmp)
            except Exception as e:
                check(False, "%s raised %r" % (t.__name__, e))
            print("-- %s: %.1f s" % (t.__name__, time.time() - t0))
    print("%d passed, %d failed" % (daemon.passed, daemon.failed))
    return 1 if daemon.failed else 0


if __name__ == "__main__":
    sys.exit(main())
