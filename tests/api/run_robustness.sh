#!/usr/bin/env bash
# Robustness studies through the daemon over real HTTP on loopback
# (tests/api/test_robustness.py).
set -u
cd "$(dirname "$0")"
exec python3 test_robustness.py
