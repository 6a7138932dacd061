#!/usr/bin/env bash
# Installs dependencies (if missing) and builds everything into build/ (Release, -j2).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
BUILD=${FG_BUILD_DIR:-build}
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${FG_JOBS:-2}" 2>&1 | grep -v -E '^\[ *[0-9]+%\]|^Consolidate|^-- ' || true
test "${PIPESTATUS[0]}" -eq 0
