# tests/lib/suite.sh - sourced by every shell suite (tests/*/run_*.sh):
# the pass/fail counters (a failure named on stderr) and the closing
# "N passed, N failed" line, a temp folder cleaned up on exit, and the one
# way a suite starts crashpulsed: on --listen 127.0.0.1:0, waiting for it
# to log the port it took, stopped on exit.
#
#   . tests/lib/suite.sh          counters: ok [WHAT], bad WHAT, check COND WHAT
#   need_tmp                      $tmp, removed on exit
#   need_daemon NAME              $D and curl, else a failed suite; need_tmp
#   start_daemon DB LOG [FLAGS]   $D on a free port: $pid, $port, $url
#   stop_daemon [SIGNAL]          stop $pid (SIGTERM), its exit status in $rc
#   finish                        the closing line; exit 0 only with no failure

pass=0 fail=0
# ok WHAT: counted, and said when SUITE_VERBOSE=1 (the web suite sets it)
ok() { pass=$((pass + 1)); [ "${SUITE_VERBOSE:-0}" = 1 ] && [ $# -gt 0 ] && echo "ok   $*"; return 0; }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
check() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }
finish() { echo "$pass passed, $fail failed"; [ "$fail" = 0 ]; exit $?; }

# need_tmp: a temp folder $tmp, removed on exit (with the daemons this
# suite started stopped first).  suite_on_exit, when a suite defines it,
# runs first (e.g. to stop a test cluster).
pid= tmp= suite_pids=()
need_tmp() {
	[ -n "$tmp" ] && return 0
	tmp=$(mktemp -d "${TMPDIR:-/tmp}/crashpulse-suite.XXXXXX")
	chmod 755 "$tmp"
	trap suite_cleanup EXIT
}
suite_cleanup() {
	local p
	if declare -F suite_on_exit >/dev/null; then suite_on_exit; fi
	# SIGTERM, then SIGKILL after 5 s: an exit never hangs on a daemon
	for p in "${suite_pids[@]}"; do
		kill "$p" 2>/dev/null || continue
		for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
		kill -KILL "$p" 2>/dev/null
		wait "$p" 2>/dev/null
	done
	[ -n "$tmp" ] && rm -rf "$tmp"
}

# need_daemon NAME: $D (crashpulsed, default $BUILD/crashpulsed) and curl,
# else a failed suite; then need_tmp.
need_daemon() {
	D=${D:-${BUILD:-build}/crashpulsed}
	if [ ! -x "$D" ] || ! command -v curl >/dev/null; then
		echo "$1: $D or curl missing"
		echo "0 passed, 1 failed"
		exit 1
	fi
	need_tmp
}

# wait_port LOG [TRIES]: the port of the daemon that logs to LOG, waited
# for TRIES x 50 ms (default 600); sets port and url; 0 once it listens.
# It gives up early when the daemon $pid has exited.
wait_port() {
	local log=$1 tries=${2:-600}
	port=
	for _ in $(seq "$tries"); do
		port=$(sed -nE 's|.*listening on http://127\.0\.0\.1:([0-9]+)/.*|\1|p' "$log" | tail -n 1)
		[ -n "$port" ] && break
		[ -n "$pid" ] && ! kill -0 "$pid" 2>/dev/null && break
		sleep 0.05
	done
	url=http://127.0.0.1:$port
	[ -n "$port" ]
}

# start_daemon DB LOG [FLAGS...]: $D --listen 127.0.0.1:0 --db DB FLAGS,
# its stderr in LOG (emptied first); $pid, $port and $url; 0 once it
# listens.  Every daemon started so is stopped on exit.
start_daemon() {
	local db=$1 log=$2
	shift 2
	: >"$log"
	"$D" --listen 127.0.0.1:0 --db "$db" "$@" 2>>"$log" &
	pid=$!
	suite_pids+=("$pid")
	wait_port "$log"
}

# stop_daemon [SIGNAL]: stop $pid (default TERM; KILL for a crash) and
# wait for it; its exit status in $rc; pid emptied.
stop_daemon() {
	rc=
	[ -n "$pid" ] || return 0
	kill "-${1:-TERM}" "$pid" 2>/dev/null
	wait "$pid" 2>/dev/null
	rc=$?
	pid=
}

# nowall FILE: the JSON document in FILE with its wall_s dropped, keys
# sorted: what two runs of one problem must agree on byte for byte.  A
# file that does not read says so with its name, so two never compare
# equal by both being unreadable.
nowall() {
	"${PY:-/usr/bin/python3}" -c "import json,sys; d=json.load(open(sys.argv[1])); d.pop('wall_s', None); print(json.dumps(d, sort_keys=True))" "$1" 2>/dev/null ||
		echo "unreadable JSON: $1"
}
