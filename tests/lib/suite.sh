# tests/lib/suite.sh - sourced by the shell suites that drive crashpulsed:
# the pass/fail counters (a failure named on stderr) and the wait for a
# daemon started with --listen 127.0.0.1:0 to log the port it took.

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
