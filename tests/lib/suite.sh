# tests/lib/suite.sh - sourced by the shell suites that drive crashpulsed:
# the pass/fail counters (a failure named on stderr), the check for the
# daemon and a temp folder cleaned up on exit, and the wait for a daemon
# started with --listen 127.0.0.1:0 to log the port it took.

pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
check() { if eval "$1"; then ok; else bad "$2"; fi; }

# wait_port LOG [TRIES]: the port of the daemon that logs to LOG, waited
# for TRIES x 50 ms (default 600); sets port and url; 0 once it listens.
wait_port() {
	local log=$1 tries=${2:-600}
	port=
	for _ in $(seq "$tries"); do
		port=$(sed -nE 's|.*listening on http://127\.0\.0\.1:([0-9]+)/.*|\1|p' "$log" | tail -n 1)
		[ -n "$port" ] && break
		sleep 0.05
	done
	url=http://127.0.0.1:$port
	[ -n "$port" ]
}

# need_daemon NAME: $D (crashpulsed) and curl, else a failed suite; then a
# temp folder $tmp, removed on exit with the daemon $pid stopped.
need_daemon() {
	if [ ! -x "$D" ] || ! command -v curl >/dev/null; then
		echo "$1: $D or curl missing"
		echo "0 passed, 1 failed"
		exit 1
	fi
	tmp=$(mktemp -d)
	pid=
	trap suite_cleanup EXIT
}
suite_cleanup() {
	[ -n "$pid" ] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
	rm -rf "$tmp"
}

# nowall FILE: the JSON document in FILE with its wall_s dropped, keys
# sorted: what two runs of one problem must agree on byte for byte.  A
# file that does not read says so with its name, so two never compare
# equal by both being unreadable.
nowall() {
	"${PY:-/usr/bin/python3}" -c "import json,sys; d=json.load(open(sys.argv[1])); d.pop('wall_s', None); print(json.dumps(d, sort_keys=True))" "$1" 2>/dev/null ||
		echo "unreadable JSON: $1"
}
