#!/usr/bin/env python3
"""docs/daemon.md's route table and flag tables against the code.

tables.py routes ROUTES.C DAEMON.MD: every {"METHOD", "/path", handler} row
    of server/routes.c is a row of the "## Routes" table (METHOD in its
    first cell, the path in backticks in its second, a query in [...] or
    after ? left out), and every path of that table is a route (or "/",
    the web page).
tables.py flags HELP.TXT DAEMON.MD: every --flag of `crashpulsed --help`
    (but --version and --help) begins a row of a table of daemon.md, and
    every flag that begins such a row is in --help.
Prints one line per difference, then "N passed, N failed" (one check each
way).
"""
import re
import sys


def section(md, title):
    m = re.search(r"^## %s\n(.*?)(?=^## )" % re.escape(title), md, re.S | re.M)
    return m.group(1) if m else ""


def routes(routes_c, daemon_md):
    code = set(re.findall(r'\{"(GET|POST|PUT|DELETE|PATCH)",\s*"([^"]+)"', open(routes_c).read()))
    table = set()
    for row in section(open(daemon_md).read(), "Routes").split("\n"):
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]]
        if len(cells) < 3 or cells[0] in ("method", "---") or set(cells[0]) <= set("-"):
            continue
        for path in re.findall(r"`([^`]+)`", cells[1]):
            path = re.sub(r"\[.*$|\?.*$", "", path)
            for method in re.split(r"[ ,/]+", cells[0]):
                table.add((method, path))
    table.discard(("GET", "/"))
    missing, extra = sorted(code - table), sorted(table - code)
    for m, p in missing:
        print("route %s %s (server/routes.c) is not in docs/daemon.md's route table" % (m, p))
    for m, p in extra:
        print("docs/daemon.md's route table has %s %s, which server/routes.c has not" % (m, p))
    return int(bool(missing)), int(bool(extra))


def flags(help_txt, daemon_md):
    helped = set(re.findall(r"^\s*(--[a-z][a-z0-9-]*)", open(help_txt).read(), re.M)) - {"--version", "--help"}
    rows = set(re.findall(r"^\| `(--[a-z][a-z0-9-]*)", open(daemon_md).read(), re.M))
    missing, extra = sorted(helped - rows), sorted(rows - helped)
    for f in missing:
        print("flag %s (crashpulsed --help) has no row in docs/daemon.md" % f)
    for f in extra:
        print("docs/daemon.md has a row for %s, which crashpulsed --help does not list" % f)
    return int(bool(missing)), int(bool(extra))


if __name__ == "__main__":
    kind, a, b = sys.argv[1:4]
    f1, f2 = (routes if kind == "routes" else flags)(a, b)
    print("%d passed, %d failed" % (2 - f1 - f2, f1 + f2))
    sys.exit(1 if f1 + f2 else 0)
