#!/usr/bin/env bash
# jobs.sh MESH_DIR OUT_DIR [K]: the batch job list, one shell command per mesh (.stl .obj .ply
# .off .gltf .glb), sorted, for any engine that runs command lines (run from the repository root):
#   pipelines/jobs.sh testdata out/batch | xargs -P 2 -I{} sh -c {}
#   pipelines/jobs.sh testdata out/batch | parallel -j 2                # this machine
#   pipelines/jobs.sh testdata out/batch | parallel -S host1,host2 --wd . # over SSH (pipelines/parallel.sh)
#   sbatch --array=1-$(pipelines/jobs.sh testdata out/batch | wc -l) pipelines/slurm.sbatch
# Each job writes OUT_DIR/NAME/ (pipelines/envelope_one.sh); then
#   python3 scripts/batch_summary.py OUT_DIR > OUT_DIR/summary.csv
set -euo pipefail
dir=${1:?mesh folder}; out=${2:?output folder}; k=${3:-6}
dir=${dir%/}; out=${out%/}
[ -d "$dir" ] || { echo "error: $dir: not a folder" >&2; exit 2; }
find "$dir" -maxdepth 1 -type f \( -name '*.stl' -o -name '*.obj' -o -name '*.ply' -o -name '*.off' \
  -o -name '*.gltf' -o -name '*.glb' \) | LC_ALL=C sort | while read -r mesh; do
  name=$(basename "${mesh%.*}")
  printf 'pipelines/envelope_one.sh %q %q %s\n' "$mesh" "$out/$name" "$k"
done
