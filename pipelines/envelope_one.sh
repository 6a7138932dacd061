#!/usr/bin/env bash
# envelope_one.sh MESH OUTDIR [K]: one batch job: the envelope chain and its verification for
# one mesh, into OUTDIR/{cloud.ply,clustered.ply,envelope.json,verify.json,timing.json}.
# A plain command, so make -j, xargs -P, GNU parallel over SSH or a Slurm array can all run it.
# Environment: BIN (tools, default build/bin), SEED (default 1), SCALE (default 1), K default 6.
set -euo pipefail
mesh=$1; out=$2; k=${3:-${K:-6}}
BIN=${BIN:-build/bin}; SEED=${SEED:-1}; SCALE=${SCALE:-1}
mkdir -p "$out"
start=$(date +%s%N)
"$BIN/fg-sample" "$mesh" --scale "$SCALE" --seed "$SEED" -q -o "$out/cloud.ply"
"$BIN/fg-cluster" "$out/cloud.ply" -k "$k" --alpha search --seed "$SEED" -q -o "$out/clustered.ply"
"$BIN/fg-fit" "$out/clustered.ply" -q -o "$out/envelope.json"
rc=0
"$BIN/fg-verify" --mesh "$mesh" --scale "$SCALE" --envelope "$out/envelope.json" --seed "$SEED" -q \
  -r "$out/verify.json" --require-coverage 1.0 || rc=$?
end=$(date +%s%N)
printf '{"mesh": "%s", "k": %s, "wall_s": %s}\n' "$mesh" "$k" \
  "$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.6f", (b - a) / 1e9 }')" > "$out/timing.json"
exit $rc
