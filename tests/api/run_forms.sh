#!/usr/bin/env bash
# Both spellings of variables and vehicle forces through the daemon over real HTTP on loopback
# (tests/api/test_forms.py).
set -u
cd "$(dirname "$0")"
exec python3 test_forms.py
