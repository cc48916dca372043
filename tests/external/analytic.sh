#!/bin/sh
# An analytic "solver" for the sequential strategy's test
# (tests/test_surrogate.c): minimise lambda1 + mu1 subject to
# lambda1 * mu1 >= 1 -- optimum lambda1 = mu1 = 1, objective 2.  Reads the
# design file ({"lambda1": x, "mu1": y}), prints the responses under
# metric names: hic15 = lambda1 + mu1, max_deformation_m = lambda1 * mu1.
exec awk '
function num(key,   s) {
	if (!match($0, "\"" key "\": *[-+0-9.eE]+")) return ""
	s = substr($0, RSTART, RLENGTH); sub(/^[^:]*: */, "", s); return s
}
{ v = num("lambda1"); if (v != "") x = v; v = num("mu1"); if (v != "") y = v }
END { printf "{\"hic15\": %.17g, \"max_deformation_m\": %.17g}\n", x + y, x * y }' "$1"
