#!/usr/bin/env bash
# parallel.sh MESH_DIR OUT_DIR [SSH_LOGINS] [K]: the batch through GNU parallel (Debian package
# `parallel`). Without SSH_LOGINS it runs here (":" is GNU parallel's name for the local machine);
# with e.g. "8/host1,8/host2" it runs the same job lines (pipelines/jobs.sh) on those hosts, each
# of which needs this checkout at the same path and the tools in $BIN (default build/bin).
# Environment passed to every job: BIN, SEED, SCALE, SAMPLE_ARGS, CLUSTER_ARGS; JOBS (default 2)
# jobs per host when the login does not say. Paths are relative to the repository root.
# Ends with OUT_DIR/summary.csv and OUT_DIR/timing-summary.csv (scripts/batch_summary.py) and
# GNU parallel's job log OUT_DIR/timing-joblog.txt. Exit 0 when every job ran (meshes not fully
# covered are listed 'uncovered'), 1 when a job failed (listed 'failed').
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?mesh folder}; out=${2:?output folder}; logins=${3:-:}; k=${4:-6}
export BIN=${BIN:-build/bin} SEED=${SEED:-1} SCALE=${SCALE:-1} SAMPLE_ARGS=${SAMPLE_ARGS:-} CLUSTER_ARGS=${CLUSTER_ARGS:-}
mkdir -p "$out"
rc=0
pipelines/jobs.sh "$dir" "$out" "$k" | parallel --will-cite --halt never -j "${JOBS:-2}" -S "$logins" --wd "$PWD" \
  --env BIN --env SEED --env SCALE --env SAMPLE_ARGS --env CLUSTER_ARGS --joblog "$out/timing-joblog.txt" {} || rc=$?
python3 scripts/batch_summary.py "$out" --timing-csv "$out/timing-summary.csv" > "$out/summary.csv.tmp"
mv "$out/summary.csv.tmp" "$out/summary.csv"
# Job log columns: Seq Host Starttime JobRuntime Send Receive Exitval Signal Command.
failed=$(awk 'NR > 1 && ($7 > 1 || $8 != 0)' "$out/timing-joblog.txt" | wc -l)
if [ "$failed" -gt 0 ] || { [ "$rc" -ne 0 ] && [ ! -s "$out/timing-joblog.txt" ]; }; then
  echo "error: $dir: $failed batch job(s) failed (see $out/timing-joblog.txt)" >&2
  exit 1
fi
