#!/usr/bin/env bash
# Progress of multi-stage jobs through the daemon over real HTTP on loopback
# (tests/api/test_progress.py).
set -u
cd "$(dirname "$0")"
exec python3 test_progress.py
