#!/usr/bin/env bash
# Web front end tests: static-file safety with curl, then the views in real
# Chromium (Debian's package) through playwright-core (browser.mjs), then a
# newcomer's path on a daemon of its own from `make run` (newcomer.mjs).
# Starts its own crashpulsed on a free loopback port with a temporary
# database, stops it at the end, prints "N passed, N failed".  Screenshots
# of every view go to tests/web/screenshots/ (not committed).
set -u
cd "$(dirname "$0")/../.."
ROOT=$PWD
BUILD=${BUILD:-build}
D=$BUILD/crashpulsed
SUITE_VERBOSE=1
. tests/lib/suite.sh

need_daemon run_web
command -v node >/dev/null || { bad "node is missing (make deps-test)"; finish; }
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || { bad "no $CHROMIUM (make deps-test)"; finish; }
# npm ci from the lockfile when node_modules is missing or stale, and
# uPlot into web/vendor/
if ! make -s --no-print-directory web-assets >/dev/null; then
	bad "make web-assets"; finish
fi

if ! start_daemon "$tmp/web.db" "$tmp/daemon.log" --web "$ROOT/web" --workers 2 --quiet; then
	bad "crashpulsed did not start: $(head -c 400 "$tmp/daemon.log")"; finish
fi
URL=http://127.0.0.1:$port

# ---- static files: content types, caching, no way out of web/ ----
# status and headers of one request; curl --path-as-is keeps ".." as sent
get() { rm -f "$tmp/body"; curl -s -o "$tmp/body" -D "$tmp/hdr" -w '%{http_code}' --path-as-is "$@"; }
hdr() { sed -nE "s/^$1: *(.*)\r?$/\1/Ip" "$tmp/hdr" | tr -d '\r' | head -n 1; }

check_type() {
	local path=$1 want=$2 st ct
	st=$(get "$URL$path")
	ct=$(hdr Content-Type)
	if [ "$st" = 200 ] && [[ "$ct" == "$want"* ]] && [ -n "$(hdr Cache-Control)" ]; then
		ok "GET $path: 200 $ct, Cache-Control $(hdr Cache-Control)"
	else
		bad "GET $path: $st '$ct' Cache-Control '$(hdr Cache-Control)' (want 200 $want)"
	fi
}
check_type / "text/html"
check_type /index.html "text/html"
check_type /app.js "text/javascript"
check_type /view_run.js "text/javascript"
check_type /style.css "text/css"
check_type /favicon.svg "image/svg+xml"
check_type /vendor/uPlot.esm.js "text/javascript"
check_type /vendor/uPlot.min.css "text/css"

st=$(get "$URL/app.js"); etag=$(hdr ETag)
st2=$(get -H "If-None-Match: $etag" "$URL/app.js")
if [ -n "$etag" ] && [ "$st2" = 304 ] && [ ! -s "$tmp/body" ]; then ok "ETag $etag -> 304 on If-None-Match"
else bad "ETag '$etag', If-None-Match -> $st2"; fi
[ "$(hdr X-Content-Type-Options)" = nosniff ] && ok "static: X-Content-Type-Options nosniff" \
	|| bad "static: no X-Content-Type-Options nosniff"

st=$(get "$URL/no-such-file.js")
[ "$st" = 404 ] && ok "missing file -> 404" || bad "missing file -> $st"

# Every escape attempt must fail and never show a file from outside web/
# (the repo's Makefile, /etc/passwd).
for p in /../Makefile /web/../Makefile /%2e%2e/Makefile /%2E%2E/Makefile \
	/..%2fMakefile /..%2FMakefile /vendor/..%2f..%2fMakefile /vendor%2f..%2f..%2fMakefile \
	/%2e%2e%2f%2e%2e%2fetc%2fpasswd /..%5cMakefile /..\\Makefile /vendor/../../Makefile \
	/%252e%252e/Makefile /.%2e/Makefile /./../Makefile \
	//etc/passwd /%2fetc%2fpasswd /.gitignore /vendor/.. /../../../../../../etc/passwd; do
	st=$(get "$URL$p")
	if [ "$st" != 200 ] && ! grep -qE '^root:|^# crashpulse - build' "$tmp/body" 2>/dev/null; then
		ok "traversal $p -> $st"
	else
		bad "traversal $p -> $st: $(head -c 80 "$tmp/body")"
	fi
done
# A NUL byte must not cut the path short (index.html%00.js is not index.html).
st=$(get "$URL/index.html%00.js")
[ "$st" != 200 ] && ok "NUL in path /index.html%00.js -> $st" || bad "/index.html%00.js -> 200"
st=$(curl -s -o /dev/null -w '%{http_code}' -X POST -H 'Content-Type: application/json' -d '{}' "$URL/index.html")
case "$st" in 405|404) ok "POST /index.html -> $st" ;; *) bad "POST /index.html -> $st" ;; esac

# ---- one of each: fetch, SVG helper, tick step, palette; no guessed shapes ----
# only_in WHAT REGEX FILE: the pattern appears in web/*.js only in FILE
only_in() {
	local found
	found=$(grep -lE -- "$2" web/*.js | grep -vx "$3" | tr '\n' ' ')
	if [ -z "$found" ] && grep -qE -- "$2" "$3"; then ok "$1 only in $3"; else bad "$1 outside $3: $found"; fi
}
only_in 'fetch(' '\bfetch\(' web/api.js
only_in 'createElementNS' 'createElementNS' web/svg.js
only_in 'a tick step (10 ** floor(log10))' '10 \*\* Math\.floor\(Math\.log10' web/ticks.js
only_in "a colour literal ('#rrggbb')" "'#[0-9a-fA-F]{3,6}'" web/palette.js
# the response shapes are the encoders' (api/*.c), not guessed
guess=$(grep -nE 'job_id|design_factors|m\.parameters|\?\? *p\.evaluations|body\.simulations|body\.results|job\.canonical|per_speed|created_s\b|\.models \|\||\.items \|\|' web/*.js)
[ -z "$guess" ] && ok "no guessed response shapes in web/*.js" || bad "guessed response shapes: $guess"

# ---- the views in Chromium ----
mkdir -p tests/web/screenshots
node tests/web/browser.mjs "$URL/" tests/web/screenshots >"$tmp/browser.log" 2>&1
brc=$?
grep -vE '^[0-9]+ passed, [0-9]+ failed' "$tmp/browser.log"
line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$tmp/browser.log" | tail -n 1)
bp=$(echo "$line" | sed -nE 's/^([0-9]+) passed.*/\1/p')
bf=$(echo "$line" | sed -nE 's/.* ([0-9]+) failed.*/\1/p')
bp=${bp:-0} bf=${bf:-0}
[ $brc -ne 0 ] && [ "$bf" = 0 ] && bf=1
pass=$((pass + bp)); fail=$((fail + bf))

# ---- the newcomer's path: its own `make run` daemon and its own Chromium ----
node tests/web/newcomer.mjs tests/web/screenshots >"$tmp/newcomer.log" 2>&1
nrc=$?
grep -vE '^[0-9]+ passed, [0-9]+ failed' "$tmp/newcomer.log"
line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$tmp/newcomer.log" | tail -n 1)
np=$(echo "$line" | sed -nE 's/^([0-9]+) passed.*/\1/p')
nf=$(echo "$line" | sed -nE 's/.* ([0-9]+) failed.*/\1/p')
np=${np:-0} nf=${nf:-0}
[ $nrc -ne 0 ] && [ "$nf" = 0 ] && nf=1
pass=$((pass + np)); fail=$((fail + nf))

# stop the daemon: SIGTERM is a clean exit, and nothing from the sanitizers
if ! kill -0 "$pid" 2>/dev/null; then
	bad "crashpulsed died during the tests: $(tail -c 400 "$tmp/daemon.log")"
else
	stop_daemon TERM
	[ "$rc" = 0 ] && ok "crashpulsed exits 0 on SIGTERM" || bad "crashpulsed exit $rc on SIGTERM"
fi
if grep -qE 'Sanitizer|runtime error' "$tmp/daemon.log"; then
	bad "sanitizer report in the daemon log:"; grep -E -A8 'Sanitizer|runtime error' "$tmp/daemon.log" | head -n 30
fi
finish
