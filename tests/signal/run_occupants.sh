#!/usr/bin/env bash
# `crashpulse analyze` per occupant (SPEC 13) on the test gen_real.py
# writes in the shapes of real files (upper-case names, Windows-1252,
# G'S / m/(s*s) / MM / KN / N*m / Nm, NHTSA's numeric directions, a
# short channel, a missing 'Time of first sample'), against closed forms:
#   vehicle  30 g half-sine of 100 ms at 56 km/h: delta-v 2AT/pi, peak A,
#            3 ms clip A cos(pi 3 ms / 2T), OLC by bisection on the exact
#            motion (65 mm free, then 235 mm to the vehicle's velocity);
#   head     HIC of the 60 g 10 ms half-sine (tan u = 5u/3), its 3 ms clip;
#   chest    40 g 80 ms: 3 ms clip 40 cos(pi 3 ms / 160 ms); deflection 30 mm;
#   neck     Nij 1.0 by construction (driver NTE, passenger NCF);
#   femur    4 and 3 kN (driver), 2 and 2 kN (rear left);
#   ncap     NHTSA's curves (signal/injury.h) on those inputs.
# Each within the filters' effect on these pulses (0.5 %, HIC 1 %).
# Then the variants: a deceleration written positive (the same figures,
# a warning), the location SECM, a driver without head Z (null with the
# reason, never the passenger's), a lower-case channel folder, and the
# folder packed as .zip, .tar, .tar.gz (the same JSON).
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
gen() { python3 tests/signal/gen_real.py "$@"; }

gen "$tmp/R"
if "$CP" analyze "$tmp/R" >"$tmp/R.json" 2>"$tmp/err"; then ok; else bad "analyze R: $(cat "$tmp/err")"; fi
python3 - "$tmp/R.json" <<'PY' && ok || bad "figures of R"
import json, math, sys
d = json.load(open(sys.argv[1]))
G = 9.81
fails = []
def near(got, want, rel, what):
    if got is None or abs(got - want) > rel * abs(want):
        fails.append("%s: got %r, want %r within %g" % (what, got, want, rel))
def true(c, what):
    if not c:
        fails.append(what)
# vehicle
A, T, v0 = 30 * G, 0.1, 56 / 3.6
v = d["vehicle"]
true(v["channel"] == "10SEATLERE00AC1P", "vehicle channel " + v["channel"])
near(v["delta_v_kmh"], 2 * A * T / math.pi * 3.6, 1e-3, "delta_v")
near(v["peak_decel_g"], 30, 5e-3, "peak")
near(v["peak_decel_t_s"], 0.05, 1e-2, "peak time")
near(v["a3ms_g"], 30 * math.cos(math.pi * 0.003 / (2 * T)), 5e-3, "vehicle a3ms")
def dv(t): return A * T / math.pi * (1 - math.cos(math.pi * min(t, T) / T))
def rel(t):
    tc = min(t, T)
    return A * T / math.pi * (tc - T / math.pi * math.sin(math.pi * tc / T)) + dv(T) * (t - tc)
def root(f, lo, hi):
    for _ in range(200):
        m = (lo + hi) / 2
        lo, hi = (m, hi) if f(m) < 0 else (lo, m)
    return (lo + hi) / 2
t1 = root(lambda t: rel(t) - 0.065, 0, 0.2)
t2 = root(lambda t: rel(t) - dv(t) * (t - t1) / 2 - 0.3, t1 + 1e-9, 0.2)
near(v["olc_g"], dv(t2) / (t2 - t1) / G, 5e-3, "OLC")
vel = v["velocity"]
true(vel["t0_s"] == 0 and abs(vel["dt_s"] - 1e-3) < 1e-12 and abs(vel["v_kmh"][0] - 56) < 1e-9,
     "velocity curve from 56 km/h every ms")
near(vel["v_kmh"][50], (v0 - dv(0.05)) * 3.6, 2e-3, "velocity at 50 ms")
# head: HIC of a half-sine (tests/test_hic.c)
u = root(lambda x: math.tan(x) - 5 * x / 3, 0.5, 1.5)
D, H = 0.01, 60
hic = 2 * D * u / math.pi * (H * math.sin(u) / u) ** 2.5
occ = {o["position"]: o for o in d["occupants"]}
true(list(occ) == ["driver", "passenger", "rear_left"], "occupants %s" % list(occ))
dr = occ["driver"]
near(dr["head"]["hic15"], hic, 1e-2, "driver HIC15")
near(dr["head"]["a3ms_g"], H * math.cos(math.pi * 0.003 / (2 * D)), 1e-2, "driver head a3ms")
true(d["head"] == dr["head"], "the top-level head is the driver's")
near(dr["chest"]["a3ms_g"], 40 * math.cos(math.pi * 0.003 / 0.16), 5e-3, "chest a3ms")
near(dr["chest"]["deflection_mm"], 30, 5e-3, "chest deflection")
near(dr["neck"]["nij"], 1.0, 5e-3, "driver Nij")
true(dr["neck"]["nij_mode"] == "NTE", "driver NTE")
near(dr["neck"]["tension_kn"], 3.403, 5e-3, "neck tension")
near(dr["femur"]["left_kn"], 4, 5e-3, "femur left")
near(dr["femur"]["right_kn"], 3, 5e-3, "femur right (its own 67 ms span)")
true(dr["missing"] == {}, "driver: nothing missing %s" % dr["missing"])
# NCAP on those inputs (NHTSA, 73 FR 40016)
Phi = lambda z: 0.5 * math.erfc(-z / math.sqrt(2))
lg = lambda a, b, x: 1 / (1 + math.exp(a - b * x))
ph = Phi((math.log(hic) - 7.45231) / 0.73998)
pn = max(lg(3.2269, 1.9688, 1.0), lg(10.9745, 2.375, 3.403), lg(10.9745, 2.375, 0))
pc = lg(10.5456, 1.568, 30 ** 0.4612)
pf = lg(5.7949, 0.5196, 4)
pj = 1 - (1 - ph) * (1 - pn) * (1 - pc) * (1 - pf)
nc = dr["ncap"]
near(nc["p_joint"], pj, 1e-2, "NCAP joint")
near(nc["relative_risk"], pj / 0.15, 1e-2, "NCAP relative risk")
true(nc["stars"] == 2, "NCAP stars %r" % nc["stars"])
pa = occ["passenger"]
near(pa["neck"]["nij"], 1.0, 5e-3, "passenger Nij")
true(pa["neck"]["nij_mode"] == "NCF" and "5th" in pa["neck"]["intercepts"], "passenger NCF, 5th female")
near(pa["head"]["hic15"], hic, 1e-2, "passenger HIC15 (its short Y)")
true(pa["chest"] is None and pa["femur"] is None and pa["ncap"] is None, "passenger: no chest, femur, ncap")
true("no channel 13CHST??????DSX? for the passenger" in pa["missing"]["chest.deflection_mm"], "passenger reason")
true("chest deflection" in pa["missing"]["ncap"], "ncap reason")
rl = occ["rear_left"]
near(rl["femur"]["left_kn"], 2, 5e-3, "rear femur")
true(rl["head"] is None and "14HEAD" in rl["missing"]["head"], "rear: no head")
w = "\n".join(d["warnings"])
true("10SEATRIRE00AC2P" in w and "'Time of first sample' missing" in w, "t0 warning")
true("13HEAD0000HFACYP" in w, "short passenger head Y warned")
true("11FEMRRI00H3FOZB" in w, "short femur channel warned")
true(d["test"]["Name of the test"] == "Essai \u2013 \u201cNHTSA\u201d 10146 \u20ac", "Windows-1252 name")
for f in fails:
    print("  " + f)
sys.exit(1 if fails else 0)
PY

gen "$tmp/P" --positive
"$CP" analyze "$tmp/P" >"$tmp/P.json" 2>"$tmp/err" || bad "analyze P: $(cat "$tmp/err")"
python3 - "$tmp/R.json" "$tmp/P.json" <<'PY' && ok || bad "deceleration written positive"
import json, sys
r, p = (json.load(open(f))["vehicle"] for f in sys.argv[1:])
w = json.load(open(sys.argv[2]))["warnings"]
same = all(r[k] == p[k] for k in ("delta_v_kmh", "peak_decel_g", "dynamic_crush_m", "olc_g", "a3ms_g"))
sys.exit(0 if same and any("gains speed" in x for x in w) else 1)
PY
gen "$tmp/S" --secm
"$CP" analyze "$tmp/S" | python3 -c "import json,sys; sys.exit(0 if json.load(sys.stdin)['vehicle']['channel'] == '10SECMLE0000AC1P' else 1)" && ok || bad "SECM vehicle"
gen "$tmp/Z" --no-driver-head-z
"$CP" analyze "$tmp/Z" >"$tmp/Z.json" 2>"$tmp/err" || bad "analyze Z: $(cat "$tmp/err")"
python3 - "$tmp/Z.json" <<'PY' && ok || bad "missing driver head Z"
import json, sys
d = json.load(open(sys.argv[1]))
dr, pa = d["occupants"][0], d["occupants"][1]
ok = (d["head"] is None and dr["head"] is None and "no Z channel beside 11HEAD0000H3AC1P" in dr["missing"]["head"]
      and pa["head"]["channels"][0] == "13HEAD0000HFACXP" and dr["ncap"] is None)
sys.exit(0 if ok else 1)
PY
gen "$tmp/L" --lower
"$CP" analyze "$tmp/L" >"$tmp/L.json" && python3 -c "
import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); a['warnings']=b['warnings']=0; sys.exit(0 if a==b else 1)" "$tmp/R.json" "$tmp/L.json" && ok || bad "lower-case channel folder"
# the .MME file itself
"$CP" analyze "$tmp/R/10146.MME" >"$tmp/M.json" && cmp -s "$tmp/R.json" "$tmp/M.json" && ok || bad "the .MME path"
# packed: the same JSON
python3 - "$tmp" <<'PY'
import os, sys, tarfile, zipfile
d = sys.argv[1]
with zipfile.ZipFile(d + "/R.zip", "w", zipfile.ZIP_DEFLATED) as z:
    for root, _, files in os.walk(d + "/R"):
        for f in files:
            p = os.path.join(root, f)
            z.write(p, os.path.relpath(p, d))
for mode, ext in (("w", "tar"), ("w:gz", "tar.gz")):
    with tarfile.open(d + "/R." + ext, mode) as t:
        t.add(d + "/R", arcname="R")
PY
for ext in zip tar tar.gz; do
	if "$CP" analyze "$tmp/R.$ext" >"$tmp/A.json" 2>"$tmp/err" && cmp -s "$tmp/R.json" "$tmp/A.json"; then ok; else bad "R.$ext: $(cat "$tmp/err")"; fi
done
printf 'not gzip' >"$tmp/bad.tar.gz"
"$CP" analyze "$tmp/bad.tar.gz" >"$tmp/o" 2>"$tmp/e"
[ $? -eq 2 ] && [ ! -s "$tmp/o" ] && grep -q "bad.tar.gz: not a tar, gzip'd tar or zip archive" "$tmp/e" && ok || bad "not gzip: $(cat "$tmp/e")"
printf '\037\213\010\000garbage' >"$tmp/cut.tar.gz"
"$CP" analyze "$tmp/cut.tar.gz" >"$tmp/o" 2>"$tmp/e"
[ $? -eq 2 ] && [ ! -s "$tmp/o" ] && grep -q "cut.tar.gz: the gzip stream" "$tmp/e" && ok || bad "cut gzip: $(cat "$tmp/e")"
# crashpulse's own pulse.csv: decelerations positive, no header fields
echo '{"model":"eidv","speed_kmh":56,"pulse":true}' | "$CP" run - >"$tmp/run.json"
echo '{"model":"eidv","speed_kmh":56,"pulse":true}' | "$CP" run - --csv >"$tmp/pulse.csv"
if "$CP" analyze "$tmp/pulse.csv" >"$tmp/pc.json" 2>"$tmp/err"; then ok; else bad "analyze pulse.csv: $(cat "$tmp/err")"; fi
python3 - "$tmp/run.json" "$tmp/pc.json" <<'PY' && ok || bad "pulse.csv figures"
import json, sys
r, a = (json.load(open(f)) for f in sys.argv[1:])
m, v = r["metrics"], a["vehicle"]
travel = m["max_vehicle_travel_m"]
dv = 56 + m["rebound_velocity_kmh"]
e1, e2 = abs(v["dynamic_crush_m"] / travel - 1), abs(v["delta_v_kmh"] / dv - 1)
print("pulse.csv: crush %.5f vs travel %.5f m (%.2f %%), delta-v %.3f vs %.3f km/h (%.3f %%), OLC %.3f vs %.3f g"
      % (v["dynamic_crush_m"], travel, 100 * e1, v["delta_v_kmh"], dv, 100 * e2, v["olc_g"], m["olc_g"]))
ok = (a["test"]["Impact velocity"] == "56" and v["channel"] == "10VEHC000000ACXP" and e1 < 5e-3 and
      e2 < 5e-3 and abs(v["olc_g"] / m["olc_g"] - 1) < 5e-3 and a["warnings"] == [])
sys.exit(0 if ok else 1)
PY
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
