#!/usr/bin/env bash
# Regenerates the parametric blades in testdata/ with fg-scene (deterministic: same bytes).
# Usage: scripts/make-testdata.sh [bin dir, default build/bin]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-${FG_BIN:-build/bin}}
G="$BIN/fg-scene"
# One blade with the fg-scene defaults: NACA 2410, chord 0.1 m, span 0.2 m, hub at (0.5, 0, 0.2).
"$G" -o testdata/naca2410_blade.stl
# A coarser, twisted (0 -> 30 deg), leaning (5 deg), tapered blade.
"$G" --naca 4412 --chord-tip 0.07 --twist-tip 30 --lean 5 --chord-points 24 --span-stations 12 \
  -o testdata/naca4412_twisted_blade.stl
# The paper's simulation scene: three small-curvature surfaces 0.2 m and 0.1 m apart
# (pitch between stacking axes), along +y of the Franka base frame.
"$G" --naca 2406 --cascade 3 --gaps 0.2,0.1 --position 0.45,-0.15,0.2 --chord-points 24 \
  --span-stations 12 -o testdata/cascade3_naca2406.stl
