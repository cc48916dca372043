#!/usr/bin/env bash
# CI step after make test (called by .ci/run): make docker-test, saying
# plainly when this machine cannot run a Docker engine.  Ends with an
# "N passed, N failed" line either way; exits non-zero only when the image
# or the container failed a check.
set -u
cd "$(dirname "$0")/.."
echo "== make docker-test: image on a local Debian base, container on loopback =="
# What make docker-test runs, called directly to keep test.sh's exit code
# (3: no engine), which make would turn into 2.
make --no-print-directory web-assets && bash docker/test.sh
rc=$?
if [ "$rc" -eq 3 ]; then
	echo "docker-test: NOT RUN: the Docker engine (dockerd) cannot be started on this machine"
	echo "0 passed, 0 failed"
	exit 0
fi
exit "$rc"
