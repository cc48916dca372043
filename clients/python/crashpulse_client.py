"""crashpulse_client - a client of crashpulsed's HTTP API for pipelines.

Standard library only (urllib, json).  Every function takes the daemon's
base URL through a Client (default http://127.0.0.1:8080) and returns the
daemon's own documents (dicts and lists as the API encodes them,
docs/daemon.md); tabular answers are lists of dicts, and a pandas DataFrame
with as_frame=True when pandas is installed.

    from crashpulse_client import Client
    cp = Client("http://127.0.0.1:8080")
    r = cp.simulate({"model": "eidv", "speed_kmh": 56})
    r["metrics"]["hic15"]
    rows = cp.sweep({"model": "bl", "speed_kmh": 50, "grid": {"speed_kmh": [30, 40, 50]}})
    best = cp.optimise({...})                 # the job's result, waited for
    test = cp.upload_test("T1.tar")           # a measured test, its analysis
    fit = cp.calibrate({...})

A 4xx or 5xx answer raises ApiError with the RFC 9457 problem document
(status, title, detail, field); a job that fails raises JobFailed, one that
is cancelled JobCancelled (both ApiError).
"""
import json
import os
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from typing import Any, Callable, Dict, List, Optional, Union

__version__ = "1.0.0"
__all__ = ["Client", "ApiError", "JobFailed", "JobCancelled", "rows_to_frame"]

Doc = Dict[str, Any]


class ApiError(Exception):
    """An answer of 4xx/5xx (or no answer, status 0): the problem document."""

    def __init__(self, status: int, problem: Optional[Doc] = None):
        self.status = status
        self.problem = problem or {}
        self.field = self.problem.get("field")
        self.detail = self.problem.get("detail") or self.problem.get("title") or "HTTP %d" % status
        super().__init__("%d %s%s" % (status, self.detail, " (field '%s')" % self.field if self.field else ""))


class JobFailed(ApiError):
    """A job that ended "failed": its stored problem document."""


class JobCancelled(ApiError):
    """A job that ended "cancelled"."""


def rows_to_frame(rows: List[Doc]):
    """A pandas DataFrame of rows (nested dicts flattened to dotted
    columns, as the daemon's result.csv names them), or None without pandas."""
    try:
        import pandas  # noqa: F401  (optional)
    except ImportError:
        return None
    import pandas as pd
    return pd.json_normalize(rows)


def _content_type(path: str) -> str:
    p = path.lower()
    if p.endswith(".csv"):
        return "text/csv"
    if p.endswith(".zip"):
        return "application/zip"
    if p.endswith((".tar.gz", ".tgz")):
        return "application/gzip"
    if p.endswith(".tar"):
        return "application/x-tar"
    raise ValueError("%s: a test is a .csv, .tar, .tar.gz or .zip" % path)


class Client:
    """The daemon at base_url (its token, if it asks for one)."""

    def __init__(self, base_url: str = "http://127.0.0.1:8080", token: Optional[str] = None,
                 timeout_s: float = 120.0):
        self.base = base_url.rstrip("/")
        self.token = token if token is not None else os.environ.get("CRASHPULSE_TOKEN")
        self.timeout_s = timeout_s

    # ---- HTTP ----
    def _request(self, method: str, path: str, body: Union[None, bytes, Doc, list] = None,
                 content_type: str = "application/json", accept: str = "application/json"):
        data = None
        headers = {"Accept": accept}
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            headers["Content-Type"] = content_type
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        req = urllib.request.Request(self.base + path, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout_s) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            raw = e.read()
            try:
                doc = json.loads(raw) if raw else None
            except ValueError:
                doc = None
            raise ApiError(e.code, doc if isinstance(doc, dict) else {"title": e.reason, "detail": raw[:300].decode("utf-8", "replace")})
        except urllib.error.URLError as e:
            raise ApiError(0, {"title": "network error", "detail": "cannot reach %s: %s" % (self.base, e.reason)})

    def _json(self, method: str, path: str, body=None) -> Any:
        status, raw = self._request(method, path, body)
        return json.loads(raw) if raw else None

    # ---- reads ----
    def health(self) -> bool:
        """True when the daemon (and its database) answers."""
        try:
            return self._request("GET", "/healthz")[0] == 200
        except ApiError:
            return False

    def models(self) -> Doc:
        """GET /api/v1/models: {"models", "metrics", "scenario_fields", "version"}."""
        return self._json("GET", "/api/v1/models")

    def job(self, job_id: str) -> Doc:
        """GET /api/v1/jobs/{id}: status, progress, problem, result."""
        return self._json("GET", "/api/v1/jobs/" + urllib.parse.quote(job_id))

    def cancel(self, job_id: str) -> Doc:
        return self._json("DELETE", "/api/v1/jobs/" + urllib.parse.quote(job_id))

    # ---- simulations ----
    def simulate(self, scenario: Doc, pulse: bool = False) -> Doc:
        """POST /api/v1/simulations: the result ({"id", "scenario", "metrics",
        "valid", "warnings", "pulse" with pulse=True, ...})."""
        sc = dict(scenario)
        if pulse:
            sc["pulse"] = True
        return self._json("POST", "/api/v1/simulations?source=api", sc)

    def pulse(self, result: Doc, as_frame: bool = False):
        """The time histories of a result as a list of {column: value} rows
        (one per sample), or a DataFrame with as_frame=True and pandas."""
        p = result.get("pulse")
        if p is None:
            p = self.simulate(result["scenario"], pulse=True)["pulse"]
        names = list(p)
        rows = [dict(zip(names, vals)) for vals in zip(*(p[n] for n in names))]
        return self._frame(rows, as_frame)

    # ---- jobs ----
    def submit(self, kind: str, problem: Doc) -> Doc:
        """POST /api/v1/{kind} (optimizations, sweeps, calibrations,
        sensitivities, ...): the job document (202), or the finished job of
        the same problem (200)."""
        return self._json("POST", "/api/v1/" + kind, problem)

    def wait(self, job_id: str, progress: Optional[Callable[[Doc], None]] = None,
             interval_s: float = 0.5, timeout_s: Optional[float] = None) -> Doc:
        """Poll the job until it ends; progress(job) is called after each poll
        while it runs (job["progress"]: done, planned, generation, elapsed_s,
        eta_s, stage, n_stages).  progress=True prints a line to stderr.
        Returns the job's result; raises JobFailed or JobCancelled."""
        if progress is True:
            progress = _print_progress
        t0 = time.monotonic()
        while True:
            j = self.job(job_id)
            st = j.get("status")
            if st == "done":
                if progress:
                    progress(j)
                return j.get("result")
            if st == "cancelled":
                raise JobCancelled(499, {"title": "cancelled", "detail": "job %s was cancelled" % job_id})
            if st == "failed":
                e = j.get("error") or {}
                raise JobFailed(e.get("status", 500), e)
            if progress:
                progress(j)
            if timeout_s is not None and time.monotonic() - t0 > timeout_s:
                raise TimeoutError("job %s still %s after %g s" % (job_id, st, timeout_s))
            time.sleep(interval_s)

    def run_job(self, kind: str, problem: Doc, progress=None, **kw) -> Doc:
        """Submit and wait: the job's result (the job id in result["job_id"]
        is not added; use submit() and wait() to keep it)."""
        j = self.submit(kind, problem)
        if j.get("status") == "done" and "result" in j:
            return j["result"]
        return self.wait(j["id"], progress, **kw)

    def optimise(self, problem: Doc, progress=None, **kw) -> Doc:
        """An optimisation (docs/optim.md), waited for: its result ({"best"}
        or {"front"}, per speed under "speeds", ...)."""
        return self.run_job("optimizations", problem, progress, **kw)

    optimize = optimise

    def calibrate(self, problem: Doc, progress=None, **kw) -> Doc:
        """A calibration (docs/kamal.md), waited for: its result ({"variables":
        fitted values, residuals, ...})."""
        return self.run_job("calibrations", problem, progress, **kw)

    def sensitivity(self, problem: Doc, progress=None, **kw) -> Doc:
        return self.run_job("sensitivities", problem, progress, **kw)

    def sweep(self, spec: Doc, progress=None, as_frame: bool = False, **kw):
        """A sweep job (a grid of scenarios), waited for: its rows, one dict a
        grid point in grid order ({"index", "id", "scenario", "metrics",
        "valid"} or {"index", "error", "field"}), or a DataFrame."""
        j = self.submit("sweeps", spec)
        if j.get("status") != "done":
            self.wait(j["id"], progress, **kw)
        status, raw = self._request("GET", "/api/v1/jobs/%s/result.jsonl" % j["id"], accept="application/x-ndjson")
        rows = [json.loads(line) for line in raw.decode().splitlines() if line.strip()]
        return self._frame(rows, as_frame)

    # ---- measured tests ----
    def upload_test(self, path_or_bytes: Union[str, bytes], content_type: Optional[str] = None,
                    name: Optional[str] = None, speed_kmh: Optional[float] = None,
                    vehicle: Optional[str] = None, head: Optional[str] = None) -> Doc:
        """POST /api/v1/tests: an ISO-MME folder as .tar / .tar.gz / .zip, or
        a CSV (which needs speed_kmh).  Returns the test's analysis (its "id"
        names it in calibration targets and "target": {"test": ID})."""
        if isinstance(path_or_bytes, bytes):
            body = path_or_bytes
            if not content_type:
                raise ValueError("content_type is needed with bytes")
        else:
            with open(path_or_bytes, "rb") as f:
                body = f.read()
            content_type = content_type or _content_type(path_or_bytes)
        q = {k: v for k, v in (("name", name), ("speed_kmh", speed_kmh), ("vehicle", vehicle), ("head", head)) if v is not None}
        path = "/api/v1/tests" + ("?" + urllib.parse.urlencode(q) if q else "")
        status, raw = self._request("POST", path, body, content_type=content_type)
        return json.loads(raw)

    def tests(self, limit: int = 200) -> List[Doc]:
        return self._json("GET", "/api/v1/tests?limit=%d" % limit)["items"]

    def test(self, test_id: str) -> Doc:
        return self._json("GET", "/api/v1/tests/" + urllib.parse.quote(test_id))

    # ---- helpers ----
    def _frame(self, rows: List[Doc], as_frame: bool):
        if not as_frame:
            return rows
        df = rows_to_frame(rows)
        if df is None:
            raise RuntimeError("as_frame=True needs pandas (pip install pandas); the rows are plain dicts without it")
        return df


def _print_progress(job: Doc) -> None:
    p = job.get("progress") or {}
    stage = " stage %d/%d" % (p["stage"] + 1, p["n_stages"]) if p.get("n_stages", 1) > 1 else ""
    print("%s %s%s %s/%s evaluations" % (job["id"][:12], job["status"], stage, p.get("done", 0), p.get("planned", "?")),
          file=sys.stderr)
