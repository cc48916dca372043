#!/bin/sh
# A stand-in FE solver for tests/cli/run_external.sh: runs the real
# `crashpulse run` (a separate process) on the design point.
#   solver.sh CRASHPULSE DESIGN.json INDEX MODE
# MODE: ok (JSON on stdout), fail (exit 3 at index 2), hang (sleep at
# index 1), garbage (not JSON at index 4), csv (a CSV test in the work
# folder, nothing on stdout), flaky (fails the first try of index 0);
# for the run's confinement (each then answers as ok does): orphans
# (leaves two setsid'd process trees whose command lines carry $MARK),
# bgout (a background child holds stdout open for 300 s), sigs (writes
# its SigBlk/SigIgn lines to ../sigs-INDEX), spew (40 MiB on stderr),
# spewout (40 MiB on stdout at index 0, then answers as csv does).
set -e
cp="$1" design="$2" index="$3" mode="$4"
case "$mode:$index" in
fail:2) echo "solver: element 17 inverted" >&2; exit 3 ;;
hang:1) sleep 100 ;;
garbage:4) echo "*** termination due to negative volume ***"; exit 0 ;;
flaky:0) [ -e ../flaky-0 ] || { : >../flaky-0; exit 9; } ;;
orphans:*)
	for _ in 1 2; do
		setsid sh -c "(while :; do sleep 1; done; : $MARK) &
			while :; do sleep 1; done; : $MARK" \
			</dev/null >/dev/null 2>&1 &
	done ;;
bgout:*) sleep 300 & ;;
sigs:*) grep -E '^Sig(Blk|Ign):' /proc/self/status >"../sigs-$index" ;;
spew:*) head -c 41943040 /dev/zero | tr '\0' x >&2 ;;
spewout:0) head -c 41943040 /dev/zero | tr '\0' y ;;
esac
# the design file is a JSON object of design factors: the scenario's "design"
printf '{"model": "kamal_eidv", "vehicle_mass_kg": 1500, "speed_kmh": 56, "design": %s}\n' \
	"$(cat "$design")" >scenario.json
if [ "$mode" = csv ] || [ "$mode" = spewout ]; then
	# columns by name from the run's CSV header; the test's X axes point
	# forward, so a deceleration is a negative acceleration
	"$cp" run scenario.json --csv | awk -F, '
NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
	  print "time,10VEHC000000ACXP[g],11HEAD0000H3ACXP[g],11HEAD0000H3ACYP[g],11HEAD0000H3ACZP[g]"; next }
{ printf "%s,%.10g,%.10g,0,0\n", $c["t_s"], -$c["vehicle_decel_g"], -$c["occupant_decel_g"] }' >test.csv
	exit 0
fi
exec "$cp" run scenario.json
