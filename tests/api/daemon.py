"""The one harness of the daemon suites (tests/api/test_*.py): the pass and
fail counters, the real crashpulsed started on a free port (port 0, read
back from its start-up line) with a database in a temporary folder, spoken
to over real HTTP, and the helpers every suite shares.  Every request goes
to 127.0.0.1 only; every wait is bounded.

    import daemon
    from daemon import Daemon, check, is_problem, wait_job

    def test_x(d): ...
    if __name__ == "__main__":
        sys.exit(daemon.run("x", (test_x,), "--quiet"))

A suite ends with daemon.summary(): "N passed, N failed" and its exit
status."""

import http.client
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", "build")
DAEMON = os.path.join(ROOT, BUILD, "crashpulsed")
CLI = os.path.join(ROOT, BUILD, "crashpulse")
HERE = os.path.dirname(os.path.abspath(__file__))

passed = 0
failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL %s" % what, file=sys.stderr, flush=True)
    return cond


def summary():
    """The closing line of a suite, and its exit status."""
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


class Daemon:
    """crashpulsed --listen LISTEN --db DB [--test-jobs] ARGS, its stderr in
    a log beside the database; ready once it logs the port it took."""

    def __init__(self, db, *args, test_jobs=True, listen="127.0.0.1:0"):
        self.db = db
        # The log lives beside the database, in the test's temporary folder.
        self.log = tempfile.NamedTemporaryFile(prefix="crashpulsed-", suffix=".log",
                                               dir=os.path.dirname(db), delete=False)
        self.proc = subprocess.Popen(
            [DAEMON, "--listen", listen, "--db", db,
             *(["--test-jobs"] if test_jobs else []), *args],
            stdout=subprocess.DEVNULL, stderr=self.log)
        self.port = None
        deadline = time.time() + 15
        while time.time() < deadline and self.port is None:
            m = re.search(r"listening on http://[^/\s]+:(\d+)/", self.text())
            if m:
                self.port = int(m.group(1))
            elif self.proc.poll() is not None:
                break
            else:
                time.sleep(0.02)
        if self.port is None:
            raise RuntimeError("daemon did not start:\n" + self.text())

    def text(self):
        with open(self.log.name, errors="replace") as f:
            return f.read()

    def req(self, method, path, body=None, headers=None, timeout=60):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        h = dict(headers or {})
        if body is not None and "Content-Type" not in h:
            h["Content-Type"] = "application/json"
        if isinstance(body, str):
            body = body.encode()
        c.request(method, path, body=body, headers=h)
        r = c.getresponse()
        data = r.read()
        c.close()
        return r.status, {k.lower(): v for k, v in r.getheaders()}, data

    def json(self, method, path, body=None, headers=None):
        st, h, data = self.req(method, path, body, headers)
        try:
            j = json.loads(data) if data else None
        except ValueError:
            j = None
        return st, h, j

    def alive(self):
        try:
            st, _, _ = self.req("GET", "/healthz", timeout=10)
            return st == 200 and self.proc.poll() is None
        except OSError:
            return False

    def stop(self, sig=signal.SIGTERM, timeout=20):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


def db_count(db, sql="SELECT count(*) FROM simulations", args=()):
    con = sqlite3.connect(db, timeout=10)
    try:
        return con.execute(sql, args).fetchone()[0]
    finally:
        con.close()


def is_problem(st, h, j, status, field=None):
    ok = (st == status and h.get("content-type", "").startswith("application/problem+json")
          and isinstance(j, dict) and j.get("status") == status
          and isinstance(j.get("title"), str) and isinstance(j.get("detail"), str))
    if field is not None:
        ok = ok and isinstance(j.get("field"), str) and j["field"].startswith(field)
    return ok


def wait_job(d, loc, statuses=("done", "failed", "cancelled"), timeout=30):
    deadline = time.time() + timeout
    j = None
    while time.time() < deadline:
        st, _, j = d.json("GET", loc)
        if st == 200 and j["status"] in statuses:
            return j
        time.sleep(0.05)
    return j


def post(d, path, body):
    """POST BODY (a dict) as JSON to PATH."""
    return d.json("POST", path, json.dumps(body))


def run_job(d, path, body, timeout=120):
    """POST a job and wait for its end: (status of the POST, the job)."""
    st, h, j = post(d, path, body)
    if st not in (200, 202):
        return st, j
    return st, wait_job(d, h.get("location", "/x"), timeout=timeout)


def attempt(t, *args):
    """Run one test; a crash of the test is a failure, not an abort."""
    try:
        t(*args)
    except Exception as e:
        check(False, "%s raised %r" % (t.__name__, e))


def run(name, tests, *args, test_jobs=False):
    """A suite of TESTS, each given one daemon (crashpulsed ARGS on a
    fresh database in a temporary folder); ends with summary()."""
    if not os.access(DAEMON, os.X_OK):
        print("no %s: run make build first" % DAEMON, file=sys.stderr)
        check(False, "%s: no daemon" % name)
        return summary()
    with tempfile.TemporaryDirectory(prefix="crashpulse-%s-" % name) as tmp:
        d = Daemon(os.path.join(tmp, name + ".db"), *args, test_jobs=test_jobs)
        try:
            for t in tests:
                attempt(t, d)
        finally:
            d.stop()
    return summary()


class Tmpfs:
    """A small tmpfs of the test's own (root only), unmounted at the end."""

    def __init__(self, path, size="3m"):
        self.path = path
        os.makedirs(path, exist_ok=True)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", path],
                           capture_output=True, text=True)
        self.ok = r.returncode == 0
        self.why = r.stderr.strip()

    def remount(self, mode):
        return subprocess.run(["mount", "-o", "remount," + mode, self.path]).returncode == 0

    def close(self):
        subprocess.run(["umount", "-l", self.path], capture_output=True)


def fill(path):
    """Fill the file system of path; returns the filler's name."""
    name = os.path.join(path, "filler")
    with open(name, "wb") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError:
            pass
    return name


def sim_body(i):
    """A short bl simulation, a distinct one per i (a new row each)."""
    return json.dumps({"model": "bl", "speed_kmh": 30 + i * 0.01, "end_time_s": 0.05})
