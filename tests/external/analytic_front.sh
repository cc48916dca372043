#!/bin/sh
# An analytic "solver" with two objectives for the sequential strategy's
# test (tests/test_surrogate.c): minimise lambda1 and mu1 subject to
# lambda1 * mu1 >= 1 -- the Pareto front is mu1 = 1 / lambda1.  Reads the
# design file ({"lambda1": x, "mu1": y}), prints the responses under
# metric names: peak_vehicle_decel_g = lambda1, hic36 = mu1,
# max_deformation_m = lambda1 * mu1.
exec awk '
function num(key,   s) {
	if (!match($0, "\"" key "\": *[-+0-9.eE]+")) return ""
	s = substr($0, RSTART, RLENGTH); sub(/^[^:]*: */, "", s); return s
}
{ v = num("lambda1"); if (v != "") x = v; v = num("mu1"); if (v != "") y = v }
END { printf "{\"peak_vehicle_decel_g\": %.17g, \"hic36\": %.17g, \"max_deformation_m\": %.17g}\n", x, y, x * y }' "$1"
