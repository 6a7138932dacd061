#!/bin/bash
# How much the k-means seed decides the default chain's volume, with `fg-cluster --restarts-at
# zero` (restarts at alpha 0 only) and `zero-and-best` (the default: also at the searched
# alpha), side by side: per blade and seed, the final total volume (fg-fit default) and the
# chain's wall time (fg-cluster + fg-fit), on 20k points at K 6. The times are of one run each,
# interleaved; compare them within a row only.
# Usage: scripts/seed_study.sh [BIN_DIR] [SEEDS] (default build/bin, "1 2 3 4 5"). Prints Markdown.
set -euo pipefail
B=${1:-build/bin}
SEEDS=${2:-1 2 3 4 5}
here=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
run() {  # mode seed -> "volume seconds"
  local s e
  s=$(date +%s.%N)
  "$B/fg-cluster" -q -k 6 --seed "$2" --restarts-at "$1" "$T/cloud.ply" | "$B/fg-fit" -q --no-cover -o "$T/env.json"
  e=$(date +%s.%N)
  python3 -c "import json, sys; print('%.5g %.2f' % (json.load(open(sys.argv[1]))['total_volume'], $e - $s))" "$T/env.json"
}
echo "| blade | seed | zero: volume m^3 | zero: s | zero-and-best: volume m^3 | zero-and-best: s | zero-and-best / zero |"
echo "|---|---|---|---|---|---|---|"
for m in rotor37_blade rotor67_blade naca2410_blade naca4412_twisted_blade cascade3_naca2406; do
  "$B/fg-sample" -q --points 20000 --seed 1 "$here/testdata/$m.stl" > "$T/cloud.ply"
  for sd in $SEEDS; do
    read -r v0 t0 <<< "$(run zero "$sd")"
    read -r v1 t1 <<< "$(run zero-and-best "$sd")"
    echo "| $m | $sd | $v0 | $t0 | $v1 | $t1 | $(python3 -c "print(f'{$v1/$v0:.3f}')") |"
  done
done
