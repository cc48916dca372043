#!/usr/bin/env bash
# The layer rules of docs/architecture.md, checked on the tree, read from
# the doc itself (tests/layers/layers.py) so the doc cannot drift:
#  - its "Allowed directions" lists: a folder includes only the folders
#    and headers its bullets name, and every source folder has a line;
#  - its library-header rules (jansson.h, microhttpd.h, nlopt.h,
#    SUNDIALS, sqlite3.h only where the doc allows);
#  - with nm over the built objects ($BUILD/FOLDER/*.o): no link-level
#    cycle spans more than two files of one folder (file A uses a symbol
#    B defines and B, transitively, uses one A defines).  A cycle is a
#    failure (LAYERS_CYCLES_STRICT=0 only prints them, for a tree in the
#    middle of a restructuring);
#  - one error vocabulary (tests/layers/statuses.py): no literal HTTP
#    status outside common/err.h; no pthread.h and no file I/O in api/;
#  - a model file includes only <math.h>, <string.h>, <stddef.h>; no
#    model-name tests in api/.
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
STRICT=${LAYERS_CYCLES_STRICT:-1}
. tests/lib/suite.sh

cycles=0
verdicts() { # MODE [SCRIPT]: count the verdicts of layers.py (or SCRIPT)
	local line
	while IFS= read -r line; do
		case "$line" in
		"ok "*) ok ;;
		"FAIL "*) bad "${line#FAIL }" ;;
		"cycle "*)
			cycles=$((cycles + 1))
			if [ "$STRICT" = 1 ]; then bad "${line#cycle }"; else echo "cycle (not counted: LAYERS_CYCLES_STRICT=0) ${line#cycle }"; fi ;;
		*) bad "layers.py $1: $line" ;;
		esac
	done < <(python3 "${2:-tests/layers/layers.py}" "$1" "$BUILD" 2>&1; echo "exit $?" | grep -v '^exit 0$')
}
verdicts selftest
verdicts rules
verdicts headers
verdicts cycles
verdicts selftest tests/layers/statuses.py
verdicts check tests/layers/statuses.py
[ "$STRICT" = 1 ] || [ "$cycles" = 0 ] || echo "layers: $cycles link cycle(s) over two files; LAYERS_CYCLES_STRICT=1 counts them"

# a model file (one that defines a `struct model`) includes only <math.h>
# (and <string.h>, <stddef.h>) and its family's headers
found=$(for f in $(grep -l '^const struct model model_' models/*.c); do
	grep -HE '#include <' "$f" | grep -vE '<(math|string|stddef)\.h>'; done)
if [ -z "$found" ]; then ok; else bad "model files include more than math/string: $found"; fi

# no model-name string tests in api/
found=$(grep -nE 'str(n)?cmp\([^;]*(->id|model)[^;]*"(bl|id|iv|ed|eidv|evis|kamal|kamal_iv|kamal_eidv)"' api/*.c || true)
if [ -z "$found" ]; then ok; else bad "model-name tests in api/: $found"; fi

finish
