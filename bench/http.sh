#!/usr/bin/env bash
# HTTP benchmark of crashpulsed over loopback with wrk (SPEC 6 / issue 3):
# cached GET /api/v1/simulations/{id}, uncached POST /api/v1/simulations
# (a distinct bl scenario per request), GET /healthz; RSS of the daemon
# before and after each run.  Targets on 2 cores: >= 20000 req/s cached
# GET, >= 2000 req/s uncached bl POST, RSS flat.  Prints figures; never
# fails the build (exit 0 unless the tools are missing).
#   BENCH_SECONDS (10)  BENCH_CONNS (64)  BENCH_THREADS (2)
set -u
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
SECS=${BENCH_SECONDS:-10}
CONNS=${BENCH_CONNS:-64}
THREADS=${BENCH_THREADS:-2}
if ! command -v wrk >/dev/null || [ ! -x "$BUILD/crashpulsed" ]; then
	echo "http: wrk or $BUILD/crashpulsed missing (make deps-bench build)"
	exit 0
fi
tmp=$(mktemp -d)
pid=
cleanup() {
	[ -n "$pid" ] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
	rm -rf "$tmp"
}
trap cleanup EXIT

"$BUILD/crashpulsed" --listen 127.0.0.1:0 --db "$tmp/bench.db" --quiet \
	${BENCH_DAEMON_ARGS:-} 2>"$tmp/log" &
pid=$!
. tests/lib/suite.sh    # wait_port
wait_port "$tmp/log" 100
if [ -z "${port:-}" ]; then
	echo "http: daemon did not start"; cat "$tmp/log"; exit 0
fi
rss() { awk '/^VmRSS/ {print $2}' "/proc/$pid/status"; }
id=$(curl -s "$url/api/v1/simulations" -H 'Content-Type: application/json' \
	-d '{"model":"bl","speed_kmh":50}' | sed -nE 's/.*"id":"([0-9a-f]{64})".*/\1/p')
[ -n "$id" ] || { echo "http: warm-up POST failed"; exit 0; }

cat >"$tmp/post.lua" <<'LUA'
-- A distinct bl scenario per request: thread k, request n -> speed
-- 56 + (k * 10^6 + n) * 1e-6 km/h (as bench/sims), never cached.
local counter = 0
tid = 0
local threads = {}
function setup(thread)
	thread:set("tid", #threads)
	table.insert(threads, thread)
end
function request()
	counter = counter + 1
	local v = 56 + ((tid or 0) * 1000000 + counter) * 1e-6
	local body = string.format('{"model":"bl","speed_kmh":%.6f}', v)
	return wrk.format("POST", "/api/v1/simulations",
		{["Content-Type"] = "application/json"}, body)
end
function done(summary, latency, requests)
	io.write(string.format("non2xx=%d\n", summary.errors.status))
end
LUA

run() { # name, target, wrk args...
	local name=$1 target=$2; shift 2
	local before after out rps p99 n errs
	before=$(rss)
	out=$(wrk -t"$THREADS" -c"$CONNS" -d"${SECS}s" --latency "$@" 2>&1)
	after=$(rss)
	rps=$(echo "$out" | awk '/^Requests\/sec/ {printf "%.0f", $2}')
	last_rps=$rps
	n=$(echo "$out" | awk '/requests in/ {print $1}')
	p99=$(echo "$out" | awk '$1 == "99%" {print $2}')
	errs=$(echo "$out" | sed -nE 's/^non2xx=([0-9]+)/\1/p')
	[ -n "$errs" ] || errs=$(echo "$out" | awk '/Non-2xx/ {print $NF}')
	printf 'http: %-34s %8s req/s  (%s requests, p99 %s, non-2xx %s; target %s)  RSS %s -> %s KiB\n' \
		"$name" "${rps:-?}" "${n:-?}" "${p99:-?}" "${errs:-0}" "$target" "$before" "$after"
}

echo "http: crashpulsed on $url, $(nproc) cores, wrk -t$THREADS -c$CONNS -d${SECS}s"
run "GET /healthz" "-" "$url/healthz"
run "GET /api/v1/simulations/{id} cached" ">= 20000" "$url/api/v1/simulations/$id"
quiet_rps=$last_rps
run "POST /api/v1/simulations uncached bl" ">= 2000" -s "$tmp/post.lua" "$url"
post_rps=$last_rps
run "GET /api/v1/simulations/{id} again" "RSS flat" "$url/api/v1/simulations/$id"
# The ceiling for uncached POSTs: the same simulations in-process on every
# core with no HTTP or database (bench/sims), measured now, beside it.
if [ -x "$BUILD/bench/sims" ]; then
	raw=$("$BUILD/bench/sims" bl 56 "$SECS" "$(nproc)" | sed -nE 's/.*runs_per_s=([0-9.]+).*/\1/p')
	post=$(echo "$post_rps" | tr -dc 0-9)
	[ -n "$raw" ] && [ -n "$post" ] && awk -v r="$raw" -v p="$post" 'BEGIN {
		printf "http: bl in-process on every core (bench/sims): %.0f sims/s; uncached POST reaches %.0f%% of it\n", r, 100 * p / r }'
fi
rows=$(curl -s "$url/api/v1/simulations?limit=1" | sed -nE 's/.*"total":([0-9]+).*/\1/p')
echo "http: rows stored $rows, database $(du -h "$tmp/bench.db"* | awk '{s = s $1 " "} END {print s}')"

# The daemon as `make run` starts it (access log on, one line a request,
# here to a file), on the same store: the cached GET again, and its ratio
# to the --quiet figure above (issue 12: within 10 %).
kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
pid=
"$BUILD/crashpulsed" --listen 127.0.0.1:0 --db "$tmp/bench.db" \
	${BENCH_DAEMON_ARGS:-} 2>"$tmp/log2" &
pid=$!
wait_port "$tmp/log2" 100
if [ -z "$port" ]; then
	echo "http: default-flags daemon did not start"; exit 0
fi
run "GET cached, default flags (log on)" "within 10 % of --quiet" "$url/api/v1/simulations/$id"
awk -v d="$last_rps" -v q="$quiet_rps" -v l="$(wc -l <"$tmp/log2")" 'BEGIN {
	if (q > 0) printf "http: cached GET default flags / --quiet = %.2f (target >= 0.90); %d log lines written\n", d / q, l }'
