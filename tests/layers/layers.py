#!/usr/bin/env python3
"""The layer rules of docs/architecture.md, read from the doc itself so the
doc cannot drift from what is checked (tests/layers/run_layers.sh prints
the verdicts).  One line per verdict on stdout:

    ok WHAT          a rule that holds
    FAIL WHAT        a rule that does not
    cycle WHAT       a link-level cycle (a failure only when STRICT=1)

  rules    the "Allowed directions" lists: each bullet `A/`, `B/` → `C/`,
           `D/x.h`, … (a parenthesis or a clause after ';' with its own
           arrow adds a rule; a clause without one is prose); a folder
           includes its own headers and those its bullets allow; every
           source folder of the Makefile (LIB_SRC, CLI_SRC, SRV_SRC) must
           have a line.
  headers  the library-header sentence: "`lib.h` only in `A/`, `B/f.c`"
           clauses (SUNDIALS: its header folders); every library the issue
           names must have a clause.
  cycles   with nm over the built objects of each folder: file A uses a
           symbol B defines; a strongly connected set of more than two
           files of one folder is a cycle.

  selftest the parsers and the cycle finder on a made-up doc and graph (a
           folder and lines added, '->' for '→', a bullet over two lines).

Usage: layers.py rules|headers|cycles|selftest [BUILD]"""

import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOC = os.path.join(ROOT, "docs", "architecture.md")
MAKEFILE = os.path.join(ROOT, "Makefile")

# the library headers the doc must place, and how each is spelt in an
# #include (SUNDIALS has a folder per package)
LIBRARIES = {
    "jansson.h": r"jansson\.h",
    "microhttpd.h": r"microhttpd\.h",
    "nlopt.h": r"nlopt\.h",
    "SUNDIALS": r"(cvode|sundials|nvector|sunlinsol|sunmatrix)/",
    "sqlite3.h": r"sqlite3\.h",
}


def say(kind, what):
    print("%s %s" % (kind, what.replace("\n", " ")), flush=True)


def section(text, title):
    """The body of the '## TITLE' section of the doc."""
    m = re.search(r"^## %s\s*$(.*?)(?=^## |\Z)" % re.escape(title), text, re.M | re.S)
    return m.group(1) if m else None


def bullets(body):
    """The list items of BODY, continuation lines joined."""
    items, cur = [], None
    for line in body.splitlines():
        if re.match(r"^[-*] ", line):
            cur = [line[2:].strip()]
            items.append(cur)
        elif cur is not None and line.startswith((" ", "\t")) and line.strip():
            cur.append(line.strip())
        else:
            cur = None
    return [" ".join(i) for i in items]


def ticks(s):
    return re.findall(r"`([^`]+)`", s)


def source_folders():
    """The folders of the Makefile's LIB_SRC, CLI_SRC and SRV_SRC."""
    out = []
    for line in open(MAKEFILE):
        if re.match(r"^(LIB|CLI|SRV)_SRC\s*[:?]?=", line):
            out += re.findall(r"([A-Za-z0-9_]+)/\*\.c", line)
    return list(dict.fromkeys(out))


def parse_directions(text):
    """{folder: set of allowed targets ('dir' or 'dir/file.h')}, and the
    problems with the list itself."""
    body = section(text, "Allowed directions")
    if body is None:
        return None, ["docs/architecture.md has no '## Allowed directions' section"]
    allowed, problems = {}, []
    items = [b for b in bullets(body) if "→" in b or "->" in b]
    if not items:
        problems.append("'Allowed directions' lists no 'A/ → B/' bullet")
    for item in items:
        item = item.replace("->", "→")
        for clause in re.split(r"[;()]", item):
            if "→" not in clause:
                continue                       # prose ("`optim/` knows nothing of models")
            left, right = clause.split("→", 1)
            srcs = [t.rstrip("/") for t in ticks(left) if t.endswith("/")]
            dsts = []
            for t in ticks(right):
                t = t.rstrip("/") if t.endswith("/") else t
                if re.fullmatch(r"[A-Za-z0-9_]+(/[A-Za-z0-9_.]+\.h)?", t):
                    dsts.append(t)
            if not srcs:
                problems.append("a bullet with no source folder: %r" % clause.strip())
            for s in srcs:
                allowed.setdefault(s, set()).update(dsts)
    return allowed, problems


def includes(path):
    """The quoted #include targets of a source file."""
    out = []
    with open(path, errors="replace") as f:
        for n, line in enumerate(f, 1):
            m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
            if m:
                out.append((n, m.group(1)))
    return out


def files_of(folder, exts=(".c", ".h")):
    d = os.path.join(ROOT, folder)
    if not os.path.isdir(d):
        return []
    return sorted(os.path.join(folder, f) for f in os.listdir(d) if f.endswith(exts))


def check_rules(text):
    allowed, problems = parse_directions(text)
    for p in problems:
        say("FAIL", p)
    if allowed is None:
        return
    folders = source_folders()
    if not folders:
        say("FAIL", "no source folders in the Makefile's LIB_SRC/CLI_SRC/SRV_SRC")
    for f in folders:
        if f in allowed:
            say("ok", "%s/ has a line in 'Allowed directions'" % f)
        else:
            say("FAIL", "%s/ (a source folder of the Makefile) has no line in docs/architecture.md's "
                "'Allowed directions'" % f)
    for f in allowed:
        if f not in folders and not os.path.isdir(os.path.join(ROOT, f)):
            say("FAIL", "'Allowed directions' names %s/, which is no folder" % f)
    for f in folders:
        if f not in allowed:
            continue
        bad = []
        for path in files_of(f):
            for n, inc in includes(path):
                if "/" not in inc:
                    continue                   # the folder's own header
                m = re.fullmatch(r"\.\./([A-Za-z0-9_]+)/([A-Za-z0-9_.]+)", inc)
                if not m:
                    if not inc.startswith("../"):
                        continue               # a generated or sub-folder header
                    bad.append("%s:%d \"%s\" (not ../FOLDER/FILE)" % (path, n, inc))
                    continue
                dst, hdr = m.group(1), "%s/%s" % (m.group(1), m.group(2))
                if dst == f or dst in allowed[f] or hdr in allowed[f]:
                    continue
                bad.append("%s:%d includes %s" % (path, n, hdr))
        targets = sorted(allowed[f]) or ["nothing"]
        if bad:
            say("FAIL", "%s/ → %s only (docs/architecture.md), but: %s"
                % (f, ", ".join(targets), "; ".join(bad)))
        else:
            say("ok", "%s/ includes only %s" % (f, ", ".join(targets)))


def parse_headers(text):
    """{library: [allowed folder/ or file]} from the 'Library headers stop
    at their layer' sentence."""
    m = re.search(r"Library headers stop at their layer:(.*?)(?:\n\s*\n|\Z)", text, re.S)
    if not m:
        return None
    # the sentence ends at the first '.' outside backticks before a space
    body, quoted = m.group(1).replace("\n", " ") + " ", False
    for i, ch in enumerate(body):
        if ch == "`":
            quoted = not quoted
        elif ch == "." and not quoted and body[i + 1].isspace():
            body = body[:i]
            break
    rules = {}
    for clause in body.split(";"):
        c = re.match(r"\s*(`[^`]+`|[A-Za-z0-9_]+)\s+only in\s+(.*)", clause)
        if not c:
            continue
        name = c.group(1).strip("`")
        # "(and tests)": tests are outside the checked folders anyway
        places = ticks(re.sub(r"\([^)]*\)", "", c.group(2)))
        rules[name] = places
    return rules


def check_headers(text):
    rules = parse_headers(text)
    if rules is None:
        say("FAIL", "docs/architecture.md has no 'Library headers stop at their layer:' sentence")
        return
    folders = source_folders()
    for lib, pattern in LIBRARIES.items():
        if lib not in rules:
            say("FAIL", "docs/architecture.md does not say where %s may be included" % lib)
            continue
        places = rules[lib]
        found = []
        for f in folders:
            for path in files_of(f):
                with open(os.path.join(ROOT, path), errors="replace") as fh:
                    for n, line in enumerate(fh, 1):
                        if re.match(r"\s*#\s*include\s*<%s" % pattern, line):
                            if not any(path == p or (p.endswith("/") and path.startswith(p))
                                       for p in places):
                                found.append("%s:%d" % (path, n))
        if found:
            say("FAIL", "<%s> outside %s: %s" % (lib, ", ".join(places), ", ".join(found)))
        else:
            say("ok", "<%s> only in %s" % (lib, ", ".join(places)))


def symbols(obj):
    """(defined, used) global symbols of an object file, by nm."""
    r = subprocess.run(["nm", "-g", "-P", obj], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("nm %s: %s" % (obj, r.stderr.strip()))
    defined, used = set(), set()
    for line in r.stdout.splitlines():
        p = line.split()
        if len(p) < 2:
            continue
        name, kind = p[0], p[1]
        if kind in ("U", "w", "v"):
            used.add(name)
        else:
            defined.add(name)
    return defined, used


def strongly_connected(nodes, edges):
    """Tarjan's strongly connected components."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def check_cycles(build):
    folders = source_folders()
    any_obj = False
    for f in folders:
        srcs = files_of(f, (".c",))
        objs = {}
        stale = []
        for s in srcs:
            o = os.path.join(ROOT, build, s[:-2] + ".o")
            if not os.path.exists(o):
                stale.append("%s (no %s)" % (s, os.path.relpath(o, ROOT)))
                continue
            if os.path.getmtime(o) < os.path.getmtime(os.path.join(ROOT, s)):
                stale.append("%s (older object)" % s)
            objs[s] = o
        if stale:
            say("FAIL", "%s/: objects missing or stale, run make binaries: %s" % (f, ", ".join(stale)))
        if not objs:
            continue
        any_obj = True
        defs, uses = {}, {}
        for s, o in objs.items():
            defs[s], uses[s] = symbols(o)
        owner = {}
        for s, names in defs.items():
            for n in names:
                owner.setdefault(n, s)
        edges = {s: {owner[n] for n in uses[s] if n in owner and owner[n] != s} for s in objs}
        big = [c for c in strongly_connected(objs, edges) if len(c) > 2]
        if not big:
            say("ok", "%s/: no link cycle spans more than two files" % f)
        for c in big:
            # one symbol per edge inside the cycle, to say where it closes
            inside = set(c)
            via = []
            for a in c:
                for b in sorted(edges[a] & inside):
                    sym = sorted(n for n in uses[a] if owner.get(n) == b)[0]
                    via.append("%s→%s (%s)" % (os.path.basename(a), os.path.basename(b), sym))
            say("cycle", "%s/: %d files form one link cycle: %s; edges: %s"
                % (f, len(c), " ".join(os.path.basename(x) for x in c), ", ".join(via)))
    if not any_obj:
        say("FAIL", "no objects under %s/ (make binaries)" % build)


SELFTEST_DOC = """## Allowed directions

A layer includes only headers of the layers below it:

- `server/` → `api/`, `study/`, `db/`, `common/`
- `report/` → `study/`, `models/`,
  `common/`
- `api/`, `cli/` -> `report/` (and `api/` → `common/strbuf.h`)
- `signal/` → `common/` (and `signal/` → `models/metrics.h` for HIC; `optim/` knows nothing of models)
- `common/` → libc only

Library headers stop at their layer: `jansson.h` only in `api/`, `report/json.c` (and
tests); `microhttpd.h` only in `server/http.c`; SUNDIALS only in `models/solve.c`;
`nlopt.h` only in `optim/`; `sqlite3.h` only in `db/`. `study/sim.h` is `opaque`.

## Next
- `x/` → `y/`
"""


def selftest():
    allowed, problems = parse_directions(SELFTEST_DOC)
    want = {"server": {"api", "study", "db", "common"}, "report": {"study", "models", "common"},
            "api": {"report", "common/strbuf.h"}, "cli": {"report"},
            "signal": {"common", "models/metrics.h"}, "common": set()}
    if allowed == want and not problems:
        say("ok", "selftest: 'Allowed directions' parsed with added folders and lines")
    else:
        say("FAIL", "selftest: directions parsed as %r (problems %r), want %r" % (allowed, problems, want))
    rules = parse_headers(SELFTEST_DOC)
    want = {"jansson.h": ["api/", "report/json.c"], "microhttpd.h": ["server/http.c"],
            "SUNDIALS": ["models/solve.c"], "nlopt.h": ["optim/"], "sqlite3.h": ["db/"]}
    if rules == want:
        say("ok", "selftest: the library-header sentence parsed, over line ends, to its period")
    else:
        say("FAIL", "selftest: headers parsed as %r, want %r" % (rules, want))
    # a.c <-> b.c is two files (allowed); c -> d -> e -> c is three
    edges = {"a": {"b"}, "b": {"a", "c"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}}
    comps = sorted(c for c in strongly_connected(edges, edges) if len(c) > 1)
    if comps == [["a", "b"], ["c", "d", "e"]]:
        say("ok", "selftest: the cycle finder sees a 2-file and a 3-file cycle, not a one-way use")
    else:
        say("FAIL", "selftest: cycles %r" % comps)


def main():
    what = sys.argv[1] if len(sys.argv) > 1 else "rules"
    build = sys.argv[2] if len(sys.argv) > 2 else os.environ.get("BUILD", "build")
    text = open(DOC, encoding="utf-8").read()
    if what == "rules":
        check_rules(text)
    elif what == "headers":
        check_headers(text)
    elif what == "cycles":
        check_cycles(build)
    elif what == "selftest":
        selftest()
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
