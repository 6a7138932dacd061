#!/bin/bash
# The alpha search's re-ranking, measured (alpha_search.hpp): per blade and K, the full optimal
# volume at the alpha the search picks without re-ranking (--rerank 0) and with it (default), at
# alpha 0 (Euclidean k-means), and the mvse baseline at alpha 0; on the main job's mesh cloud.
# Usage: scripts/rerank_study.sh [BIN_DIR] (default build/bin). Prints a Markdown table.
set -euo pipefail
B=${1:-build/bin}
here=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
vol() { "$B/fg-fit" -q "$@" | python3 -c "import json, sys; print(repr(json.load(sys.stdin)['total_volume']))"; }
echo "| blade | K | rerank 0: alpha, volume | rerank 2: alpha, volume | alpha 0 | mvse (alpha 0) | mvse / rerank 2 |"
echo "|---|---|---|---|---|---|---|"
for m in rotor37_blade rotor67_blade; do
  "$B/fg-sample" -q --mesh-vertices --max-edge 0.002 "$here/testdata/$m.stl" > "$T/cloud.ply"
  for k in 2 4 6 8; do
    "$B/fg-cluster" -q -k $k --seed 1 --rerank 0 "$T/cloud.ply" > "$T/r0.ply"
    "$B/fg-cluster" -q -k $k --seed 1 "$T/cloud.ply" > "$T/r2.ply"
    "$B/fg-cluster" -q -k $k --seed 1 --alpha 0 "$T/cloud.ply" > "$T/a0.ply"
    a_r0=$(grep -a -o 'cluster k [0-9]* alpha [^ ]*' "$T/r0.ply" | cut -d' ' -f5)
    a_r2=$(grep -a -o 'cluster k [0-9]* alpha [^ ]*' "$T/r2.ply" | cut -d' ' -f5)
    v_r0=$(vol "$T/r0.ply"); v_r2=$(vol "$T/r2.ply"); v_a0=$(vol "$T/a0.ply"); v_mv=$(vol --method mvse "$T/a0.ply")
    echo "| $m | $k | $a_r0, $v_r0 | $a_r2, $v_r2 | $v_a0 | $v_mv | $(python3 -c "print(f'{$v_mv/$v_r2:.3f}')") |"
  done
done
