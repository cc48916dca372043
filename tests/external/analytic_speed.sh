#!/bin/sh
# An analytic "solver" whose constraint scatters with the impact speed,
# for the reliability test of tests/test_surrogate.c: reads the design
# file ({"lambda1": x, "mu1": y, "speed_kmh": v}) and prints hic15 =
# lambda1 + mu1 and max_deformation_m = lambda1 * mu1 + (v - 56) / 56.
exec awk '
function num(key,   s) {
	if (!match($0, "\"" key "\": *[-+0-9.eE]+")) return ""
	s = substr($0, RSTART, RLENGTH); sub(/^[^:]*: */, "", s); return s
}
{ v = num("lambda1"); if (v != "") x = v; v = num("mu1"); if (v != "") y = v
  v = num("speed_kmh"); if (v != "") s = v }
END { printf "{\"hic15\": %.17g, \"max_deformation_m\": %.17g}\n", x + y, x * y + (s - 56) / 56 }' "$1"
