#!/usr/bin/env bash
# A finished surrogate study's kriging or RBF surface at other points
# through the daemon (tests/api/test_predict.py).
set -u
cd "$(dirname "$0")"
exec python3 test_predict.py
