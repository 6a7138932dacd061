#!/usr/bin/env bash
# Which sanitizer checks make the fit code slow (docs/robustness.md, CMakeLists.txt's
# FG_SANITIZE_FAST): in a sanitizer build folder that has fit_superellipsoid_test, rebuild only
# libenvelope/src/fit/min_volume_axes.cpp with each flag set below, relink the test, and time
# one test case (user CPU seconds). The object is rebuilt with the folder's own flags at the end.
# Usage: scripts/sanitizer_flags_bench.sh [BUILD_DIR]   (default build-asan-fast)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=$(cd "${1:-build-asan-fast}" && pwd)
CASE='*EveryPoint*/3'
CMD=$(python3 - "$BUILD/compile_commands.json" <<'PY'
import json, sys
print(next(c['command'] for c in json.load(open(sys.argv[1])) if c['file'].endswith('fit/min_volume_axes.cpp')))
PY
)
DIR=$(python3 - "$BUILD/compile_commands.json" <<'PY'
import json, sys
print(next(c['directory'] for c in json.load(open(sys.argv[1])) if c['file'].endswith('fit/min_volume_axes.cpp')))
PY
)
# The command without its sanitizer flags; each set is appended.
BASE=$(echo "$CMD" | sed -E 's/ -fsanitize[^ ]*//g; s/ -fno-sanitize[^ ]*//g')
run() {
  (cd "$DIR" && eval "$BASE $1")
  make -C "$BUILD" fit_superellipsoid_test >/dev/null
  local t
  t=$( { ASAN_OPTIONS=detect_leaks=0 /usr/bin/time -f '%U' "$BUILD/libenvelope/fit_superellipsoid_test" \
         --gtest_filter="$CASE" >/dev/null; } 2>&1 | tail -1)
  printf '%8s s  %s\n' "$t" "${1:-(no sanitizer)}"
}
run "-fsanitize=address,undefined -fno-sanitize-recover=all"
run "-fsanitize=address"
run "-fsanitize=address -fno-sanitize-address-use-after-scope"
run "-fsanitize=undefined -fno-sanitize-recover=all"
run "-fsanitize=undefined -fno-sanitize=null -fno-sanitize-recover=all"
run "-fsanitize=undefined -fno-sanitize=null,alignment,pointer-overflow -fno-sanitize-recover=all"
run "-fsanitize=address,undefined,float-cast-overflow -fno-sanitize=null,alignment,pointer-overflow -fno-sanitize-address-use-after-scope -fno-sanitize-recover=all"
run ""
(cd "$DIR" && eval "$CMD") && make -C "$BUILD" fit_superellipsoid_test >/dev/null  # the folder's own flags back
