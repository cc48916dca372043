#!/usr/bin/env bash
# Result points and their runs through the daemon over real HTTP on loopback
# (tests/api/test_points.py).
set -u
cd "$(dirname "$0")"
exec python3 test_points.py
