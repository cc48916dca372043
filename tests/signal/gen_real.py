#!/usr/bin/env python3
"""Writes a multi-occupant ISO-MME test in the shapes real files take
(tests/signal/run_occupants.sh checks analyze's figures on it).

gen_real.py DIR [--positive] [--secm] [--no-driver-head-z] [--lower]

Test 10146, 10 kHz from -10 ms to 200 ms, written as NHTSA's converted
files are: 10146.MME and Channel/10146.CHN in upper case, Windows-1252
text (en dash, curly quotes, euro sign in the test name), CRLF, units
G'S, G, m/(s*s), MM, N, KN, N*m, Nm, NHTSA's numeric directions (1 2 3).
  vehicle  10SEATLERE00AC1P  G'S  -30 g sin(pi t / 100 ms)   (--positive:
           written +, a deceleration; --secm: location SECM)
  driver (seat 1, H3, Hybrid III 50th male)
    head   11HEAD0000H3AC1P/2P/3P  G   (0.6, 0, 0.8) 60 g sin(pi t / 10 ms)
           (--no-driver-head-z: no 3P channel)
    chest  11CHST0000H3AC1C/2C/3C  m/(s*s)  (40 g, 0, 0) sin(pi t / 80 ms)
           11CHST0000H3DSXC  MM  -30 mm sin(pi t / 80 ms)
    neck   11NECKUP00H3FOZA  N    +3403 N sin(pi t / 80 ms)  (tension)
           11NECKUP00H3MOYB  N*m  -67.5 N m sin(pi t / 80 ms) (extension)
           11NECKUP00H3FOXA  N    0
           Nij = NTE = 3403/6806 + 67.5/135 = 1.0
    femur  11FEMRLE00H3FOZB  KN  -4 kN sin(pi t / 40 ms)
           11FEMRRI00H3FOZB  N   -3 kN sin(pi t / 40 ms), its samples end
           at 67 ms ("No valid data after 67 ms")
  passenger (seat 3, HF, Hybrid III 5th female)
    head   13HEAD0000HFACXP/YP/ZP  G  as the driver's; Y ends at 67 ms
    neck   13NECKUP00HFFOZA  N  -1940 N sin(pi t / 80 ms) (compression)
           13NECKUP00HFMOYB  Nm +77.5 N m sin(pi t / 80 ms) (flexion)
           Nij = NCF = 1940/3880 + 77.5/155 = 1.0; no chest, no femur
  rear left (seat 4, H3): femurs only, 14FEMRLE00H3FOZB/RI  N  -2 kN
  10SEATRIRE00AC2P  G  0, its 'Time of first sample' missing (a warning)
"""
import math
import os
import sys

out = sys.argv[1]
opt = set(sys.argv[2:])
dt, t0, n = 1e-4, -0.01, 2101
G = 9.81


def hs(A, T):
    return lambda t: A * math.sin(math.pi * t / T) if 0 <= t <= T else 0.0


head = hs(60, 0.01)
veh = hs(30 if "--positive" in opt else -30, 0.1)
loc = "SECMLE00" if "--secm" in opt else "SEATLERE"
# (code, name, unit, function, samples or None, time of first sample given)
chans = [
    ("10%s00AC1P" % loc, "Seat left rear X", "G'S", veh, None, True),
    ("11HEAD0000H3AC1P", "Head X", "G", lambda t: 0.6 * head(t), None, True),
    ("11HEAD0000H3AC2P", "Head Y", "G", lambda t: 0.0, None, True),
    ("11HEAD0000H3AC3P", "Head Z", "G", lambda t: 0.8 * head(t), None, True),
    ("11CHST0000H3AC1C", "Chest X", "m/(s*s)", hs(40 * G, 0.08), None, True),
    ("11CHST0000H3AC2C", "Chest Y", "m/(s*s)", lambda t: 0.0, None, True),
    ("11CHST0000H3AC3C", "Chest Z", "m/(s*s)", lambda t: 0.0, None, True),
    ("11CHST0000H3DSXC", "Chest deflection", "MM", hs(-30, 0.08), None, True),
    ("11NECKUP00H3FOZA", "Upper neck Fz", "N", hs(3403, 0.08), None, True),
    ("11NECKUP00H3MOYB", "Upper neck My", "N*m", hs(-67.5, 0.08), None, True),
    ("11NECKUP00H3FOXA", "Upper neck Fx", "N", lambda t: 0.0, None, True),
    ("11FEMRLE00H3FOZB", "Femur left", "KN", hs(-4, 0.04), None, True),
    ("11FEMRRI00H3FOZB", "Femur right", "N", hs(-3000, 0.04), 771, True),
    ("13HEAD0000HFACXP", "Head X", "G", lambda t: 0.6 * head(t), None, True),
    ("13HEAD0000HFACYP", "Head Y", "G", lambda t: 0.0, 771, True),
    ("13HEAD0000HFACZP", "Head Z", "G", lambda t: 0.8 * head(t), None, True),
    ("13NECKUP00HFFOZA", "Upper neck Fz", "N", hs(-1940, 0.08), None, True),
    ("13NECKUP00HFMOYB", "Upper neck My", "Nm", hs(77.5, 0.08), None, True),
    ("14FEMRLE00H3FOZB", "Femur left", "N", hs(-2000, 0.04), None, True),
    ("14FEMRRI00H3FOZB", "Femur right", "N", hs(-2000, 0.04), None, True),
    ("10SEATRIRE00AC2P", "Seat right rear Y", "G", lambda t: 0.0, None, False),
]
if "--no-driver-head-z" in opt:
    chans = [c for c in chans if c[0] != "11HEAD0000H3AC3P"]

eol = "\r\n"


def write(path, lines):
    with open(path, "w", encoding="cp1252", newline="") as f:
        f.write(eol.join(lines) + eol)


chdir = "channel" if "--lower" in opt else "Channel"
os.makedirs(os.path.join(out, chdir), exist_ok=True)
write(os.path.join(out, "10146.MME"), [
    "Data format edition number  :1.6",
    "Name of the test            :Essai \u2013 \u201cNHTSA\u201d 10146 \u20ac",
    "Impact velocity             :56",
])
idx = ["Instrumentation standard    :ISO 6487",
       "Number of channels          :%d" % len(chans)]
for k, c in enumerate(chans):
    idx.append("Name of channel %03d         :%s / %s" % (k + 1, c[0], c[1]))
write(os.path.join(out, chdir, "10146.CHN"), idx)
for k, (code, name, unit, f, m, has_t0) in enumerate(chans):
    m = m or n
    lines = ["Name of the channel         :" + name,
             "Channel code                :" + code,
             "Unit                        :" + unit]
    if has_t0:
        lines.append("Time of first sample        :%g" % t0)
    lines += ["Sampling interval           :%g" % dt,
              "Number of samples           :%d" % m]
    lines += ["%.10g" % f(t0 + i * dt) for i in range(m)]
    write(os.path.join(out, chdir, "10146.%03d" % (k + 1)), lines)
