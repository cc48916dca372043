#!/usr/bin/env python3
"""Docs that cannot drift: run every command block of the Markdown files.

docblocks.py run PORT WORKDIR FILE.md...
    Every ```sh / ```bash block of each file runs as one bash script
    (set -e -o pipefail) in WORKDIR, with build/ on PATH (so `crashpulse`
    and `build/crashpulse` both resolve) and every localhost:8080 /
    127.0.0.1:8080 turned into the test daemon's 127.0.0.1:PORT.  A block
    must exit 0.  A block written as a session ("$ command" lines, each
    followed by what it prints) runs each command and checks the output's
    shape: a JSON document has the same keys and value types as the one
    shown (recursively), any other text the same first word of each line.
    A block right after the comment

        <!-- not run: REASON -->

    is skipped, the reason printed (it must name one); one after
    <!-- needs: PROGRAM --> is skipped, saying so, when PROGRAM is not on
    PATH (octave: make deps-test installs it).  Prints "ok FILE:LINE",
    "SKIP FILE:LINE: REASON" or "FAIL FILE:LINE: why" per block, then
    "N passed, N failed".

docblocks.py list FILE.md...
    The blocks found, one line each (FILE:LINE lang run|skip), for a look.
"""
import json
import os
import re
import shutil
import subprocess
import sys

FENCE = re.compile(r"^```(\w*)\s*$")
NOT_RUN = re.compile(r"^<!--\s*not run:\s*(.*?)\s*-->\s*$")
NEEDS = re.compile(r"^<!--\s*needs:\s*([\w.+-]+)\s*-->\s*$")
TIMEOUT_S = 180


def blocks(path):
    """[(line, lang, text, skip_reason or None)] of the fenced blocks."""
    lines = open(path, encoding="utf-8").read().split("\n")
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        prev = lines[i - 1] if i > 0 else ""
        skip = NOT_RUN.match(prev)
        reason = skip.group(1) if skip else None
        need = NEEDS.match(prev)
        if need and not shutil.which(need.group(1)):
            reason = "needs %s, which is not installed here (make deps-test)" % need.group(1)
        out.append((i + 1, m.group(1), "\n".join(lines[i + 1:j]), reason))
        i = j + 1
    return out


def shape(doc):
    """The keys and value types of a JSON value, recursively."""
    if isinstance(doc, dict):
        return {k: shape(v) for k, v in sorted(doc.items())}
    if isinstance(doc, list):
        return [shape(doc[0])] if doc else []
    if isinstance(doc, bool):
        return "bool"
    if isinstance(doc, (int, float)):
        return "number"
    return type(doc).__name__


def session(text):
    """[(command, expected output)] of a "$ command" block."""
    cmds, cur, exp, cont = [], None, [], False
    for line in text.split("\n"):
        if line.startswith("$ ") and not cont:
            if cur is not None:
                cmds.append((cur, "\n".join(exp)))
            cur, exp = line[2:], []
            cont = line.endswith("\\")
        elif cont:
            cur += "\n" + line
            cont = line.endswith("\\")
        else:
            exp.append(line)
    if cur is not None:
        cmds.append((cur, "\n".join(exp)))
    return cmds


def same_shape(want, got):
    want, got = want.strip(), got.strip()
    try:
        w = json.loads(want)
    except ValueError:
        w = None
    if w is not None:
        try:
            g = json.loads(got)
        except ValueError:
            return "not JSON: %.200s" % got
        return None if shape(w) == shape(g) else "shape %s, the doc shows %s" % (
            json.dumps(shape(g))[:300], json.dumps(shape(w))[:300])
    first = lambda s: [l.split()[0] if l.split() else "" for l in s.split("\n")]
    return None if first(want) == first(got) else "output %.200s, the doc shows %.200s" % (got, want)


def run(port, workdir, files):
    env = dict(os.environ)
    root = os.path.abspath(".")
    env["PATH"] = os.path.join(root, os.environ.get("BUILD", "build")) + os.pathsep + env["PATH"]
    passed = failed = skipped = 0
    for f in files:
        for line, lang, text, skip in blocks(f):
            if lang not in ("sh", "bash"):
                continue
            where = "%s:%d" % (f, line)
            if skip is not None:
                if not skip:
                    failed += 1
                    print("FAIL %s: a not-run marker without its reason" % where)
                else:
                    skipped += 1
                    print("SKIP %s: %s" % (where, skip))
                continue
            text = re.sub(r"\b(localhost|127\.0\.0\.1):8080\b", "127.0.0.1:%s" % port, text)
            steps = session(text) if re.search(r"^\$ ", text, re.M) else [(text, None)]
            why = None
            for cmd, want in steps:
                try:
                    p = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", cmd], cwd=workdir, env=env,
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    why = "timed out after %d s" % TIMEOUT_S
                    break
                out = p.stdout.decode("utf-8", "replace")
                if p.returncode != 0:
                    why = "exit %d: %s" % (p.returncode, p.stderr.decode("utf-8", "replace").strip()[-400:])
                    break
                if want is not None and (why := same_shape(want, out)):
                    break
            if why:
                failed += 1
                print("FAIL %s: %s" % (where, why))
            else:
                passed += 1
                print("ok   %s" % where)
    if skipped:
        print("%d blocks marked not run" % skipped)
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "list":
        for f in sys.argv[2:]:
            for line, lang, _, skip in blocks(f):
                print("%s:%d %s %s" % (f, line, lang or "-", "skip: " + skip if skip is not None else "run"))
        return 0
    if len(sys.argv) >= 5 and sys.argv[1] == "run":
        return run(sys.argv[2], sys.argv[3], sys.argv[4:])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
