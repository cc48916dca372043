#!/usr/bin/env bash
# The store's write-fault flag over real HTTP on loopback
# (tests/api/test_store_faults.py).
set -u
cd "$(dirname "$0")"
exec python3 test_store_faults.py
