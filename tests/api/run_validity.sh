#!/usr/bin/env bash
# Validity (require_valid, the valid column) and a sweep job's "metrics" through the daemon over real HTTP on loopback
# (tests/api/test_validity.py).
set -u
cd "$(dirname "$0")"
exec python3 test_validity.py
