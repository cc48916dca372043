#!/usr/bin/env bash
# Docs that cannot drift (issue 25):
#  - every ```sh / ```bash block of README.md and docs/*.md runs on a fresh
#    daemon (127.0.0.1, a free port put in place of :8080) in a fresh
#    folder, and exits 0; a "$ command" session's output has the shape
#    shown; a block marked <!-- not run: REASON --> is skipped with its
#    reason (tests/docs/docblocks.py);
#  - docs/daemon.md's route table is server/routes.c's, its flag tables
#    `crashpulsed --help`'s (tests/docs/tables.py);
#  - `make run PORT=… DB=…` serves on that port with that database.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
ROOT=$PWD
BUILD=${BUILD:-build}
PY=/usr/bin/python3
SUITE_VERBOSE=1
. tests/lib/suite.sh
need_daemon run_docs

# tally LOG: add a sub-check's "N passed, N failed" and show its lines
tally() {
	grep -vE '^[0-9]+ passed, [0-9]+ failed' "$1"
	local line p f
	line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$1" | tail -n 1)
	p=$(echo "$line" | sed -nE 's/^([0-9]+) passed.*/\1/p')
	f=$(echo "$line" | sed -nE 's/.* ([0-9]+) failed.*/\1/p')
	[ -z "$line" ] && f=1
	pass=$((pass + ${p:-0})); fail=$((fail + ${f:-0}))
}

# ---- the tables of docs/daemon.md ----
"$BUILD/crashpulsed" --help >"$tmp/help.txt" 2>&1
$PY tests/docs/tables.py routes server/routes.c docs/daemon.md >"$tmp/routes.log"; tally "$tmp/routes.log"
$PY tests/docs/tables.py flags "$tmp/help.txt" docs/daemon.md >"$tmp/flags.log"; tally "$tmp/flags.log"

# ---- make run PORT=… DB=… ----
mport=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
setsid make -s --no-print-directory run BUILD="$BUILD" PORT="$mport" DB="$tmp/run.db" RUN_FLAGS=--quiet \
	>"$tmp/makerun.log" 2>&1 </dev/null &
mpid=$!
up=
for _ in $(seq 200); do
	curl -sf "http://127.0.0.1:$mport/healthz" >/dev/null 2>&1 && { up=1; break; }
	kill -0 "$mpid" 2>/dev/null || break
	sleep 0.1
done
kill -TERM -- -"$mpid" 2>/dev/null; wait "$mpid" 2>/dev/null
if [ -n "$up" ] && [ -s "$tmp/run.db" ] && grep -q "127.0.0.1:$mport/" "$tmp/makerun.log"; then
	ok "make run PORT=$mport DB=\$tmp/run.db serves there"
else
	bad "make run PORT=$mport DB=...: $(head -c 400 "$tmp/makerun.log")"
fi

# ---- every command block ----
if ! start_daemon "$tmp/docs.db" "$tmp/daemon.log" --workers 2 --quiet --web "$ROOT/web"; then
	bad "crashpulsed did not start: $(head -c 400 "$tmp/daemon.log")"; finish
fi
mkdir -p "$tmp/work"
for d in build tests docs web; do ln -s "$ROOT/$d" "$tmp/work/$d"; done
cp -r "$ROOT/clients" "$tmp/work/clients"   # a pip install builds in it: a copy
[ "$BUILD" != build ] && { rm "$tmp/work/build"; ln -s "$ROOT/$BUILD" "$tmp/work/build"; }
# optim.md's examples name problem.json: a small problem
cat >"$tmp/work/problem.json" <<'J'
{"model": "eidv", "speed_kmh": 56, "variables": {"mu2": [0.1, 0.9]},
 "objectives": ["hic15", "max_deformation_m"], "algorithm": "nsga2", "population": 8, "generations": 3, "seed": 1}
J
BUILD=$BUILD $PY tests/docs/docblocks.py run "$port" "$tmp/work" README.md docs/*.md >"$tmp/blocks.log" 2>&1
tally "$tmp/blocks.log"
finish
