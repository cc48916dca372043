#!/bin/sh
# A stand-in `sacct -n -X -P -o JobID,State -j ID[,ID]` for the test
# cluster, answering from its real job completion log (jobcomp/filetxt,
# JobCompLoc in $SLURM_CONF) in sacct's own parsable format,
# "ARRAYID_TASK|STATE".  Slurm 22.05's `sacct --completion` reads that
# log but cannot map array tasks (it says "Unknown type ArrayJobId" and
# prints raw job ids), and accounting proper needs slurmdbd, so this is
# how run_slurm.sh drives the executor's sacct path on one node.
ids=
while [ $# -gt 0 ]; do
	case "$1" in
	-j) ids=$2; shift ;;
	esac
	shift
done
log=$(sed -n 's/^JobCompLoc=//p' "${SLURM_CONF:?}")
[ -r "$log" ] || { echo "sacct: no completion log" >&2; exit 1; }
awk -v ids=",$ids," '
{
	a = t = st = ""
	for (i = 1; i <= NF; i++) {
		split($i, kv, "=")
		if (kv[1] == "ArrayJobId") a = kv[2]
		else if (kv[1] == "ArrayTaskId") t = kv[2]
		else if (kv[1] == "JobState") st = kv[2]
	}
	if (a != "" && index(ids, "," a ","))
		print a "_" t "|" st
}' "$log"
