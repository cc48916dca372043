# fixtures.sh - sourced by the client suites: a bl crash with a known
# structure stiffness k_L = 130 kN/m at 50 km/h written as an ISO-MME test
# and tarred ($tmp/bl130.tar): a calibration that starts at 100 kN/m must
# find 130 kN/m again (noise-free, so within 0.5 %).
make_test_tar() {
	local cp=${BUILD:-build}/crashpulse
	echo '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true}' | "$cp" run - >"$tmp/bl130.json" &&
		"$cp" export "$tmp/bl130.json" --isomme "$tmp/BL130" &&
		tar -cf "$tmp/bl130.tar" -C "$tmp" BL130
}

# tally LOG: add a client's "N passed, N failed" and show its lines
tally() {
	grep -vE '^[0-9]+ passed, [0-9]+ failed' "$1"
	local line p f
	line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$1" | tail -n 1)
	p=$(echo "$line" | sed -nE 's/^([0-9]+) passed.*/\1/p')
	f=$(echo "$line" | sed -nE 's/.* ([0-9]+) failed.*/\1/p')
	[ -z "$line" ] && f=1
	pass=$((pass + ${p:-0})); fail=$((fail + ${f:-0}))
}
