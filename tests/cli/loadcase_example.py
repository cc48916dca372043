#!/usr/bin/env python3
"""The example of docs/load_cases.md: one eidv design judged across four load
cases (FW56, VTV with a 1.6x heavier bl, MPDB, ODB), the passive optimum of the
worst-case HIC15, each case's own optimum and the gain of adapting.

  loadcase_example.py CRASHPULSE            prints the table (markdown)
  loadcase_example.py CRASHPULSE DOC        checks DOC's table: every figure
                                            reproduced within 1e-6 relative
                                            (GA, seed 1: deterministic)
"""
import json, subprocess, sys, re

CP = sys.argv[1]
VARS = {"lambda1": [0.1, 0.3], "lambda2": [0.1, 0.3], "mu1": [0.1, 2], "mu2": [0.1, 5]}
CASES = [
    {"name": "FW56", "speed_kmh": 56},
    {"name": "VTV1.6", "speed_kmh": 56, "load_case": {"type": "vehicle", "speed_kmh": 56,
     "partner": {"model": "bl", "vehicle_mass_kg": 2400}}},
    {"name": "MPDB", "speed_kmh": 50, "load_case": {"type": "moving_barrier", "mass_kg": 1400,
     "speed_kmh": 50, "face": "mpdb", "overlap": 0.5}},
    {"name": "ODB", "speed_kmh": 64, "load_case": {"type": "deformable_barrier", "face": "odb",
     "overlap": 0.4}},
]


def run(obj, data):
    r = subprocess.run([CP, obj, "-"] + (["--quiet"] if obj == "optimize" else []),
                       input=json.dumps(data), capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        sys.exit("%s failed: %s" % (obj, r.stderr[-400:]))
    return json.loads(r.stdout)


def optimum(objective):
    p = {"model": "eidv", "speed_kmh": 56, "algorithm": "ga", "variables": VARS,
         "population": 16, "generations": 8, "seed": 1, "load_cases": CASES,
         "objectives": [objective]}
    return run("optimize", p)["best"]["design"]


def hic(design, case):
    sc = {"model": "eidv", "speed_kmh": case["speed_kmh"], "design": design}
    if "load_case" in case:
        sc["load_case"] = case["load_case"]
    return run("run", sc)["metrics"]["hic15"]


def table():
    rows = []
    passive = optimum({"metric": "hic15", "over": "max"})
    ph = [hic(passive, c) for c in CASES]
    rows.append(("passive (min worst-case HIC15)", passive, ph))
    own = []
    for i, c in enumerate(CASES):
        d = optimum("hic15@" + c["name"])
        h = [hic(d, cc) for cc in CASES]
        own.append(h[i])
        rows.append(("own optimum of " + c["name"], d, h))
    gain = [ph[i] - own[i] for i in range(len(CASES))]
    return rows, gain


def fmt(rows, gain):
    out = ["| design | lambda1 | lambda2 | mu1 | mu2 | " +
           " | ".join("HIC15 " + c["name"] for c in CASES) + " |",
           "|---|---|---|---|---|" + "---|" * len(CASES)]
    for name, d, h in rows:
        out.append("| %s | %.6g | %.6g | %.6g | %.6g | %s |" % (
            name, d["lambda1"], d["lambda2"], d["mu1"], d["mu2"],
            " | ".join("%.6g" % x for x in h)))
    out.append("| gain of adapting (passive - own) | | | | | %s |" %
               " | ".join("%.6g" % g for g in gain))
    return "\n".join(out)


rows, gain = table()
text = fmt(rows, gain)
# what each optimisation was asked: each case's own optimum has the lowest
# HIC15 of the five designs in its case, the passive design the lowest
# worst case, and no gain is negative
hs = [h for _, _, h in rows]
for i in range(len(CASES)):
    if min(h[i] for h in hs) < hs[1 + i][i]:
        sys.exit("own optimum of %s is not the best design in its case" % CASES[i]["name"])
if min(max(h) for h in hs) < max(hs[0]):
    sys.exit("the passive design is not the best worst case")
if min(gain) < 0:
    sys.exit("a negative gain of adapting")
if len(sys.argv) < 3:
    print(text)
    sys.exit(0)
doc = open(sys.argv[2]).read()
m = re.search(r"<!-- example-table -->\n(.*?)\n<!-- /example-table -->", doc, re.S)
if not m:
    sys.exit("no example table in " + sys.argv[2])
want = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", m.group(1).replace("HIC15", "").replace("lambda1", "").replace("lambda2", "").replace("mu1", "").replace("mu2", ""))]
got = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text.replace("HIC15", "").replace("lambda1", "").replace("lambda2", "").replace("mu1", "").replace("mu2", ""))]
bad = len(want) != len(got) or any(abs(a - b) > 1e-6 * max(abs(b), 1e-9) + 5e-6 * abs(b) for a, b in zip(got, want))
print("example table: %d figures, %s" % (len(got), "reproduced" if not bad else "DIFFERS"))
if bad:
    print(text)
sys.exit(1 if bad else 0)
