#!/usr/bin/env bash
# Hostile-client tests of crashpulsed over real HTTP on loopback: slow
# bodies, decompression bombs, unauthenticated uploads, CSRF, duplicate
# channel codes and a bounded repeat of the probe's loads
# (tests/api/test_hostile.py).
set -u
cd "$(dirname "$0")"
exec python3 test_hostile.py "$@"
