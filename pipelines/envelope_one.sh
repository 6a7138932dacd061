#!/usr/bin/env bash
# envelope_one.sh MESH OUTDIR [K]: one batch job: the envelope chain and its verification for
# one mesh, into OUTDIR/{cloud.ply,clustered.ply,envelope.json,verify.json} (byte-identical
# across runs) and OUTDIR/timing.json (wall time, fg-fit solve time, fg-verify run time).
# A plain command, so make -j, xargs -P, GNU parallel over SSH or a Slurm array can all run it.
# K is per blade: a mesh of several separate parts (a sector) gets K clusters per part (fg-cluster
# --k-per-part; single blades K). Environment: BIN (tools, default build/bin), SEED (default 1),
# SCALE (default 1), K (default 6),
# SAMPLE_ARGS (fg-sample flags; unset: --mesh-vertices --max-edge 0.002, as Makefile.examples),
# CLUSTER_ARGS (extra fg-cluster flags, default none).
# Exit status: 0 when every step ran and the envelope covers the mesh; 1 when every step ran but
# coverage is below 1 (verify.json is kept and the batch summary lists the mesh as 'uncovered');
# 2 (or the failing tool's code) when a step failed: nothing of this job is left but a FAILED file.
set -euo pipefail
mesh=$1; out=$2; k=${3:-${K:-6}}
BIN=${BIN:-build/bin}; SEED=${SEED:-1}; SCALE=${SCALE:-1}
# Unset SAMPLE_ARGS: the main job's mesh cloud (so a plain xargs/parallel run matches make batch).
read -r -a sample_args <<< "${SAMPLE_ARGS-"--mesh-vertices --max-edge 0.002"}"
read -r -a cluster_args <<< "${CLUSTER_ARGS:-}"
mkdir -p "$out"
rm -f "$out"/{cloud.ply,clustered.ply,envelope.json,verify.json,timing.json,timing-fit.json,timing-verify.json,FAILED}
fail() {
  rc=$1; shift
  echo "error: $mesh: $*" >&2
  rm -f "$out"/{cloud.ply,clustered.ply,envelope.json,verify.json,timing-fit.json,timing-verify.json}
  printf '%s\n' "$*" > "$out/FAILED"
  exit "$rc"
}
start=$(date +%s%N)
"$BIN/fg-sample" "$mesh" --scale "$SCALE" "${sample_args[@]}" --seed "$SEED" -q -o "$out/cloud.ply" || fail $? "fg-sample failed"
"$BIN/fg-cluster" "$out/cloud.ply" -k "$k" --k-per-part --alpha search "${cluster_args[@]}" --seed "$SEED" -q \
  -o "$out/clustered.ply" || fail $? "fg-cluster failed"
"$BIN/fg-fit" "$out/clustered.ply" --timing "$out/timing-fit.json" -q -o "$out/envelope.json" || fail $? "fg-fit failed"
rc=0
"$BIN/fg-verify" --mesh "$mesh" --scale "$SCALE" --envelope "$out/envelope.json" --seed "$SEED" -q \
  -r "$out/verify.json" --timing "$out/timing-verify.json" --require-coverage 1.0 || rc=$?
if [ "$rc" -ne 0 ] && { [ "$rc" -ne 1 ] || [ ! -s "$out/verify.json" ]; }; then fail "$rc" "fg-verify failed"; fi
end=$(date +%s%N)
fit_s=$(sed -n 's/.*"solve_time_s": *\([0-9.eE+-]*\).*/\1/p' "$out/timing-fit.json")
verify_s=$(tr -d ' \n' < "$out/timing-verify.json" | sed -n 's/.*"seconds":\([0-9.eE+-]*\).*/\1/p')
printf '{"mesh": "%s", "k": %s, "wall_s": %s, "fit_solve_s": %s, "verify_s": %s}\n' "$mesh" "$k" \
  "$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.6f", (b - a) / 1e9 }')" "${fit_s:-null}" "${verify_s:-null}" \
  > "$out/timing.json"
rm -f "$out/timing-fit.json" "$out/timing-verify.json"
exit $rc
