#!/usr/bin/env bash
# The main job end to end on bundled data: dependencies, build, then Makefile.examples into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
make -f Makefile.examples "$@"
