#!/usr/bin/env bash
# parallel.sh MESH_DIR OUT_DIR [SSH_LOGINS]: the batch through GNU parallel. Without SSH_LOGINS
# it runs here (":" is GNU parallel's name for the local machine); with e.g. "8/host1,8/host2"
# it runs the same job lines on those hosts, each of which needs this checkout (same path) and
# a build in build/bin. Ends with the summary CSV.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?mesh folder}; out=${2:?output folder}; logins=${3:-:}
pipelines/jobs.sh "$dir" "$out" | parallel --halt never -j "${JOBS:-2}" -S "$logins" --wd "$PWD" {}
python3 scripts/batch_summary.py "$out" > "$out/summary.csv.tmp" && mv "$out/summary.csv.tmp" "$out/summary.csv"
