#!/usr/bin/env bash
# `crashpulse correlate` (SPEC 13, ISO/TS 18571) on a simulated result,
# its export as an ISO-MME test, and two-column CSV signals made from its
# pulse: identical (every score 1 to rounding: the grids differ by the
# export's 50 ms before impact), scaled by 1.02 (corridor 1 since
# 0.02 |C| < 0.05 max|C|; slope (2 - 0.02) / 2 = 0.99; phase 1), shifted
# 5 ms (phase (n_eps - 50) / n_eps, n_eps = floor(0.2 N)); then bad input
# (exit 2, nothing on stdout).  Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
CP=${BUILD:-build}/crashpulse
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

echo '{"model":"eidv","speed_kmh":56,"pulse":true}' | "$CP" run - >"$tmp/r.json"
echo '{"model":"eidv","speed_kmh":56}' | "$CP" run - >"$tmp/rnp.json"
"$CP" export "$tmp/r.json" --isomme "$tmp/T" || bad "export"
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
p = json.load(open(d + "/r.json"))["pulse"]
def put(name, k, shift):
    with open(d + "/" + name, "w") as f:
        f.write("time_s,value[g]\n")
        a = [-x for x in p["vehicle_decel_g"]]
        n = len(a)
        for i, t in enumerate(p["t_s"]):
            j = i - shift
            f.write("%r,%r\n" % (t, k * (a[j] if 0 <= j < n else 0.0)))
put("same.csv", 1, 0)
put("scaled.csv", 1.02, 0)
put("shifted.csv", 1, 50)
PY

rate() {  # REF EVAL [args] -> the JSON in $tmp/out.json
	"$CP" correlate "$@" >"$tmp/out.json" 2>"$tmp/err"
}
check() {  # python expression on d (the output)
	python3 -c "import json,sys; d=json.load(open('$tmp/out.json')); sys.exit(0 if ($1) else 1)" ||
		{ bad "$2: $(cat "$tmp/out.json")"; return; }
	ok
}

for ev in "$tmp/r.json" "$tmp/rnp.json" "$tmp/same.csv"; do
	rate "$tmp/T" "$ev" && check 'all(abs(d[k] - 1) < 1e-9 for k in ("corridor","phase","magnitude","slope","overall")) and d["grade"] == "excellent"' \
		"identical $(basename "$ev")" || bad "identical $(basename "$ev") exit"
done
rate "$tmp/T" "$tmp/scaled.csv" &&
	check 'd["corridor"] == 1 and d["phase"] == 1 and abs(d["slope"] - 0.99) < 1e-6 and 0.96 - 1e-9 <= d["magnitude"] <= 1' "scaled" ||
	bad "scaled exit"
rate "$tmp/T" "$tmp/shifted.csv" &&
	check 'd["samples"] == 2001 and abs(d["phase_shift_s"] - 0.005) < 1e-12 and abs(d["phase"] - 350/400) < 1e-12 and abs(d["overall"] - (0.4*d["corridor"] + 0.2*(d["phase"]+d["magnitude"]+d["slope"]))) < 1e-12' "shifted" ||
	bad "shifted exit"
rate "$tmp/same.csv" "$tmp/r.json" && check 'abs(d["overall"] - 1) < 1e-9 and d["evaluated_channel"] == "10VEHC000000ACXP"' "a signal as the reference" ||
	bad "signal reference exit"
rate "$tmp/T" "$tmp/r.json" --channel 11CHST0000H3ACXP --cfc 180 &&
	check 'abs(d["overall"] - 1) < 1e-9 and d["reference_channel"] == "11CHST0000H3ACXP"' "occupant channel, CFC 180" || bad "--channel exit"

# bad input: exit 2, a message, nothing on stdout
expect2() {
	"$CP" correlate "$@" >"$tmp/o" 2>"$tmp/e"
	rc=$?
	[ $rc -eq 2 ] && [ ! -s "$tmp/o" ] && grep -q -- "$X" "$tmp/e" && ok || bad "correlate $* -> $rc: $(cat "$tmp/e")"
}
X="needs REFERENCE and EVALUATED" expect2 "$tmp/T"
X="--cfc" expect2 "$tmp/T" "$tmp/r.json" --cfc 90
X="matches no channel" expect2 "$tmp/T" "$tmp/r.json" --channel 11HEAD0000H3ACXP
X="16-character" expect2 "$tmp/T" "$tmp/r.json" --channel XX
printf 'time_s,value[m]\n0,1\n0.001,2\n0.002,2\n' >"$tmp/metres.csv"
X="not the same quantity" expect2 "$tmp/metres.csv" "$tmp/r.json"
printf 'time_s,value\n0,1\nx,2\n' >"$tmp/badnum.csv"
X="badnum.csv line 3" expect2 "$tmp/T" "$tmp/badnum.csv"
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
