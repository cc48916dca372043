#!/usr/bin/env bash
# The report rated against a stored test in the daemon (SPEC 13) over
# real HTTP on loopback (tests/api/test_rating.py).
set -u
cd "$(dirname "$0")"
exec python3 test_rating.py
