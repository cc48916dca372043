#!/usr/bin/env bash
# Integration tests of crashpulsed over real HTTP on loopback
# (tests/api/test_api.py).  Installs the OpenAPI validator from the
# committed lockfile on first use.
set -u
cd "$(dirname "$0")"
if [ ! -d node_modules ] && command -v npm >/dev/null; then
	npm ci --no-audit --no-fund --loglevel=error >&2 || echo "npm ci failed" >&2
fi
exec python3 test_api.py
