#!/usr/bin/env bash
# The cost of a kriging fit (and, beside it, an rbf and a quadratic fit)
# at 30, 100 and 300 points of 4 variables (bench/surfaces.c).  Never fails.
set -u
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
echo "-- surfaces: one fit (hyperparameters, leave-one-out and 5-fold CV included), 4 variables --"
if [ ! -x "$BUILD/bench/surfaces" ]; then
	echo "surfaces: $BUILD/bench/surfaces missing (make binaries)"
	exit 0
fi
"$BUILD/bench/surfaces" 30 100 300
