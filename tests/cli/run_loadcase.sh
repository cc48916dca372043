#!/usr/bin/env bash
# Load cases beyond the rigid wall (SPEC 12, issue 21) through the CLI:
# bad input exits 2 naming the field; the default (and an explicit
# rigid_barrier) keeps today's id; a canonical scenario re-parses to the
# same id; the results carry partner.metrics, collision and the pulse's
# velocity arrays; momentum of the two sides closes (the 0.1 kg contact
# plate aside: 5e-4 of the initial; the C test holds 1e-6 with it); a twin head-on equals
# the rigid wall's metrics (1e-4).
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

expect_bad() {
	local json=$1 field=$2
	printf '%s' "$json" >"$tmp/in.json"
	timeout 20 "$CP" run "$tmp/in.json" >"$tmp/out" 2>"$tmp/err"
	local rc=$?
	if [ $rc -ne 2 ]; then bad "exit $rc (want 2) for: ${json:0:90}"; return; fi
	if ! grep -qF -- "$field" "$tmp/err"; then bad "message does not name '$field' for ${json:0:90}: $(cat "$tmp/err")"; return; fi
	if [ -s "$tmp/out" ]; then bad "stdout not empty for ${json:0:80}"; return; fi
	ok
}

B='"model":"bl","speed_kmh":56'
expect_bad "{$B,\"load_case\":{\"type\":\"wall\"}}" "'load_case.type'"
expect_bad "{$B,\"load_case\":{\"type\":\"moving_barrier\",\"mass_kg\":0}}" "'load_case.mass_kg' must be in (0, 1e8]"
expect_bad "{$B,\"load_case\":{\"type\":\"moving_barrier\",\"mass_kg\":-5}}" "'load_case.mass_kg'"
expect_bad "{$B,\"load_case\":{\"type\":\"moving_barrier\",\"mass_kg\":2e8}}" "'load_case.mass_kg'"
expect_bad "{$B,\"load_case\":{\"type\":\"moving_barrier\"}}" "'load_case.mass_kg' is required"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\"},\"overlap\":0}}" "'load_case.overlap'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\"},\"overlap\":1.01}}" "'load_case.overlap'"
expect_bad "{$B,\"load_case\":{\"type\":\"rigid_barrier\",\"overlap\":0.5}}" "'load_case.overlap' does not apply"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\"}}" "'load_case.partner' is required"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"xx\"}}}" "'load_case.partner.model'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"eidv\",\"design\":{\"mu9\":1}}}}" "'load_case.partner.design.mu9'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\",\"params\":{\"k_L\":-1}}}}" "'load_case.partner.params.k_L'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\",\"vehicle_mass_kg\":5}}}" "'load_case.partner.vehicle_mass_kg'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\",\"colour\":1}}}" "'load_case.partner.colour'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\",\"structure\":{\"unloading\":\"soft\"}}}}" "'load_case.partner.structure.unloading'"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\"}}" "'load_case.face' is required"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\",\"face\":\"xdb\"}}" "unknown preset 'xdb'"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\",\"face\":{\"force_deflection_n\":[[0.1,1e5],[0.05,2e5]],\"unloading_slope_n_per_m\":1e8,\"mass_kg\":20}}}" "'load_case.face.force_deflection_n[1]'"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\",\"face\":{\"force_deflection_n\":[[0.1,-1]],\"unloading_slope_n_per_m\":1e8,\"mass_kg\":20}}}" "'load_case.face.force_deflection_n[0]'"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\",\"face\":{\"force_deflection_n\":[[0.1,1e5]],\"unloading_slope_n_per_m\":1e5,\"mass_kg\":20}}}" "'load_case.face.unloading_slope_n_per_m'"
expect_bad "{$B,\"load_case\":{\"type\":\"deformable_barrier\",\"face\":\"odb\",\"mass_kg\":5}}" "'load_case.mass_kg' does not apply"
expect_bad "{$B,\"structure\":{\"unloading\":\"plasticky\"}}" "'structure.unloading'"
expect_bad "{$B,\"structure\":{\"unloading_slope_n_per_m\":1e7}}" "'structure.unloading_slope_n_per_m' needs"
expect_bad "{$B,\"structure\":{\"unloading\":\"plastic\",\"unloading_slope_n_per_m\":-1}}" "'structure.unloading_slope_n_per_m'"
expect_bad '{"model":"kamal","speed_kmh":56,"structure":{"unloading":"plastic"}}' "'structure'"
expect_bad '{"model":"kamal","speed_kmh":56,"load_case":{"type":"deformable_barrier","face":"odb","overlap":1.5}}' "'load_case.overlap'"

# ids: the default and an explicit rigid_barrier / elastic structure are today's
id() { printf '%s' "$1" | "$CP" run - 2>/dev/null | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'; }
i0=$(id "{$B}")
i1=$(id "{$B,\"load_case\":{\"type\":\"rigid_barrier\"}}")
i2=$(id "{$B,\"structure\":{\"unloading\":\"elastic\"}}")
check '[ -n "$i0" ] && [ "$i0" = "$i1" ] && [ "$i0" = "$i2" ]' "default ids stay ($i0 $i1 $i2)"
i3=$(id "{$B,\"structure\":{\"unloading\":\"plastic\"}}")
check '[ -n "$i3" ] && [ "$i3" != "$i0" ]' "a plastic structure has its own id"

# canonical re-parse: same id, for each load case
for lc in '{"type":"vehicle","speed_kmh":40,"partner":{"model":"eidv","vehicle_mass_kg":2400,"structure":{"unloading":"plastic"}},"overlap":0.8}' \
	  '{"type":"moving_barrier","mass_kg":1400,"speed_kmh":50,"face":"mpdb","overlap":0.5}' \
	  '{"type":"moving_barrier","mass_kg":1e7}' \
	  '{"type":"deformable_barrier","face":"odb","overlap":0.4}'; do
	printf '%s' "{$B,\"load_case\":$lc}" | "$CP" run - >"$tmp/r.json" 2>/dev/null
	python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["scenario"]))' "$tmp/r.json" >"$tmp/canon.json"
	"$CP" run "$tmp/canon.json" >"$tmp/r2.json" 2>/dev/null
	check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); sys.exit(0 if a[\"id\"]==b[\"id\"] and a[\"scenario\"]==b[\"scenario\"] else 1)' $tmp/r.json $tmp/r2.json" "canonical re-parse keeps the id: ${lc:0:50}"
	check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1])); c=a[\"collision\"]; sys.exit(0 if \"partner\" in a and all(k in c for k in (\"closing_speed_kmh\",\"delta_v_kmh\",\"final_velocity_kmh\",\"energy_absorbed_j\",\"restitution\",\"ees_kmh\")) else 1)' $tmp/r.json" "collision figures present: ${lc:0:50}"
done

# a vehicle partner: partner metrics, the pulse arrays, momentum, closing speed
printf '%s' "{\"model\":\"eidv\",\"speed_kmh\":56,\"pulse\":true,\"load_case\":{\"type\":\"vehicle\",\"speed_kmh\":56,\"partner\":{\"model\":\"bl\",\"vehicle_mass_kg\":2400}}}" | "$CP" run - >"$tmp/v.json" 2>/dev/null
check "python3 - $tmp/v.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
c, p = r['collision'], r['pulse']
ok = r['partner']['model'] == 'bl' and r['partner']['metrics']['hic15'] > 0
ok &= abs(c['closing_speed_kmh'] - 112) < 1e-9
n = len(p['t_s'])
ok &= all(len(p[k]) == n for k in ('vehicle_velocity_kmh', 'occupant_velocity_kmh', 'partner_decel_g', 'partner_velocity_kmh'))
ok &= abs(p['vehicle_velocity_kmh'][0] - 56) < 1e-9 and abs(p['partner_velocity_kmh'][0] + 56) < 1e-9
# momentum of both sides (eidv 1615.7 kg with occupant and bumper, bl 2400 + 65.7)
ms, mp = 1500 + 65.7 + 50, 2400 + 65.7
p0 = ms * 56 - mp * 56
p1 = ms * c['final_velocity_kmh']['vehicle'] + mp * c['final_velocity_kmh']['partner']
# the 0.1 kg contact plate keeps the rest (measured 1.7e-4: it is
# left between the separated fronts at ~80 km/h)
ok &= abs(p1 - p0) <= 5e-4 * abs(p0)
ok &= abs(ms * c['delta_v_kmh']['vehicle'] - mp * c['delta_v_kmh']['partner']) <= 5e-4 * ms * c['delta_v_kmh']['vehicle']
sys.exit(0 if ok else 1)
PY" "vehicle partner: metrics, pulse arrays, momentum"

# twin head-on = the rigid wall (every metric within 1e-4)
printf '%s' "{\"model\":\"iv\",\"speed_kmh\":56}" | "$CP" run - >"$tmp/w.json" 2>/dev/null
printf '%s' "{\"model\":\"iv\",\"speed_kmh\":56,\"load_case\":{\"type\":\"vehicle\",\"speed_kmh\":56,\"partner\":{\"model\":\"iv\"}}}" | "$CP" run - >"$tmp/t.json" 2>/dev/null
check "python3 - $tmp/w.json $tmp/t.json <<'PY'
import json, sys
w, t = (json.load(open(f))['metrics'] for f in sys.argv[1:3])
bad = [k for k, v in w.items() if isinstance(v, float) and k != 'energy_balance_error'
       and abs(t[k] - v) > 1e-4 * max(abs(v), 1e-6)]
sys.exit(1 if bad else 0)
PY" "twin head-on = the rigid wall's metrics"
# kamal offset and a kamal partner's own vehicle file (docs/load_cases.md):
# a member's lateral_share outside [0, 1] (or not a number) is a 400 naming
# it, for the subject's vehicle and the partner's; a vehicle file on a
# partner that takes none names load_case.partner.vehicle
VEH=$(cat models/data/kamal.json)
vehset() { python3 -c 'import json,sys; v=json.load(open("models/data/kamal.json")); exec(sys.argv[1]); print(json.dumps(v))' "$1"; }
K='"model":"kamal","speed_kmh":56'
MP='"load_case":{"type":"moving_barrier","mass_kg":1400,"speed_kmh":50,"face":"mpdb","overlap":0.5}'
expect_bad "{$K,$MP,\"vehicle\":$(vehset 'v["members"]["F2"]["lateral_share"]=1.5')}" "'vehicle.members.F2.lateral_share' must be a number in [0, 1]"
expect_bad "{$K,$MP,\"vehicle\":$(vehset 'v["members"]["F6"]["lateral_share"]=-0.1')}" "'vehicle.members.F6.lateral_share'"
expect_bad "{$K,$MP,\"vehicle\":$(vehset 'v["members"]["F1"]["lateral_share"]="half"')}" "'vehicle.members.F1.lateral_share'"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"kamal\",\"vehicle\":$(vehset 'v["members"]["F4"]["lateral_share"]=2')}}}" "'load_case.partner.vehicle.members.F4.lateral_share' must be a number in [0, 1]"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"kamal\",\"vehicle\":$(vehset 'del v["masses_kg"]["body"]')}}}" "'load_case.partner.vehicle.masses_kg.body' is required"
expect_bad "{$B,\"load_case\":{\"type\":\"vehicle\",\"partner\":{\"model\":\"bl\",\"vehicle\":$VEH}}}" "'load_case.partner.vehicle': model 'bl' takes no vehicle data"
# overlap 1 with lateral shares = today's kamal (no overlap, no shares),
# bit for bit; overlap < 1 runs (it was refused) and its energy closes
SH='v["members"]["F3"]["lateral_share"]=0; v["members"]["F6"]["lateral_share"]=0.5'
for lc in '{"type":"moving_barrier","mass_kg":1400,"speed_kmh":50,"face":"mpdb"}' \
	  '{"type":"vehicle","speed_kmh":50,"partner":{"model":"bl","vehicle_mass_kg":2400}}'; do
	printf '%s' "{$K,\"load_case\":$lc}" | "$CP" run - >"$tmp/k0.json" 2>/dev/null
	printf '%s' "{$K,\"load_case\":${lc%\}},\"overlap\":1},\"vehicle\":$(vehset "$SH")}" | "$CP" run - >"$tmp/k1.json" 2>/dev/null
	printf '%s' "{$K,\"load_case\":${lc%\}},\"overlap\":0.5},\"vehicle\":$(vehset "$SH")}" | "$CP" run - >"$tmp/k5.json" 2>/dev/null
	check "python3 - $tmp/k0.json $tmp/k1.json $tmp/k5.json <<'PY'
import json, sys
a, b, c = (json.load(open(f)) for f in sys.argv[1:4])
ok = a['metrics'] == b['metrics'] and a['collision']['delta_v_kmh'] == b['collision']['delta_v_kmh']
ok &= c['collision']['overlap'] == 0.5 and abs(c['metrics']['energy_balance_error']) <= 1e-5
ok &= c['metrics']['max_deformation_m'] > a['metrics']['max_deformation_m']
ok &= c['scenario']['vehicle']['members']['F6']['lateral_share'] == 0.5
ok &= 'lateral_share' not in c['scenario']['vehicle']['members']['F1']
sys.exit(0 if ok else 1)
PY" "kamal: overlap 1 with lateral shares = today's run; overlap 0.5 runs, balance <= 1e-5, deeper crush (${lc:9:14})"
done
# a kamal partner with its own vehicle file: the default file gives the
# partner without one, bit for bit; a changed file changes the partner;
# its canonical scenario (the vehicle inside) re-runs to the same id
PV='"load_case":{"type":"vehicle","speed_kmh":56,"partner":{"model":"kamal"'
printf '%s' "{$B,$PV}}}" | "$CP" run - >"$tmp/p0.json" 2>/dev/null
printf '%s' "{$B,$PV,\"vehicle\":$VEH}}}" | "$CP" run - >"$tmp/p1.json" 2>/dev/null
printf '%s' "{$B,$PV,\"vehicle\":$(vehset 'v["members"]["F2"]["scale"]=0.5')}}}" | "$CP" run - >"$tmp/p2.json" 2>/dev/null
python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["scenario"]))' "$tmp/p2.json" | "$CP" run - >"$tmp/p3.json" 2>/dev/null
check "python3 - $tmp/p0.json $tmp/p1.json $tmp/p2.json $tmp/p3.json <<'PY'
import json, sys
a, b, c, d = (json.load(open(f)) for f in sys.argv[1:5])
ok = a['partner']['metrics'] == b['partner']['metrics'] and a['metrics'] == b['metrics']
ok &= c['partner']['metrics']['max_deformation_m'] > a['partner']['metrics']['max_deformation_m']
ok &= c['scenario']['load_case']['partner']['vehicle']['members']['F2']['scale'] == 0.5
ok &= d['id'] == c['id'] and d['metrics'] == c['metrics']
sys.exit(0 if ok else 1)
PY" "kamal partner with its own vehicle file: default file = no file; a softer F2 crushes deeper; canonical re-runs to the same id"

# optimisation across load cases: bad input names the field
expect_bad_opt() {
	local json=$1 field=$2
	printf '%s' "$json" >"$tmp/o.json"
	timeout 60 "$CP" optimize "$tmp/o.json" --quiet >"$tmp/out" 2>"$tmp/err"
	local rc=$?
	if [ $rc -ne 2 ]; then bad "optimize exit $rc (want 2) for: ${json:0:90}"; return; fi
	if ! grep -qF -- "$field" "$tmp/err"; then bad "optimize message does not name '$field': $(cat "$tmp/err")"; return; fi
	ok
}
O='"model":"eidv","speed_kmh":56,"algorithm":"ga","variables":{"mu2":[0.1,5]},"population":8,"generations":2'
C='"load_cases":[{"name":"FW56","speed_kmh":56},{"name":"VTV","speed_kmh":56,"load_case":{"type":"vehicle","speed_kmh":56,"partner":{"model":"bl","vehicle_mass_kg":2400}}}]'
expect_bad_opt "{$O,\"objectives\":[\"hic15\"],\"load_cases\":[{\"name\":\"A\",\"speed_kmh\":56},{\"name\":\"A\",\"speed_kmh\":50}]}" "'load_cases[1].name': 'A' is a duplicate"
expect_bad_opt "{$O,$C,\"objectives\":[\"hic15@ODB\"]}" "'objectives[0]': unknown load case 'ODB'"
expect_bad_opt "{$O,\"objectives\":[\"hic15@FW56\"]}" "'objectives[0]': unknown load case 'FW56' (the problem has no load_cases)"
expect_bad_opt "{$O,$C,\"objectives\":[{\"metric\":\"hic15\",\"over\":\"median\"}]}" "'objectives[0].over'"
expect_bad_opt "{$O,$C,\"objectives\":[\"hic15\"],\"constraints\":[{\"metric\":\"hic15@X\",\"max\":300}]}" "'constraints[0].metric': unknown load case 'X'"
expect_bad_opt "{$O,$C,\"objectives\":[\"hic15\"],\"speeds_kmh\":[40,56]}" "'load_cases' and 'speeds_kmh'"
expect_bad_opt "{$O,\"objectives\":[\"hic15\"],\"load_cases\":[{\"name\":\"M\",\"speed_kmh\":50,\"load_case\":{\"type\":\"moving_barrier\",\"mass_kg\":0}}]}" "load_cases[0].load_case.mass_kg"
expect_bad_opt "{$O,\"objectives\":[\"hic15\"],\"load_cases\":[{\"name\":\"bad name\",\"speed_kmh\":50}]}" "'load_cases[0].name'"

# the worst case, a single case and the mean each equal crashpulse run of
# the best design in each case (same code: bit for bit)
for obj in '{"metric":"hic15","over":"max"}' '"hic15@VTV"' '{"metric":"hic15","over":"mean"}'; do
	printf '%s' "{$O,$C,\"objectives\":[$obj],\"constraints\":[{\"metric\":\"max_deformation_m@FW56\",\"max\":0.6}]}" >"$tmp/o.json"
	timeout 120 "$CP" optimize "$tmp/o.json" --quiet >"$tmp/best.json" 2>/dev/null
	mu2=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["best"]["design"]["mu2"]))' "$tmp/best.json")
	h1=$(printf '%s' "{\"model\":\"eidv\",\"speed_kmh\":56,\"design\":{\"mu2\":$mu2}}" | "$CP" run - 2>/dev/null | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["metrics"]["hic15"]))')
	h2=$(printf '%s' "{\"model\":\"eidv\",\"speed_kmh\":56,\"design\":{\"mu2\":$mu2},\"load_case\":{\"type\":\"vehicle\",\"speed_kmh\":56,\"partner\":{\"model\":\"bl\",\"vehicle_mass_kg\":2400}}}" | "$CP" run - 2>/dev/null | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["metrics"]["hic15"]))')
	check "python3 - $tmp/best.json $h1 $h2 '$obj' <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))['best']
h1, h2, obj = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
ok = b['metrics']['hic15'] == max(h1, h2)      # a point's metrics: the worst case
ok &= b['feasible']
sys.exit(0 if ok else 1)
PY" "optimisation over load cases ($obj): best's worst-case hic15 = max of crashpulse run per case ($h1, $h2)"
done

# adaptive: the passive design, each case's own optimum and the gain; each
# value equals crashpulse run of that design in that case
expect_bad_opt "{$O,\"objectives\":[\"hic15\"],\"adaptive\":true}" "'adaptive' needs 'load_cases'"
expect_bad_opt "{${O/\"ga\"/\"nsga2\"},$C,\"objectives\":[\"hic15\",\"max_deformation_m\"],\"adaptive\":true}" "'adaptive' takes one objective"
expect_bad_opt "{$O,$C,\"objectives\":[\"hic15\"],\"adaptive\":1}" "'adaptive' must be true or false"
printf '%s' "{$O,$C,\"objectives\":[{\"metric\":\"hic15\",\"over\":\"max\"}],\"adaptive\":true}" >"$tmp/o.json"
timeout 300 "$CP" optimize "$tmp/o.json" --quiet >"$tmp/ad.json" 2>/dev/null
check "python3 - $tmp/ad.json $CP <<'PY'
import json, subprocess, sys
r = json.load(open(sys.argv[1]))
ad, cp = r['adaptive'], sys.argv[2]
lc = {'FW56': None, 'VTV': {'type': 'vehicle', 'speed_kmh': 56,
      'partner': {'model': 'bl', 'vehicle_mass_kg': 2400}}}
def hic(design, case):
    sc = {'model': 'eidv', 'speed_kmh': 56, 'design': design}
    if lc[case]:
        sc['load_case'] = lc[case]
    out = subprocess.run([cp, 'run', '-'], input=json.dumps(sc), capture_output=True, text=True)
    return json.loads(out.stdout)['metrics']['hic15']
ok = ad['objective'] == 'hic15' and ad['passive_design'] == r['best']['design']
ok &= [c['name'] for c in ad['cases']] == ['FW56', 'VTV']
for c in ad['cases']:
    ok &= c['passive'] == hic(ad['passive_design'], c['name'])
    ok &= c['own'] == hic(c['design'], c['name'])
    ok &= abs(c['gain'] - (c['passive'] - c['own'])) <= 1e-12 * abs(c['passive'])
sys.exit(0 if ok else 1)
PY" "adaptive: passive, own and gain per case = crashpulse run of each design"

# every result point reports each load case's metrics (its "cases"), and
# they equal crashpulse run of that case bit for bit: of the case's own
# scenario and of a scenario written by hand (model, speed, design,
# load_case); the point's metrics are the worst case of its rows.  Covers
# a front (nsga2), a two-phase result (hybrid: ga.best and best) and the
# adaptive cases' own optima.
for alg in nsga2 hybrid adaptive; do
	case $alg in
	nsga2) P="{${O/\"ga\"/\"nsga2\"},$C,\"objectives\":[\"hic15@FW56\",\"max_deformation_m\"]}" ;;
	hybrid) P="{${O/\"ga\"/\"hybrid\"},$C,\"objectives\":[\"hic15\"],\"max_iterations\":3}" ;;
	adaptive) P="{$O,$C,\"objectives\":[\"hic15\"],\"adaptive\":true}" ;;
	esac
	printf '%s' "$P" >"$tmp/o.json"
	timeout 300 "$CP" optimize "$tmp/o.json" --quiet >"$tmp/pc.json" 2>"$tmp/err"
	check "python3 - $tmp/pc.json $CP $alg <<'PY'
import json, subprocess, sys
r, cp, alg = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
lc = {'FW56': None, 'VTV': {'type': 'vehicle', 'speed_kmh': 56,
      'partner': {'model': 'bl', 'vehicle_mass_kg': 2400}}}
def run(sc):
    out = subprocess.run([cp, 'run', '-'], input=json.dumps(sc), capture_output=True, text=True)
    return json.loads(out.stdout)
pts = {'nsga2': lambda: r['front'], 'hybrid': lambda: [r['ga']['best'], r['best']],
       'adaptive': lambda: [r['best']] + r['adaptive']['cases']}[alg]()
n = 0
for p in pts:
    cs = p['cases']
    if [c['name'] for c in cs] != ['FW56', 'VTV']:
        sys.exit('case names %r' % [c['name'] for c in cs])
    for c in cs:
        hand = {'model': 'eidv', 'speed_kmh': 56, 'design': p['design']}
        if lc[c['name']]:
            hand['load_case'] = lc[c['name']]
        a, b = run(c['scenario']), run(hand)
        m = c['metrics']    # the scalar metrics (metric_names), each exactly
        if a['id'] != b['id'] or len(m) < 15 or c['valid'] != a['valid'] \\
           or any(a['metrics'][k] != v or b['metrics'][k] != v for k, v in m.items()):
            sys.exit('%s: case %s differs from crashpulse run' % (alg, c['name']))
        n += 1
    if 'metrics' in p and any(p['metrics'][k] != max(c['metrics'][k] for c in cs)
                              for k in ('hic15', 'max_deformation_m', 'peak_occupant_decel_g')):
        sys.exit('%s: a point\'s metrics are not the worst of its cases' % alg)
sys.exit(0 if n >= 4 else 1)
PY" "per-case metrics of every $alg result point = crashpulse run of each case, bit for bit ($(tail -c 200 $tmp/err))"
done
# the CSV of a front carries each case's columns (METRIC@CASE, valid@CASE)
# after the worst case's, the values the JSON's cases give
printf '%s' "{${O/\"ga\"/\"nsga2\"},$C,\"objectives\":[\"hic15@FW56\",\"max_deformation_m\"]}" >"$tmp/o.json"
timeout 300 "$CP" optimize "$tmp/o.json" --quiet >"$tmp/pc.json" 2>/dev/null
timeout 300 "$CP" optimize "$tmp/o.json" --quiet --csv >"$tmp/pc.csv" 2>/dev/null
check "python3 - $tmp/pc.json $tmp/pc.csv <<'PY'
import csv, json, sys
front = json.load(open(sys.argv[1]))['front']
rows = list(csv.DictReader(open(sys.argv[2])))
ok = len(rows) == len(front) > 0
for p, r in zip(front, rows):
    for c in p['cases']:
        ok &= r['valid@' + c['name']] == ('1' if c['valid'] else '0')
        for k, v in c['metrics'].items():
            ok &= float(r[k + '@' + c['name']]) == v
    ok &= float(r['hic15']) == p['metrics']['hic15']
sys.exit(0 if ok else 1)
PY" "optimisation CSV: each load case's columns = the JSON's cases"

# export --isomme carries the partner as test object 2: analyze reads its
# delta-v back (CFC 180 integral) as the pulse's partner velocity gives it
printf '%s' '{"model":"bl","speed_kmh":56,"pulse":true,"load_case":{"type":"vehicle","speed_kmh":56,"partner":{"model":"bl","vehicle_mass_kg":2400}}}' | "$CP" run - >"$tmp/x.json" 2>/dev/null
rm -rf "$tmp/mme"
"$CP" export "$tmp/x.json" --isomme "$tmp/mme" 2>/dev/null
"$CP" analyze "$tmp/mme" --vehicle 20VEHC000000ACXP --speed-kmh 56 >"$tmp/an.json" 2>/dev/null
check "python3 - $tmp/x.json $tmp/an.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))['pulse']['partner_velocity_kmh']
a = json.load(open(sys.argv[2]))['vehicle']
want = max(p) - p[0]
sys.exit(0 if a['channel'] == '20VEHC000000ACXP' and abs(a['delta_v_kmh'] - want) <= 5e-3 * want else 1)
PY" "export --isomme: the partner's channels read back (delta-v within 0.5 %)"

# a sweep grid over load_cases: every row equals crashpulse run of its case
cat >"$tmp/sw.json" <<'J'
{"model":"eidv","speed_kmh":56,"grid":{"mu2":[1,3],"load_cases":[{"name":"FW56","speed_kmh":56},{"name":"MPDB","speed_kmh":50,"load_case":{"type":"moving_barrier","mass_kg":1400,"speed_kmh":50,"face":"mpdb","overlap":0.5}}]}}
J
timeout 120 "$CP" sweep "$tmp/sw.json" --workers 1 >"$tmp/sw.out" 2>/dev/null
check "python3 - $tmp/sw.out $CP <<'PY'
import json, subprocess, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
cases = {'FW56': (56, None), 'MPDB': (50, {'type': 'moving_barrier', 'mass_kg': 1400, 'speed_kmh': 50, 'face': 'mpdb', 'overlap': 0.5})}
ok = len(rows) == 4 and [r['scenario']['load_case'] for r in rows] == ['FW56', 'MPDB', 'FW56', 'MPDB']
for r in rows:
    v, lc = cases[r['scenario']['load_case']]
    sc = {'model': 'eidv', 'speed_kmh': v, 'design': {'mu2': r['scenario']['design']['mu2']}}
    if lc:
        sc['load_case'] = lc
    o = json.loads(subprocess.run([sys.argv[2], 'run', '-'], input=json.dumps(sc), capture_output=True, text=True).stdout)
    ok &= o['id'] == r['id'] and o['metrics']['hic15'] == r['metrics']['hic15']
sys.exit(0 if ok else 1)
PY" "sweep over load_cases: rows = crashpulse run of each case (ids and metrics)"
printf '%s' '{"model":"bl","speed_kmh":56,"grid":{"speed_kmh":[40,50],"load_cases":[{"name":"A","speed_kmh":56}]}}' >"$tmp/sw2.json"
"$CP" sweep "$tmp/sw2.json" >/dev/null 2>"$tmp/err"; rc=$?
check "[ $rc = 2 ] && grep -q \"'grid.load_cases' and 'grid.speed_kmh'\" $tmp/err" "sweep: load_cases with a speed axis refused ($(head -c 120 $tmp/err))"
printf '%s' '{"model":"bl","speed_kmh":56,"grid":{"load_cases":[{"name":"A","speed_kmh":56},{"name":"A","speed_kmh":50}]}}' >"$tmp/sw3.json"
"$CP" sweep "$tmp/sw3.json" >/dev/null 2>"$tmp/err"; rc=$?
check "[ $rc = 2 ] && grep -q \"'grid.load_cases\\[1\\].name'\" $tmp/err" "sweep: duplicate case names refused ($(head -c 120 $tmp/err))"

# the example table of docs/load_cases.md is reproduced
check "timeout 600 python3 tests/cli/loadcase_example.py $CP docs/load_cases.md >$tmp/ex.out 2>&1" "docs/load_cases.md example table reproduced ($(cat $tmp/ex.out 2>/dev/null | head -c 80))"

finish
