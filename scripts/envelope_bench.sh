#!/usr/bin/env bash
# Issue 14's measurements, side by side in one run (a benchmark: it prints, it never fails on a
# figure). Per bundled single blade: a 20k-point cloud (fg-sample --points 20000 --seed 1), K 6,
# then the chains below; tightness = blade volume (closed mesh, divergence theorem) / total
# envelope volume; wall time of the two-process chain, median of REPEAT runs.
#   mvee      fg-cluster --alpha 0 | fg-fit --method mvee      (the outside anchor, n = 1)
#   mvse      fg-cluster --alpha 0 | fg-fit --method mvse      (our MVSE baseline)
#   default   fg-cluster --alpha search | fg-fit               (the default chain)
#   a0        fg-cluster --alpha 0 | fg-fit                    (optimal, no alpha search)
#   a0+R      fg-cluster --alpha 0 | fg-fit --refine 10        (Lloyd on volume)
#   search+R  fg-cluster --alpha search | fg-fit --refine 10
# Usage: scripts/envelope_bench.sh [BUILD_DIR] [REPEAT] [BLADES...]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build}/bin
REPEAT=${2:-3}
shift 2 2>/dev/null || shift $#
BLADES=${*:-rotor37_blade rotor67_blade naca2410_blade naca4412_twisted_blade}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
declare -A CL=([mvee]="--alpha 0" [mvse]="--alpha 0" [default]="--alpha search" [a0]="--alpha 0"
               [a0+R]="--alpha 0" [search+R]="--alpha search")
declare -A FI=([mvee]="--method mvee" [mvse]="--method mvse" [default]="" [a0]="" [a0+R]="--refine 10"
               [search+R]="--refine 10")
ORDER="mvee mvse default a0 a0+R search+R"
printf '%-24s %-9s %10s %9s %8s\n' blade chain volume_m3 tightness wall_s
for b in $BLADES; do
  "$BIN/fg-sample" "testdata/$b.stl" --points 20000 --seed 1 -q -o "$T/$b.ply"
  vb=$(python3 - "testdata/$b.stl" <<'PY'
import struct, sys
d = open(sys.argv[1], 'rb').read()
n = struct.unpack('<I', d[80:84])[0]
v = 0.0
for i in range(n):
    f = struct.unpack('<12f', d[84 + 50 * i:84 + 50 * i + 48])
    a, b, c = f[3:6], f[6:9], f[9:12]
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6
print(abs(v))
PY
)
  for c in $ORDER; do
    times=()
    for r in $(seq "$REPEAT"); do  # interleaving chains within a repeat would be fairer; kept simple
      s=$(date +%s.%N)
      "$BIN/fg-cluster" "$T/$b.ply" -k 6 ${CL[$c]} --seed 1 -q | "$BIN/fg-fit" ${FI[$c]} -q -o "$T/$b.$c.json" 2>/dev/null
      e=$(date +%s.%N)
      times+=("$(echo "$e - $s" | bc)")
    done
    med=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
    vol=$(python3 -c "import json; print(json.load(open('$T/$b.$c.json'))['total_volume'])")
    printf '%-24s %-9s %10.4e %9.4f %8.3f\n' "$b" "$c" "$vol" "$(python3 -c "print($vb / $vol)")" "$med"
  done
done
