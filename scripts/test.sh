#!/usr/bin/env bash
# The whole test suite: dependencies, build, then every test through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd "${FG_BUILD_DIR:-build}"
ctest --output-on-failure -j2 "$@"
