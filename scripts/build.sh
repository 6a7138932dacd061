#!/usr/bin/env bash
# Installs dependencies (if missing) and builds everything into build/ (Release, -j2).
# Arguments are passed to cmake --build (e.g. --target fg-sample fg-fit: only those).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
BUILD=${FG_BUILD_DIR:-build}
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
set +e  # the build's own status, not grep's (grep fails when it filters every line)
cmake --build "$BUILD" -j"${FG_JOBS:-2}" "$@" 2>&1 | grep -v -E '^\[ *[0-9]+%\]|^Consolidate|^-- |^g?make\[[0-9]+\]: (Entering|Leaving) directory'
exit "${PIPESTATUS[0]}"
