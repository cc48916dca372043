#!/usr/bin/env bash
# Issue 11 through the daemon over real HTTP on loopback
# (tests/api/test_trust.py).
set -u
cd "$(dirname "$0")"
exec python3 test_trust.py
