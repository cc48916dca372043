#!/usr/bin/env bash
# Calibration to a measured test (issue "measured crash tests in"): a bl
# crash simulated with a known structure stiffness k_L = 130 kN/m is
# written as an ISO-MME test (vehicle channel in m/s^2, 10 kHz, 10 ms of
# pre-trigger, seeded Gaussian noise of 1 g), then `crashpulse calibrate`
# fits k_L of a bl model started at 100 kN/m to it:
#   - to the pulse (CFC 60 on both sides): k_L within 1.5 % of 130 kN/m;
#   - to the test's dynamic crush (a scalar figure): within 5 % -- bl's
#     crush at 50 km/h is held mostly by its cubic term, so 1 mm of crush
#     (what 1 g of noise leaves in the double integral) is 2 % of k_L;
#   - a missing test, an unknown figure and a bad CFC: exit 2 naming the
#     field.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

echo '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true,"end_time_s":0.2}' \
	| "$B" run - >"$tmp/truth.json" || bad "the true run"
python3 - "$tmp/truth.json" "$tmp/T" <<'PY'
import json, os, random, sys
r = json.load(open(sys.argv[1]))
t, a = r["pulse"]["t_s"], r["pulse"]["vehicle_decel_g"]
out = sys.argv[2]
os.makedirs(os.path.join(out, "Channel"), exist_ok=True)
rnd = random.Random(7)
dt, pre = t[1] - t[0], 100
vals = [0.0] * pre + [-g * 9.81 for g in a]
vals = [v + rnd.gauss(0, 9.81) for v in vals]
def write(p, lines):
    open(p, "w", encoding="latin-1", newline="").write("\r\n".join(lines) + "\r\n")
write(os.path.join(out, "T.mme"), ["Data format edition number  :1.6",
      "Name of the test            :generated bl k_L 130 kN/m", "Impact velocity             :50"])
write(os.path.join(out, "Channel", "T.chn"), ["Number of channels          :1",
      "Name of channel 001         :10VEHC000000ACXP / vehicle X"])
write(os.path.join(out, "Channel", "T.001"), ["Name of the channel         :vehicle X",
      "Channel code                :10VEHC000000ACXP", "Unit                        :m/s**2",
      "Time of first sample        :%.10g" % (-pre * dt), "Sampling interval           :%.10g" % dt,
      "Number of samples           :%d" % len(vals)] + ["%.8g" % v for v in vals])
PY
[ -f "$tmp/T/T.mme" ] && ok || bad "test written"

fit() {   # fit TARGET-JSON -> prints the fitted k_L
	cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "variables": {"k_L": {"min": 50000, "max": 200000, "start": 100000}},
 "cases": [{"speed_kmh": 50, "targets": [$1]}], "max_evaluations": 200}
JSON
	"$B" calibrate "$tmp/p.json" --quiet --workers 1 2>"$tmp/err" |
		python3 -c "import sys,json; r=json.load(sys.stdin); print(r['variables']['k_L'])"
}
near() { python3 -c "import sys; sys.exit(0 if abs($1 - $2) <= $3 * $2 else 1)"; }

k=$(fit "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\", \"cfc\": 60}")
if [ -n "$k" ] && near "$k" 130000 0.015; then ok; else bad "pulse fit: k_L $k, want 130000 within 1.5 % ($(head -c 300 "$tmp/err"))"; fi
echo "calib-test: pulse fit k_L = $k N/m (true 130000)"
k=$(fit "{\"quantity\": \"dynamic_crush_m\", \"test\": \"$tmp/T\"}")
if [ -n "$k" ] && near "$k" 130000 0.05; then ok; else bad "crush fit: k_L $k, want 130000 within 5 % ($(head -c 300 "$tmp/err"))"; fi
echo "calib-test: dynamic crush fit k_L = $k N/m (true 130000)"

expect2() {  # expect2 TARGET FIELD WHAT
	cat >"$tmp/p.json" <<JSON
{"model": "bl", "speed_kmh": 50, "variables": {"k_L": [50000, 200000]},
 "cases": [{"speed_kmh": 50, "targets": [$1]}]}
JSON
	"$B" calibrate "$tmp/p.json" --quiet >/dev/null 2>"$tmp/err"
	rc=$?
	if [ $rc -eq 2 ] && grep -q "$2" "$tmp/err"; then ok; else bad "$3: exit $rc, $(head -c 200 "$tmp/err")"; fi
}
expect2 "{\"quantity\": \"pulse\", \"test\": \"$tmp/nope\"}" "targets\[0\].test\|nope" "a missing test"
expect2 "{\"quantity\": \"hic15\", \"test\": \"$tmp/T\"}" "not a test figure" "an unknown test figure"
expect2 "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\", \"cfc\": 70}" "cfc" "CFC 70"
expect2 "{\"quantity\": \"pulse\", \"test\": \"$tmp/T\", \"channel\": \"10HEAD0000H3ACXP\"}" "channel" "a channel the test lacks"
finish
