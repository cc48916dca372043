#!/usr/bin/env bash
# Progress of a multi-speed optimisation on stderr, through the CLI
# (issue 11): it names the speed being solved.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}/crashpulse
. tests/lib/suite.sh
need_tmp

cat >"$tmp/speeds.json" <<'JSON'
{"model": "bl", "speeds_kmh": [30, 60], "speed_kmh": 30, "algorithm": "ga",
 "variables": {"k_L": [50000, 200000]}, "objectives": ["hic15"], "population": 6,
 "generations": 1, "seed": 1, "constraints": [{"metric": "max_deformation_m", "max": 0.6}]}
JSON
# the progress on stderr names the speed being solved (the first
# generation is reported at once, the end always)
"$B" optimize "$tmp/speeds.json" >/dev/null 2>"$tmp/speeds.prog"
if grep -q "^optimize: speed 1/2  generation" "$tmp/speeds.prog" &&
   grep -q "^optimize: speed 2/2  generation" "$tmp/speeds.prog"; then ok; else bad "progress per speed: $(head -c 400 "$tmp/speeds.prog")"; fi

# a one-speed surrogate study's stages are its phases, not speeds
# (issue 25: it said "speed 1/3")
cat >"$tmp/surr.json" <<'JSON'
{"model": "eidv", "speed_kmh": 56, "variables": {"mu2": [0.1, 0.9]},
 "objectives": ["hic15"], "algorithm": "sqp", "strategy": "surrogate",
 "surrogate": {"design": {"type": "full-factorial", "points": 3, "seed": 1}, "surface": "quadratic", "verify": true}}
JSON
"$B" optimize "$tmp/surr.json" >/dev/null 2>"$tmp/surr.prog"
if grep -q "^optimize: optimum on the surfaces (2/3)" "$tmp/surr.prog" && ! grep -q "speed [0-9]/" "$tmp/surr.prog"; then
	ok "surrogate progress names its phases"
else bad "surrogate progress: $(head -c 400 "$tmp/surr.prog")"; fi

finish
