#!/bin/sh
# A linear "solver" for the robustness test (tests/test_robustness.c):
# reads the design file ({"x": v, "y": w}) and prints hic15 = 3 + 2 x
# and hic36 = x + y.
exec awk '
function num(key,   s) {
	if (!match($0, "\"" key "\": *[-+0-9.eE]+")) return ""
	s = substr($0, RSTART, RLENGTH); sub(/^[^:]*: */, "", s); return s
}
{ v = num("x"); if (v != "") x = v; v = num("y"); if (v != "") y = v }
END { printf "{\"hic15\": %.17g, \"hic36\": %.17g}\n", 3 + 2 * x, x + y }' "$1"
