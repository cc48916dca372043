#!/usr/bin/env python3
"""One error vocabulary (docs/architecture.md, "Statuses"): no C file but
common/err.h spells an HTTP status as a number where a status goes, and
api/ (the JSON edge) neither starts threads nor touches files.

  statuses.py selftest   the scanner on made-up lines
  statuses.py check      the tree (the folders of the Makefile's sources)

Prints "ok WHAT" or "FAIL WHAT" lines (tests/layers/run_layers.sh counts
them).  Comments and string literals are blanked before the scan; a
literal counts where a status goes: a line that names a status, an error
setter, a problem or response, a case label, a return or a comparison."""
import glob
import re
import sys

STATUSES = {200, 201, 202, 204, 206, 301, 302, 303, 304, 307, 308, 400, 401,
            403, 404, 405, 406, 408, 409, 410, 411, 412, 413, 414, 415, 416,
            421, 422, 426, 428, 429, 431, 451, 499, 500, 501, 502, 503, 504,
            505, 507}
CONTEXT = re.compile(r"status|err_set|err_field|problem|api_(json|text|stream)|"
                     r"respon|\bcase\b|\breturn\b|==|!=", re.I)
LITERAL = re.compile(r"(?<![\w.])(\d{3})(?![\w.])")
FOLDERS = ["api", "server", "study", "cli", "db", "models", "optim", "signal",
           "report", "common"]
API_IO = re.compile(r"\b(fopen|fdopen|open|openat|opendir|mkdir|access|stat|lstat|"
                    r"unlink|rename|remove|json_dump_file|json_load_file|"
                    r"pthread_create)\s*\(")


def strip(src):
    """src with comments and string/char literals blanked (lines kept)."""
    out, i, n = [], 0, len(src)
    while i < n:
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * src.count("\n", i, j))
            i = j
        elif src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src[i] in "\"'":
            q, j = src[i], i + 1
            while j < n and src[j] != q and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            out.append(q + q)
            i = j + 1
        else:
            out.append(src[i])
            i += 1
    return "".join(out)


def literal_statuses(text):
    """(line number, line) of each literal status in status position."""
    found = []
    for ln, line in enumerate(strip(text).split("\n"), 1):
        if line.lstrip().startswith("#"):
            continue
        if not CONTEXT.search(line):
            continue
        if any(int(m.group(1)) in STATUSES for m in LITERAL.finditer(line)):
            found.append((ln, line.strip()))
    return found


def selftest():
    cases = [
        ('return err_set(e, 400, "bad %d", 400);', 1),
        ('api_json(rs, ok ? 202 : 200, doc);', 1),
        ('e->status = 500;', 1),
        ('case 404:', 1),
        ('return err_set(e, ERR_BAD_INPUT, "got 400 of them");', 0),
        ('char buf[400];', 0),
        ('/* answers 413 */ x = 1;', 0),
        ('if (fabs(g) <= 500) n++;', 0),
    ]
    for src, want in cases:
        got = len(literal_statuses(src))
        print("%s selftest: %r -> %d literal status(es)" % ("ok" if got == want else "FAIL",
                                                           src, got))
    io = len(API_IO.findall(strip('f = fopen(p, "r"); /* open( */ x = "stat(";')))
    print("%s selftest: the api/ I/O scan finds fopen only (%d)" % ("ok" if io == 1 else "FAIL", io))


def check():
    bad = []
    for d in FOLDERS:
        for f in sorted(glob.glob(d + "/*.[ch]")):
            if f == "common/err.h":
                continue
            for ln, line in literal_statuses(open(f, errors="replace").read()):
                bad.append("%s:%d: %s" % (f, ln, line[:100]))
    if bad:
        for b in bad:
            print("FAIL literal status (name it from common/err.h): " + b)
    else:
        print("ok no literal HTTP status outside common/err.h")
    io, threads = [], []
    for f in sorted(glob.glob("api/*.[ch]")):
        src = open(f, errors="replace").read()
        if re.search(r"#include\s*<pthread\.h>", src):
            threads.append(f)
        for ln, line in enumerate(strip(src).split("\n"), 1):
            if API_IO.search(line):
                io.append("%s:%d: %s" % (f, ln, line.strip()[:100]))
    print(("FAIL api/ includes pthread.h: " + " ".join(threads)) if threads else
          "ok no file under api/ includes pthread.h")
    if io:
        for i in io:
            print("FAIL api/ opens a file or starts a thread: " + i)
    else:
        print("ok no file under api/ opens a file or starts a thread")


if __name__ == "__main__":
    {"selftest": selftest, "check": check}[sys.argv[1]]()
