#!/usr/bin/env python3
"""Integration tests of crashpulsed: the real daemon on a free loopback
port with a temporary database (tests/api/daemon.py), spoken to over real
HTTP.  Every request goes to 127.0.0.1 only; every
loop is bounded in count and time.  Ends with "N passed, N failed"."""

import http.client
import json
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time

import daemon
from daemon import ROOT, BUILD, DAEMON, HERE, Daemon, check, db_count, is_problem, wait_job

# the newest schema (db/migrate.c): 2 the rowid simulations, 3 sweep rows,
# 4 measured tests, 5 the simulations' source
SCHEMA_VERSION = 6


def test_simulations(d):
    st, h, j = d.json("GET", "/healthz")
    check(st == 200 and j["status"] == "ok", "healthz 200")
    st, h, data = d.req("HEAD", "/healthz")
    check(st == 200 and data == b"", "HEAD /healthz has no body")

    st, h, j = d.json("GET", "/api/v1/models")
    ids = [m.get("id") for m in j["models"]] if st == 200 else []
    check(st == 200 and "bl" in ids and "eidv" in ids, "models lists bl and eidv")
    check(h.get("etag"), "models has an ETag")
    st2, _, _ = d.req("GET", "/api/v1/models", headers={"If-None-Match": h.get("etag", "")})
    check(st2 == 304, "models 304 on If-None-Match")

    body = {"model": "bl", "speed_kmh": 50}
    before = db_count(d.db)
    st, h, j = d.json("POST", "/api/v1/simulations", json.dumps(body))
    check(st == 200, "POST bl 50 -> 200 (got %s)" % st)
    check(j and j.get("cached") is False, "first POST is not cached")
    m = (j or {}).get("metrics", {})
    check(isinstance(m.get("hic15"), (int, float)) and m["hic15"] > 0
          and isinstance(m.get("max_deformation_m"), (int, float)), "POST has metrics")
    sid = (j or {}).get("id", "")
    check(re.fullmatch(r"[0-9a-f]{64}", sid) is not None, "id is 64 hex digits")
    check(h.get("location") == "/api/v1/simulations/" + sid, "Location names the result")
    check(h.get("etag") == '"%s"' % sid, "ETag is the id")
    check(db_count(d.db) == before + 1, "one row stored")
    check("POST /api/v1/simulations 200" in d.text() or '"path":"/api/v1/simulations"' in d.text(),
          "access log line for the POST")

    st, h, j2 = d.json("POST", "/api/v1/simulations", json.dumps(body))
    check(st == 200 and j2.get("cached") is True and j2.get("id") == sid,
          "same POST -> cached")
    check(h.get("x-cache") == "hit", "X-Cache hit on the cached POST")
    j2.pop("cached"), j.pop("cached")
    check(j2 == j, "cached result equals the computed one")
    # Same scenario spelt differently: defaults filled in and keys reordered.
    st, _, j3 = d.json("POST", "/api/v1/simulations",
                       '{"speed_kmh": 50.0, "model": "bl", "end_time_s": 0.2}')
    check(st == 200 and j3.get("cached") is True and j3.get("id") == sid,
          "canonically equal scenario -> cached")
    check(db_count(d.db) == before + 1, "still one row")

    st, h, data = d.req("GET", "/api/v1/simulations/" + sid)
    check(st == 200 and json.loads(data) == j, "GET by id returns the stored result")
    check(h.get("content-type") == "application/json", "GET by id is application/json")
    st, h2, data = d.req("GET", "/api/v1/simulations/" + sid, headers={"If-None-Match": h["etag"]})
    check(st == 304 and data == b"", "GET by id 304 on If-None-Match")
    st, _, _ = d.req("GET", "/api/v1/simulations/" + sid, headers={"If-None-Match": '"x", ' + h["etag"]})
    check(st == 304, "304 when the ETag is one of a list")
    st, _, _ = d.req("GET", "/api/v1/simulations/" + sid, headers={"If-None-Match": '"other"'})
    check(st == 200, "200 on a different ETag")

    st, h, data = d.req("GET", "/api/v1/simulations/%s/pulse.csv" % sid)
    check(st == 200 and h.get("content-type", "").startswith("text/csv"), "pulse.csv 200 text/csv")
    lines = data.decode().strip().split("\n")
    head = lines[0].split(",")
    check(head[0] == "t_s" and "vehicle_decel_g" in head and "occupant_decel_g" in head,
          "pulse.csv header names columns with units")
    check(len(lines) > 1000 and all(len(l.split(",")) == len(head) for l in lines[1:]),
          "pulse.csv rows have every column (%d rows)" % (len(lines) - 1))
    t = [float(l.split(",")[0]) for l in lines[1:]]
    check(all(b > a for a, b in zip(t, t[1:])), "pulse.csv time increases")
    st, h2, data2 = d.req("GET", "/api/v1/simulations/%s/pulse.csv" % sid)
    check(st == 200 and data2 == data, "pulse.csv is the same the second time")
    st, _, _ = d.req("GET", "/api/v1/simulations/%s/pulse.csv" % sid,
                     headers={"If-None-Match": h.get("etag", "")})
    check(st == 304, "pulse.csv 304 on If-None-Match")
    return sid


def test_report(d):
    """GET /api/v1/simulations/{id}/report.html: one self-contained page."""
    st, _, j = d.json("POST", "/api/v1/simulations",
                      json.dumps({"model": "eidv", "speed_kmh": 56, "vehicle_mass_kg": 1200}))
    check(st == 200, "POST eidv for the report")
    sid = j["id"]
    st, h, data = d.req("GET", "/api/v1/simulations/%s/report.html" % sid)
    page = data.decode("utf-8", "replace")
    check(st == 200 and h.get("content-type", "").startswith("text/html"), "report.html 200 text/html")
    csp = h.get("content-security-policy", "")
    check("style-src 'unsafe-inline'" in csp and "script-src" not in csp
          and "default-src 'none'" in csp, "report.html has its own CSP (inline style, no script): " + csp)
    check(page.count("<svg") >= 3 and "<polyline" in page, "report.html draws its plots as inline SVG")
    check("<script" not in page and "<link" not in page and " src=" not in page,
          "report.html loads nothing (no script, stylesheet or src)")
    check(sid in page and j["model_version"] in page and j["version"] in page,
          "report.html names the id and both versions")
    # metrics as the page prints them: by unit, the exact value in
    # data-value (tests/lib/report_cells.py), label from the metric table
    # (GET /api/v1/models "metrics")
    sys.path.insert(0, os.path.join(ROOT, "tests", "lib"))
    from report_cells import metric_cell
    st, _, models = d.json("GET", "/api/v1/models")
    for m in models["metrics"]:
        v = j["metrics"][m["name"]]
        why = metric_cell(page, m["name"], v)
        check(why is None and m["label"] in page,
              "report.html shows %s = %r: %s" % (m["name"], v, why or "ok"))
    check(">1200 kg" in page or "1200 kg" in page, "mass printed in shortest form (1200 kg)")
    st, _, _ = d.req("GET", "/api/v1/simulations/%s/report.html" % sid,
                     headers={"If-None-Match": h.get("etag", "")})
    check(st == 304, "report.html 304 on If-None-Match")
    st, h, j = d.json("GET", "/api/v1/simulations/%s/report.html" % ("0" * 64))
    check(is_problem(st, h, j, 404, "id"), "report.html of unknown id -> 404")
    # a run stopped too early says so in its report
    st, _, j = d.json("POST", "/api/v1/simulations",
                      json.dumps({"model": "bl", "speed_kmh": 56, "end_time_s": 0.02}))
    codes = [w["code"] for w in j.get("warnings", [])] if j else []
    st, h, data = d.req("GET", "/api/v1/simulations/%s/report.html" % j["id"])
    page = data.decode("utf-8", "replace")
    check(st == 200 and codes and all(c in page for c in codes) and "invalid" in page,
          "report.html lists the warnings %s" % codes)


def test_pagination(d):
    base = db_count(d.db)
    made = []
    for k in range(7):
        st, _, j = d.json("POST", "/api/v1/simulations",
                          json.dumps({"model": "bl", "speed_kmh": 30 + k}))
        check(st == 200, "POST bl %d" % (30 + k))
        made.append(j["id"])
    total = base + 7
    st, _, j = d.json("GET", "/api/v1/simulations?limit=3&offset=0")
    check(st == 200 and j["total"] == total and len(j["items"]) == 3, "page 1 of 3")
    check([i["id"] for i in j["items"]] == made[::-1][:3], "newest first")
    seen = []
    for off in range(0, total + 3, 3):
        st, _, j = d.json("GET", "/api/v1/simulations?limit=3&offset=%d" % off)
        seen += [i["id"] for i in j["items"]]
    check(len(seen) == total and len(set(seen)) == total, "pages cover every row once")
    st, _, j = d.json("GET", "/api/v1/simulations?model=bl&speed_kmh=33")
    check(st == 200 and j["total"] == 1 and j["items"][0]["id"] == made[3], "filter model+speed")
    check("hic15" in j["items"][0]["metrics"], "list items carry metrics")
    st, _, j = d.json("GET", "/api/v1/simulations?model=eidv")
    check(st == 200 and j["total"] == 0 and j["items"] == [], "filter with no match")
    for q, field in (("limit=0", "limit"), ("limit=abc", "limit"), ("offset=-1", "offset"),
                     ("model=nope", "model"), ("speed_kmh=fast", "speed_kmh"),
                     ("colour=red", "colour"), ("limit=100000", "limit")):
        st, h, j = d.json("GET", "/api/v1/simulations?" + q)
        check(is_problem(st, h, j, 400, field), "bad query %s -> 400 naming %s" % (q, field))


def test_errors(d):
    st, h, j = d.json("GET", "/api/v1/nope")
    check(is_problem(st, h, j, 404), "unknown API path -> 404 problem")
    st, h, j = d.json("GET", "/api/v1/simulations/" + "0" * 64)
    check(is_problem(st, h, j, 404, "id"), "unknown id -> 404")
    st, h, j = d.json("GET", "/api/v1/simulations/xyz")
    check(is_problem(st, h, j, 404, "id"), "malformed id -> 404")
    st, h, j = d.json("GET", "/api/v1/simulations/%s/pulse.csv" % ("0" * 64))
    check(is_problem(st, h, j, 404, "id"), "pulse.csv of unknown id -> 404")
    st, h, j = d.json("DELETE", "/api/v1/simulations")
    check(is_problem(st, h, j, 405) and "POST" in h.get("allow", "") and "GET" in h.get("allow", ""),
          "DELETE /simulations -> 405 with Allow")
    st, h, j = d.json("PUT", "/api/v1/simulations/" + "0" * 64, "{}")
    check(is_problem(st, h, j, 405), "PUT by id -> 405")
    st, h, j = d.json("POST", "/healthz", "{}")
    check(is_problem(st, h, j, 405), "POST /healthz -> 405")
    before = db_count(d.db)
    st, h, j = d.json("POST", "/api/v1/simulations", '{"model":"bl","speed_kmh":50}',
                      {"Content-Type": "text/plain"})
    check(is_problem(st, h, j, 415, "Content-Type"), "text/plain -> 415")
    st, h, j = d.json("POST", "/api/v1/simulations", "model=bl",
                      {"Content-Type": "application/x-www-form-urlencoded"})
    check(is_problem(st, h, j, 415), "form -> 415")
    st, h, j = d.json("POST", "/api/v1/simulations", '{"model":"bl","speed_kmh":51}',
                      {"Content-Type": "application/json; charset=utf-8"})
    check(st == 200, "application/json with charset is accepted")
    big = '{"model":"bl","speed_kmh":50,"x":"' + "a" * (2 << 20) + '"}'
    try:
        st, h, j = d.json("POST", "/api/v1/simulations", big)
        check(is_problem(st, h, j, 413, "body"), "2 MiB body -> 413")
    except (ConnectionError, OSError):
        check(False, "2 MiB body -> 413 (connection dropped before an answer)")
    # The same without Content-Length (chunked): gathered, then refused.
    c = http.client.HTTPConnection("127.0.0.1", d.port, timeout=30)
    c.putrequest("POST", "/api/v1/simulations")
    c.putheader("Content-Type", "application/json")
    c.putheader("Transfer-Encoding", "chunked")
    c.endheaders()
    chunk = b"a" * 65536
    try:
        for _ in range(24):
            c.send(b"%x\r\n%s\r\n" % (len(chunk), chunk))
        c.send(b"0\r\n\r\n")
        r = c.getresponse()
        check(r.status == 413, "chunked 1.5 MiB body -> 413")
    except OSError:
        check(False, "chunked 1.5 MiB body -> 413 (connection dropped)")
    c.close()
    check(db_count(d.db) == before + 1 and d.alive(), "no row from refused bodies")


BAD_BODIES = [
    ("", "body"),
    ("{", ""),
    ("not json", ""),
    ('{"model":"bl","speed_kmh":50,}', ""),
    ('{"model":"bl","speed_kmh":50} x', ""),
    ("[]", ""),
    ("123", ""),
    ("null", ""),
    ('"bl"', ""),
    ('{"model":"bl"}', "speed_kmh"),
    ('{"speed_kmh":50}', "model"),
    ('{"model":5,"speed_kmh":50}', "model"),
    ('{"model":"nope","speed_kmh":50}', "model"),
    ('{"model":null,"speed_kmh":50}', "model"),
    ('{"model":"bl","speed_kmh":"50"}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":true}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":null}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":[50]}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":-1}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":1000}', "speed_kmh"),
    ('{"model":"bl","speed_kmh":NaN}', ""),
    ('{"model":"bl","speed_kmh":Infinity}', ""),
    ('{"model":"bl","speed_kmh":1e999}', ""),
    ('{"model":"bl","speed_kmh":50,"foo":1}', "foo"),
    ('{"model":"bl","model":"bl","speed_kmh":50}', ""),
    ('{"model":"bl","speed_kmh":50,"design":{"mu1":1}}', "design"),
    ('{"model":"eidv","speed_kmh":50,"design":{"mu1":"x"}}', "design.mu1"),
    ('{"model":"eidv","speed_kmh":50,"design":{"mu1":1e6}}', "design.mu1"),
    ('{"model":"eidv","speed_kmh":50,"design":[1]}', "design"),
    ('{"model":"bl","speed_kmh":50,"params":{"m_v":-5}}', "params.m_v"),
    ('{"model":"bl","speed_kmh":50,"params":{"nope":1}}', "params.nope"),
    ('{"model":"bl","speed_kmh":50,"params":7}', "params"),
    ('{"model":"bl","speed_kmh":50,"end_time_s":0}', "end_time_s"),
    ('{"model":"bl","speed_kmh":50,"end_time_s":1000}', "end_time_s"),
    ('{"model":"bl","speed_kmh":50,"sample_rate_hz":1}', "sample_rate_hz"),
    ('{"model":"bl","speed_kmh":50,"sample_rate_hz":1e12}', "sample_rate_hz"),
    ('{"model":"bl","speed_kmh":50,"pulse":"yes"}', "pulse"),
    ('{"model":"bl","speed_kmh":50,"vehicle_mass_kg":0}', "vehicle_mass_kg"),
    ('{"model":"bl","speed_kmh":50,"vehicle_mass_kg":"heavy"}', "vehicle_mass_kg"),
    ('{"model":"bl","speed_kmh":50,"target":"x"}', "target"),
    ('{"model":"bl","speed_kmh":50,"params":' + "[" * 20000 + "]" * 20000 + "}", ""),
    ('{"a":' * 200 + "1" + "}" * 200, ""),
    ('{"model":"bl","speed_kmh":50,"x":"' + "a" * 900000 + '"}', "x"),
    ('{"model":"bl","speed_kmh":50,"params":{' +
     ",".join('"p%d":%d' % (i, i) for i in range(20000)) + "}}", "params"),
    (b'{"model":"\xff\xfe","speed_kmh":50}', ""),
    (b'{"model":"bl\x00","speed_kmh":50}', ""),
    ('{"model":"bl","speed_kmh":50,"\\ud800":1}', ""),
]


def test_bad_bodies(d):
    before = db_count(d.db)
    for i, (body, field) in enumerate(BAD_BODIES):
        shown = (body[:50] if isinstance(body, str) else repr(body[:50]))
        st, h, j = d.json("POST", "/api/v1/simulations", body)
        check(is_problem(st, h, j, 400), "bad body %d %r -> 400 problem+json (got %s %s)"
              % (i, shown, st, j))
        got = (j or {}).get("field")
        check(isinstance(got, str) and got != "" and got.startswith(field),
              "bad body %d %r names the field %r (got %r)" % (i, shown, field or "any", got))
        check(db_count(d.db) == before, "bad body %d leaves the database unchanged" % i)
        check(d.alive(), "daemon alive after bad body %d" % i)
    check(len(BAD_BODIES) >= 30, "at least 30 bad bodies (%d)" % len(BAD_BODIES))


def test_fuzz(d):
    """Seeded random mutations of valid bodies: every answer is 200 or a
    400 problem naming a field, and the daemon never goes down."""
    import random
    rng = random.Random(1234)
    seeds = [b'{"model":"bl","speed_kmh":50}',
             b'{"model":"eidv","speed_kmh":48,"design":{"lambda1":0.3,"mu2":3}}',
             b'{"model":"id","speed_kmh":40,"params":{"k_L":100000},"end_time_s":0.15}']
    alphabet = b'{}[]",:0123456789.eE+-tfnul \\\x00\xff'
    bad = []
    for i in range(300):
        b = bytearray(rng.choice(seeds))
        for _ in range(rng.randint(1, 4)):
            op, k = rng.randint(0, 2), rng.randrange(len(b) + 1)
            if op == 0 and b:
                del b[min(k, len(b) - 1)]
            elif op == 1:
                b.insert(k, rng.choice(alphabet))
            elif b:
                b[min(k, len(b) - 1)] = rng.choice(alphabet)
        st, h, j = d.json("POST", "/api/v1/simulations", bytes(b))
        if not (st == 200 or (is_problem(st, h, j, 400) and j.get("field"))):
            bad.append((bytes(b), st))
        if i % 50 == 49 and not d.alive():
            bad.append(("daemon down", i))
            break
    check(not bad, "300 fuzzed bodies -> 200 or 400 naming a field %r" % bad[:3])
    check(d.alive(), "daemon alive after the fuzzed bodies")


def test_concurrent(d):
    body = json.dumps({"model": "eidv", "speed_kmh": 47.25})
    n = 16
    barrier = threading.Barrier(n)
    results = [None] * n

    def one(k):
        barrier.wait(10)
        try:
            st, _, j = d.json("POST", "/api/v1/simulations", body)
            results[k] = (st, j.get("id"), j.get("cached"))
        except OSError as e:
            results[k] = (0, str(e), None)

    th = [threading.Thread(target=one, args=(k,)) for k in range(n)]
    for t in th:
        t.start()
    for t in th:
        t.join(60)
    ok = all(r and r[0] == 200 for r in results)
    ids = {r[1] for r in results if r}
    check(ok and len(ids) == 1, "16 concurrent identical POSTs all 200 with one id")
    rows = db_count(d.db, "SELECT count(*) FROM simulations WHERE id = ?", (ids.pop(),))
    check(rows == 1, "concurrent identical POSTs -> one row (%d)" % rows)


def test_jobs(d):
    st, h, j = d.json("POST", "/api/v1/sweeps", '{"steps": 30, "step_ms": 5}')
    check(st == 202 and h.get("location", "").startswith("/api/v1/jobs/"), "sweep -> 202 Location")
    loc = h.get("location", "/api/v1/jobs/x")
    j = wait_job(d, loc)
    check(j and j["status"] == "done" and j["result"]["sum"] == sum(range(30)),
          "job runs to done with its result")
    check(j and j["progress"]["done"] == 30 and j["progress"]["planned"] == 30, "job progress")
    st, h, j2 = d.json("POST", "/api/v1/sweeps", '{"step_ms": 5, "steps": 30}')
    check(st == 200 and j2["status"] == "done" and j2["result"] == j["result"]
          and h.get("location") == loc, "same problem again -> 200 with the stored result")
    st, h, data = d.req("GET", loc + "/result.jsonl")
    rows = [json.loads(l) for l in data.decode().splitlines()] if st == 200 else []
    check(st == 200 and len(rows) == 30 and rows[3]["metrics"]["square"] == 9, "result.jsonl")
    st, h, data = d.req("GET", loc + "/result.csv")
    lines = data.decode().splitlines() if st == 200 else []
    check(st == 200 and lines and lines[0] == "i,metrics.square" and lines[4] == "3,9"
          and len(lines) == 31, "result.csv")
    st, h, j = d.json("POST", "/api/v1/optimizations", '{"steps": 0}')
    check(is_problem(st, h, j, 400, "steps"), "bad job problem -> 400 naming the field")
    st, h, j = d.json("POST", "/api/v1/optimizations", '{"steps": 1, "bogus": 1}')
    check(is_problem(st, h, j, 400, "bogus"), "unknown job field -> 400")
    st, h, j = d.json("POST", "/api/v1/calibrations", '[1]')
    check(is_problem(st, h, j, 400), "job body not an object -> 400")
    st, h, j = d.json("POST", "/api/v1/sensitivities", '{"steps": 2}', {"Content-Type": "text/csv"})
    check(is_problem(st, h, j, 415), "job body text/csv -> 415")

    st, h, j = d.json("POST", "/api/v1/optimizations", '{"steps": 2000, "step_ms": 10}')
    loc = h.get("location", "/x")
    wait_job(d, loc, ("running",), 10)
    st, h, j = d.json("DELETE", loc)
    check(st in (200, 202) and j["cancel_requested"], "DELETE a running job")
    j = wait_job(d, loc, ("cancelled", "done", "failed"), 10)
    check(j and j["status"] == "cancelled", "the job ends cancelled")
    check(j and (j.get("error") or {}).get("title") == "job cancelled",
          "a cancelled job's error is titled 'job cancelled', not 'job failed' (%r)"
          % ((j or {}).get("error"),))
    st, h, j = d.json("GET", loc + "/result.csv")
    check(is_problem(st, h, j, 409), "result.csv of a cancelled job -> 409")
    st, h, j = d.json("POST", "/api/v1/calibrations", '{"steps": 4, "step_ms": 1, "fail": true}')
    j = wait_job(d, h.get("location", "/x"))
    check(j and j["status"] == "failed" and j["error"]["field"] == "fail", "failing job -> failed")
    st, h, j = d.json("GET", "/api/v1/jobs?limit=2")
    check(st == 200 and len(j["items"]) == 2 and j["total"] == 3, "GET /jobs paginated")
    st, h, j = d.json("GET", "/api/v1/jobs?status=cancelled")
    check(st == 200 and j["total"] == 1, "GET /jobs?status=cancelled")
    st, h, j = d.json("GET", "/api/v1/jobs?status=nope")
    check(is_problem(st, h, j, 400, "status"), "GET /jobs bad status -> 400")
    st, h, j = d.json("GET", "/api/v1/jobs/" + "f" * 64)
    check(is_problem(st, h, j, 404), "unknown job -> 404")
    st, h, j = d.json("DELETE", "/api/v1/jobs/" + "f" * 64)
    check(is_problem(st, h, j, 404), "DELETE unknown job -> 404")


def test_static(d):
    st, h, data = d.req("GET", "/")
    check(st == 200 and h.get("content-type", "").startswith("text/html"), "GET / -> html")
    etag = h.get("etag")
    check(etag and "cache-control" in h, "static file has ETag and Cache-Control")
    st, _, _ = d.req("GET", "/", headers={"If-None-Match": etag or "-"})
    check(st == 304, "static 304 on If-None-Match")
    for f in sorted(os.listdir(os.path.join(ROOT, "web"))):
        if f.endswith(".js") or f.endswith(".css"):
            st, h, _ = d.req("GET", "/" + f)
            want = "text/javascript" if f.endswith(".js") else "text/css"
            check(st == 200 and h.get("content-type", "").startswith(want),
                  "/%s served as %s" % (f, want))
    for p in ("/../Makefile", "/..%2fMakefile", "/%2e%2e/Makefile", "/%2e%2e%2fMakefile",
              "/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
              "/..%5cMakefile", "/.%2e/Makefile", "//etc/passwd", "/.git/config",
              "/index.html%00.png", "/nope.html"):
        st, h, data = d.req("GET", p)
        check(st == 404 and b"root:" not in data and b"CFLAGS" not in data,
              "traversal %s -> 404 (got %s)" % (p, st))
    st, h, j = d.json("POST", "/", "{}")
    check(is_problem(st, h, j, 405), "POST / -> 405")


def test_ops(d):
    st, h, data = d.req("GET", "/metrics")
    text = data.decode()
    check(st == 200 and h.get("content-type", "").startswith("text/plain"), "metrics text/plain")
    for name in ("crashpulse_http_requests_total{", "crashpulse_http_request_duration_seconds_bucket{",
                 "crashpulse_simulations_computed_total ", "crashpulse_cache_hits_total ",
                 "crashpulse_simulation_queue_depth ", 'crashpulse_jobs{status="done"}'):
        check(name in text, "metrics has %s" % name.strip("{ "))
    m = re.search(r"^crashpulse_cache_hits_total (\d+)$", text, re.M)
    check(m and int(m.group(1)) > 0, "cache hits counted")
    m = re.search(r'crashpulse_http_requests_total\{route="/api/v1/simulations",method="POST",status="400"\} (\d+)', text)
    check(m and int(m.group(1)) >= 30, "400s counted by route")
    bad = [l for l in text.splitlines() if l and not l.startswith("#")
           and not re.fullmatch(r'[a-z_]+(\{.*\})? [0-9.e+-]+', l)]
    check(not bad, "every metrics line is a Prometheus sample %s" % bad[:2])
    st, h, data = d.req("GET", "/openapi.json")
    doc = json.loads(data) if st == 200 else {}
    check(st == 200 and doc.get("openapi", "").startswith("3.1"), "openapi.json is OpenAPI 3.1")
    paths = doc.get("paths", {})
    for p in ("/api/v1/models", "/api/v1/simulations", "/api/v1/simulations/{id}",
              "/api/v1/simulations/{id}/pulse.csv", "/api/v1/optimizations", "/api/v1/sweeps",
              "/api/v1/jobs", "/api/v1/jobs/{id}", "/healthz", "/metrics"):
        check(p in paths, "openapi documents %s" % p)
    with open(os.path.join(ROOT, "server", "routes.c")) as f:
        routes = re.findall(r'\{"([A-Z]+)",\s*"([^"]+)"', f.read())
    check(len(routes) >= 15, "routes.c parsed (%d routes)" % len(routes))
    for method, pat in routes:
        check(method.lower() in paths.get(pat, {}), "openapi documents %s %s" % (method, pat))
    with open(os.path.join(tempfile.gettempdir(), "crashpulse-openapi-%d.json" % os.getpid()), "w") as f:
        f.write(data.decode())
        path = f.name
    node_dir = os.path.join(HERE, "node_modules")
    if os.path.isdir(node_dir):
        r = subprocess.run(["node", os.path.join(HERE, "validate_openapi.mjs"), path],
                           capture_output=True, text=True, timeout=120)
        check(r.returncode == 0, "openapi.json passes the OpenAPI validator: %s %s"
              % (r.stdout.strip()[-400:], r.stderr.strip()[-400:]))
    else:
        check(False, "tests/api/node_modules missing: run npm ci in tests/api")
    os.unlink(path)


def test_too_busy(tmp):
    """One worker, one queue slot, one network thread: while a slow
    simulation runs the network thread still answers, and a burst beyond
    the queue gets 429 + Retry-After."""
    d = Daemon(os.path.join(tmp, "busy.db"), "--workers", "1", "--queue", "1",
               "--threads", "1", "--quiet")
    res = []
    lock = threading.Lock()

    def one(body):
        try:
            st, h, j = d.json("POST", "/api/v1/simulations", json.dumps(body))
        except OSError:
            st, h, j = 0, {}, None
        with lock:
            res.append((st, h, j))

    # ~2 s of work: 100 000 samples, returned with the pulse arrays.
    slow = threading.Thread(target=one, args=({"model": "eidv", "speed_kmh": 44.4,
                                               "end_time_s": 2.0, "sample_rate_hz": 50000,
                                               "pulse": True},))
    slow.start()
    time.sleep(0.3)
    t0 = time.time()
    st, _, _ = d.req("GET", "/healthz", timeout=10)
    lat = time.time() - t0
    open_ = slow.is_alive()
    th = [threading.Thread(target=one, args=({"model": "bl", "speed_kmh": 40 + k * 0.5},))
          for k in range(6)]
    for t in th:
        t.start()
    for t in th + [slow]:
        t.join(120)
    check(st == 200 and lat < 0.5,
          "/healthz answered in %.3f s during a slow simulation on the one network "
          "thread (still open: %s)" % (lat, open_))
    busy = [r for r in res if r[0] == 429]
    check(busy and all(is_problem(*r, 429) and r[1].get("retry-after") for r in busy),
          "full queue -> 429 with Retry-After (%s)" % sorted(r[0] for r in res))
    check(any(r[0] == 200 for r in res), "some of the burst still computed")
    check(d.stop() == 0, "busy daemon exits 0 on SIGTERM")


def test_kill9(tmp):
    db = os.path.join(tmp, "kill.db")
    d = Daemon(db, "--quiet")
    acked = []
    lock = threading.Lock()
    stop = threading.Event()
    # A long job that checkpoints as it goes, to be resumed after the crash.
    st, h, _ = d.json("POST", "/api/v1/sweeps", '{"steps": 60, "step_ms": 50}')
    job = h.get("location", "/x")

    def writer(k):
        i = 0
        while not stop.is_set() and i < 2000:
            body = json.dumps({"model": "bl", "speed_kmh": 20 + k + i * 0.001})
            i += 1
            try:
                st, _, j = d.json("POST", "/api/v1/simulations", body)
            except (OSError, http.client.HTTPException):
                return
            if st == 200:
                with lock:
                    acked.append(j["id"])

    th = [threading.Thread(target=writer, args=(k,)) for k in range(4)]
    for t in th:
        t.start()
    time.sleep(2.0)
    d.proc.kill()            # SIGKILL in the middle of the writes
    d.proc.wait()
    stop.set()
    for t in th:
        t.join(30)
    check(len(acked) > 20, "writes were acknowledged before the kill (%d)" % len(acked))
    con = sqlite3.connect(db, timeout=10)
    ic = con.execute("PRAGMA integrity_check").fetchone()[0]
    have = {r[0] for r in con.execute("SELECT id FROM simulations")}
    half = con.execute("SELECT count(*) FROM simulations WHERE result IS NULL OR metrics IS NULL"
                       " OR length(result) < 100").fetchone()[0]
    con.close()
    check(ic == "ok", "integrity_check ok after kill -9 (%s)" % ic)
    missing = [a for a in acked if a not in have]
    check(not missing, "every acknowledged result present after kill -9 (%d missing)" % len(missing))
    check(half == 0, "no half-written rows")
    d2 = Daemon(db, "--quiet")
    sample = acked[:: max(1, len(acked) // 25)]
    ok = all(d2.req("GET", "/api/v1/simulations/" + a)[0] == 200 for a in sample)
    check(ok, "acknowledged results served after restart")
    st, _, j = d2.json("POST", "/api/v1/simulations", json.dumps({"model": "bl", "speed_kmh": 20}))
    check(st == 200 and (j["cached"] is True or "20" in str(j["scenario"]["speed_kmh"])),
          "cache works after restart")
    j = wait_job(d2, job, timeout=30)
    check(j and j["status"] == "done" and j["result"]["sum"] == sum(range(60)),
          "interrupted job finishes after restart")
    check(j and j["result"]["resumed_from"] > 0, "job resumed from its checkpoint (step %s)"
          % (j or {}).get("result", {}).get("resumed_from"))
    # SIGTERM while a slow request is in flight: it is answered, then a clean exit.
    out = {}

    def slow():
        try:
            out["st"] = d2.req("POST", "/api/v1/simulations", json.dumps(
                {"model": "eidv", "speed_kmh": 44.4, "end_time_s": 2.0,
                 "sample_rate_hz": 50000}))[0]
        except OSError as e:
            out["st"] = str(e)

    t = threading.Thread(target=slow)
    t.start()
    time.sleep(0.05)
    rc = d2.stop(signal.SIGTERM)
    t.join(30)
    check(rc == 0, "SIGTERM exits 0 (%s)" % rc)
    check(out.get("st") == 200, "request in flight at SIGTERM answered (%s)" % out.get("st"))
    check("stopped cleanly" in d2.text(), "SIGTERM logs a clean stop")
    con = sqlite3.connect(db)
    check(con.execute("PRAGMA integrity_check").fetchone()[0] == "ok", "integrity ok after SIGTERM")
    con.close()
    d3 = Daemon(db, "--quiet")
    check(d3.alive(), "restarts after SIGTERM")
    # A running job is paused by SIGINT at its checkpoint and resumed.
    st, h, _ = d3.json("POST", "/api/v1/sweeps", '{"steps": 40, "step_ms": 50}')
    job2 = h.get("location", "/x")
    time.sleep(1.5)
    d3.stop(signal.SIGINT)
    check(d3.proc.returncode == 0, "SIGINT exits 0 with a job running")
    check("paused for shutdown" in d3.text(), "the running job was paused")
    d4 = Daemon(db, "--quiet")
    j = wait_job(d4, job2, timeout=30)
    check(j and j["status"] == "done" and j["result"]["sum"] == sum(range(40))
          and j["result"]["resumed_from"] > 0,
          "paused job resumed from its checkpoint after restart (%s)"
          % (j or {}).get("result"))
    d4.stop()


def test_real_jobs(tmp):
    """The registered job kinds behind the job routes (no --test-jobs)."""
    d = Daemon(os.path.join(tmp, "real.db"), "--quiet", test_jobs=False)
    try:
        spec = {"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [40, 50]}}
        st, h, j = d.json("POST", "/api/v1/sweeps", json.dumps(spec))
        check(st == 202 and j["kind"] == "sweep", "real sweep -> 202 (%s)" % st)
        j = wait_job(d, h.get("location", "/x"), timeout=60)
        check(j and j["status"] == "done", "real sweep done (%s)" % (j or {}).get("status"))
        st, _, data = d.req("GET", h.get("location", "/x") + "/result.jsonl")
        rows = [json.loads(l) for l in data.decode().splitlines()] if st == 200 else []
        check(len(rows) == 2 and all("hic15" in r.get("metrics", {}) for r in rows),
              "real sweep result.jsonl has a row per grid point with metrics")
        st, h, j = d.json("POST", "/api/v1/sweeps", json.dumps({"model": "bl", "speed_kmh": 50}))
        check(is_problem(st, h, j, 400, "grid"), "sweep without a grid -> 400 naming grid")
        st, h, j = d.json("POST", "/api/v1/optimizations", json.dumps({"model": "bl", "speed_kmh": 50}))
        check(st in (400, 501) and is_problem(st, h, j, st), "optimisation without objectives -> problem")
    finally:
        d.stop()


def test_migrate(tmp):
    """A database of schema version 1 is migrated on start, rows kept."""
    db = os.path.join(tmp, "v1.db")
    con = sqlite3.connect(db)
    con.executescript("""
        CREATE TABLE simulations (id TEXT PRIMARY KEY, model TEXT NOT NULL,
          speed_kmh REAL NOT NULL, scenario TEXT NOT NULL, metrics TEXT NOT NULL,
          result TEXT NOT NULL, pulse_csv BLOB, model_version TEXT NOT NULL,
          created_at REAL NOT NULL) WITHOUT ROWID;
        CREATE INDEX simulations_created ON simulations(created_at DESC, id);
        CREATE INDEX simulations_model ON simulations(model, speed_kmh, created_at DESC);
        CREATE TABLE jobs (id TEXT PRIMARY KEY, kind TEXT NOT NULL, problem TEXT NOT NULL,
          status TEXT NOT NULL CHECK (status IN ('queued','running','done','failed','cancelled')),
          progress TEXT, checkpoint TEXT, result TEXT, error TEXT,
          cancel INTEGER NOT NULL DEFAULT 0, created_at REAL NOT NULL, started_at REAL,
          finished_at REAL, updated_at REAL NOT NULL);
        PRAGMA user_version = 1;""")
    for k, (i, t) in enumerate((("a" * 64, 1.0), ("b" * 64, 2.0))):
        con.execute("INSERT INTO simulations VALUES (?, 'bl', 50, '{}', '{\"hic15\": 1}', ?,"
                    " NULL, 'bl-1', ?)", (i, '{"id":"%s","metrics":{}}' % i, t))
    con.commit()
    con.close()
    d = Daemon(db, "--quiet")
    st, _, j = d.json("GET", "/api/v1/simulations")
    check(st == 200 and [x["id"] for x in j["items"]] == ["b" * 64, "a" * 64],
          "v1 rows listed newest first after the migration")
    st, _, data = d.req("GET", "/api/v1/simulations/" + "a" * 64)
    check(st == 200 and json.loads(data)["id"] == "a" * 64, "v1 row served after the migration")
    d.stop()
    con = sqlite3.connect(db)
    v = con.execute("PRAGMA user_version").fetchone()[0]
    check(v == SCHEMA_VERSION, "schema at version %d (%d)" % (SCHEMA_VERSION, v))
    con.close()


def test_log_json(tmp):
    d = Daemon(os.path.join(tmp, "log.db"), "--log-json")
    d.req("GET", "/healthz")
    d.req("GET", "/api/v1/nope")
    d.stop()
    lines = [l for l in d.text().splitlines() if l.startswith("{")]
    try:
        recs = [json.loads(l) for l in lines]
    except ValueError:
        recs = []
    check(len(recs) == 2 and recs[1]["status"] == 404 and recs[0]["path"] == "/healthz"
          and "duration_ms" in recs[0] and "cache" in recs[0], "--log-json lines")


def main():
    if not os.access(DAEMON, os.X_OK):
        print("no %s: run make build first" % DAEMON, file=sys.stderr)
        print("0 passed, 1 failed")
        return 1
    with tempfile.TemporaryDirectory(prefix="crashpulse-api-") as tmp:
        d = Daemon(os.path.join(tmp, "api.db"), "--workers", "2")
        try:
            for t in (test_simulations, test_pagination, test_report, test_errors, test_bad_bodies,
                      test_fuzz, test_concurrent, test_jobs, test_static, test_ops):
                try:
                    t(d)
                except Exception as e:  # a crash of the test is a failure, not an abort
                    check(False, "%s raised %r" % (t.__name__, e))
            check(d.alive(), "daemon alive at the end")
        finally:
            rc = d.stop()
        check(rc == 0, "daemon exits 0 on SIGTERM (%s)" % rc)
        for t in (test_too_busy, test_kill9, test_real_jobs, test_migrate, test_log_json):
            try:
                t(tmp)
            except Exception as e:
                check(False, "%s raised %r" % (t.__name__, e))
    return daemon.summary()


if __name__ == "__main__":
    sys.exit(main())
