#!/usr/bin/env bash
# timeit.sh TIMING_FILE 'shell pipeline': runs the pipeline with bash -o pipefail and writes its
# wall time as JSON to TIMING_FILE. Timings live in their own files so outputs stay byte-identical.
set -euo pipefail
out=$1; shift
start=$(date +%s%N)
bash -o pipefail -c "$*"
end=$(date +%s%N)
tmp=$(mktemp "$(dirname "$out")/.timing.XXXXXX")
printf '{"wall_s": %s}\n' "$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.6f", (b - a) / 1e9 }')" > "$tmp"
mv "$tmp" "$out"
