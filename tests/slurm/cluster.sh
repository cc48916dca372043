# A single-node Slurm for the tests, sourced by run_slurm.sh and
# bench/slurm.sh: slurm_up DIR brings up munged, slurmctld and slurmd as
# root with everything (key, socket, state, spool, logs) under DIR and
# exports SLURM_CONF; slurm_down stops every process it started.
# This host is the only node, CPUs=2, partition "debug", no cgroups
# (proctrack/linuxproc, task/none), no accounting database: the job
# completion log (jobcomp/filetxt) is what `sacct --completion` reads.

slurm_pids=()

slurm_free_port() {
	python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

slurm_up() {
	local d=$1 host ctl_port d_port
	host=$(hostname -s)
	mkdir -p "$d/munge" "$d/state" "$d/spool" "$d/log"
	chmod 700 "$d/munge"
	dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
	chmod 400 "$d/munge/munge.key"
	munged --force --socket="$d/munge/munge.socket" --key-file="$d/munge/munge.key" \
		--pid-file="$d/munge/munged.pid" --log-file="$d/log/munged.log" \
		--seed-file="$d/munge/munge.seed" || return 1
	for _ in $(seq 50); do [ -s "$d/munge/munged.pid" ] && break; sleep 0.1; done
	slurm_pids+=("$(cat "$d/munge/munged.pid")")
	ctl_port=$(slurm_free_port)
	d_port=$(slurm_free_port)
	cat >"$d/slurm.conf" <<CONF
ClusterName=crashpulse-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$d/log/jobcomp.txt
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MinJobAge=300
SlurmdTimeout=30
InactiveLimit=0
KillWait=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
	export SLURM_CONF=$d/slurm.conf
	slurmctld -f "$SLURM_CONF" -i || return 1
	for _ in $(seq 50); do [ -s "$d/slurmctld.pid" ] && break; sleep 0.1; done
	[ -s "$d/slurmctld.pid" ] && slurm_pids+=("$(cat "$d/slurmctld.pid")")
	slurmd -f "$SLURM_CONF" -N "$host" || return 1
	for _ in $(seq 50); do [ -s "$d/slurmd.pid" ] && break; sleep 0.1; done
	[ -s "$d/slurmd.pid" ] && slurm_pids+=("$(cat "$d/slurmd.pid")")
	# up once the node takes jobs
	for _ in $(seq 150); do
		sinfo -h -o %t 2>/dev/null | grep -Eq '^(idle|mix|alloc)' && return 0
		sleep 0.2
	done
	return 1
}

slurm_down() {
	local p
	for p in "${slurm_pids[@]}"; do
		kill "$p" 2>/dev/null
	done
	for p in "${slurm_pids[@]}"; do
		for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
		kill -9 "$p" 2>/dev/null
	done
	slurm_pids=()
}
