#!/usr/bin/env python3
"""The store's write-fault flag (issue 20 item 8): on a full disk (a small
tmpfs of the test's own; root only, else SKIP) writes answer 507 and
/healthz 503, and a write that changes nothing -- a POST of a sweep job
already done (an empty transaction), a POST of a simulation already
stored -- succeeds without clearing the flag: /healthz stays 503 and
the next new write is 507 again, round after round.  Once space is back
a new write succeeds and /healthz is 200.  The real daemon on a free
loopback port (daemon.Daemon); bounded loops.  Ends with "N passed, N
failed"."""

import json
import os
import subprocess
import sys
import tempfile
import time

import daemon
from daemon import Daemon, Tmpfs, check, fill, is_problem, sim_body

SWEEP = '{"model":"bl","speed_kmh":50,"end_time_s":0.05,"grid":{"speed_kmh":[30,40]}}'


def test_flag(tmp):
    fs = Tmpfs(os.path.join(tmp, "full"))
    if not fs.ok:
        print("SKIP write-fault flag: cannot mount a tmpfs here (%s)" % fs.why)
        return
    try:
        d = Daemon(os.path.join(fs.path, "full.db"), "--quiet", test_jobs=False)
        try:
            st, h, j = d.json("POST", "/api/v1/simulations", sim_body(0))
            check(st == 200, "a simulation stored before the disk fills (%s)" % st)
            st, h, j = d.json("POST", "/api/v1/sweeps", SWEEP)
            check(st in (200, 202), "a sweep job before the disk fills (%s)" % st)
            jid = j.get("id", "")
            for _ in range(300):
                if d.json("GET", "/api/v1/jobs/" + jid)[2].get("status") == "done":
                    break
                time.sleep(0.1)
            check(d.json("GET", "/api/v1/jobs/" + jid)[2].get("status") == "done",
                  "the sweep job is done")
            filler = fill(fs.path)
            codes = []
            for i in range(1, 40):
                st, h, j = d.json("POST", "/api/v1/simulations", sim_body(i))
                codes.append(st)
                if st == 507:
                    break
            check(codes and codes[-1] == 507 and 500 not in codes,
                  "disk full: a new write answers 507 (%s)" % codes)
            st, h, j = d.json("GET", "/healthz")
            check(st == 503, "healthz 503 after the 507 (%s)" % st)
            rounds = []
            for r in range(5):
                a = d.json("POST", "/api/v1/sweeps", SWEEP)[0]
                b = d.json("POST", "/api/v1/simulations", sim_body(0))[0]
                hz = d.json("GET", "/healthz")[0]
                n = d.json("POST", "/api/v1/simulations", sim_body(100 + r))[0]
                hz2 = d.json("GET", "/healthz")[0]
                rounds.append((a, b, hz, n, hz2))
            check(all(x[0] in (200, 202) and x[1] == 200 for x in rounds),
                  "writes that change nothing still answer (%s)" % rounds)
            check(all(x[2] == 503 and x[4] == 503 for x in rounds),
                  "healthz stays 503: a write that changed nothing does not clear "
                  "the flag (%s)" % rounds)
            check(all(x[3] == 507 for x in rounds),
                  "the next new write is 507 again (%s)" % rounds)
            check(not any(x[2] == 200 and x[3] == 507 for x in rounds),
                  "never healthz 200 followed by a 507 (%s)" % rounds)
            os.remove(filler)
            st, h, j = d.json("POST", "/api/v1/simulations", sim_body(77))
            check(st == 200, "space back: a new write succeeds (%s)" % st)
            st, h, j = d.json("GET", "/healthz")
            check(st == 200, "space back: healthz 200 (%s)" % st)
        finally:
            d.stop()
    finally:
        fs.close()


def main():
    with tempfile.TemporaryDirectory(prefix="crashpulse-faults-") as tmp:
        for t in (test_flag,):
            try:
                t(tmp)
            except Exception as e:
                check(False, "%s raised %r" % (t.__name__, e))
    print("%d passed, %d failed" % (daemon.passed, daemon.failed))
    return 1 if daemon.failed else 0


if __name__ == "__main__":
    sys.exit(main())
