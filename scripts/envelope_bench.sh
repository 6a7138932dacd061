#!/usr/bin/env bash
# The envelope chains' tightness and time, side by side in one run (a benchmark: it prints, it never fails on a
# figure). Per bundled single blade: a 20k-point cloud (fg-sample --points 20000 --seed 1), K 6,
# then the chains below; tightness = blade volume (closed mesh, divergence theorem) / total
# envelope volume; wall and CPU time (both processes) of the two-process chain, medians of REPEAT
# interleaved runs; the default chain's ratio to the mvse chain per blade.
#   mvee      fg-cluster --alpha 0 | fg-fit --method mvee      (the outside anchor, n = 1)
#   mvse      fg-cluster --alpha 0 | fg-fit --method mvse      (our MVSE baseline)
#   default   fg-cluster --alpha search | fg-fit               (the default chain: Lloyd on volume and
#                                                              boundary shifts, --refine 10 --shift 3, are
#                                                              fg-fit's default)
#   search    fg-cluster --alpha search | fg-fit --refine 0    (the default chain without refinement)
#   a0        fg-cluster --alpha 0 | fg-fit --refine 0         (optimal, no alpha search, no refinement)
#   a0+R      fg-cluster --alpha 0 | fg-fit --shift 0          (Lloyd on volume only)
#   a0+RS     fg-cluster --alpha 0 | fg-fit                    (Lloyd and the shifts: the default fit)
#   a0+RS+MS  fg-cluster --alpha 0 | fg-fit --merge-split 2    (and merge-split moves)
# Usage: scripts/envelope_bench.sh [BUILD_DIR] [REPEAT] [BLADES...]
#
# scripts/envelope_bench.sh sample-modes [BUILD_DIR] [MESHES...]: fg-sample's modes through the
# chain `fg-sample MESH MODE --seed 1 | fg-cluster -k 6 --seed 1 | fg-fit` (alpha search) on
# every bundled mesh, then fg-verify: points, total volume, wall time of the three steps,
# certified and covered fraction. Modes: cover (--cover), me0 (--mesh-vertices, no split), me002
# (--mesh-vertices --max-edge 0.002), default (no flag: the mesh cloud at 0.02 x the diagonal),
# whole (the default cloud clustered with fg-cluster --parts whole: one k-means over every blade
# of a sector, as cover mode's faceless cloud must be - like for like on the sectors, but its
# super-ellipsoids may close a passage), area (the default cloud, fg-cluster --weights area: the
# vertices weigh their share of the area in k-means); MODES="..." runs a subset.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = sample-modes ]; then
  BIN=${2:-build}/bin
  shift 2 2>/dev/null || shift $#
  T=$(mktemp -d)
  trap 'rm -rf "$T"' EXIT
  declare -A SA=([cover]="--cover" [me0]="--mesh-vertices" [me002]="--mesh-vertices --max-edge 0.002" [default]="" [whole]="" [area]="")
  declare -A SC=([whole]="--parts whole" [area]="--weights area")
  printf '%-24s %-8s %8s %11s %8s %9s %9s\n' mesh mode points volume_m3 wall_s certified covered
  for m in ${*:-rotor37_blade rotor67_blade naca2410_blade naca4412_twisted_blade cascade3_naca2406 rotor37_sector5 hecc_impeller_sector3}; do
    for mode in ${MODES:-cover me0 me002 default}; do
      s=$(date +%s.%N)
      "$BIN/fg-sample" "testdata/$m.stl" ${SA[$mode]} --seed 1 -q -o "$T/c.ply"
      "$BIN/fg-cluster" "$T/c.ply" -k 6 --seed 1 ${SC[$mode]:-} -q -o "$T/l.ply"
      "$BIN/fg-fit" "$T/l.ply" -q -o "$T/e.json" 2>/dev/null
      e=$(date +%s.%N)
      "$BIN/fg-verify" --mesh "testdata/$m.stl" --envelope "$T/e.json" -q -r "$T/v.json" 2>/dev/null || true
      python3 - "$T/e.json" "$T/v.json" "$m" "$mode" "$(echo "$e - $s" | bc)" <<'PY'
import json, sys
e, v = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])).get('coverage', {})
print('%-24s %-8s %8d %11.4e %8.2f %9.4f %9.4f' % (sys.argv[3], sys.argv[4], sum(s['points'] for s in e['superellipsoids']),
      e['total_volume'], float(sys.argv[5]), v.get('certified_fraction', float('nan')), v.get('covered_fraction', float('nan'))))
PY
    done
  done
  exit 0
fi
BIN=${1:-build}/bin
REPEAT=${2:-3}
shift 2 2>/dev/null || shift $#
BLADES=${*:-rotor37_blade rotor67_blade naca2410_blade naca4412_twisted_blade}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
declare -A CL=([mvee]="--alpha 0" [mvse]="--alpha 0" [default]="--alpha search" [search]="--alpha search"
               [a0]="--alpha 0" [a0+R]="--alpha 0" [a0+RS]="--alpha 0" [a0+RS+MS]="--alpha 0")
declare -A FI=([mvee]="--method mvee" [mvse]="--method mvse" [default]="" [search]="--refine 0" [a0]="--refine 0"
               [a0+R]="--shift 0" [a0+RS]="" [a0+RS+MS]="--merge-split 2")
ORDER=${ORDER:-"mvee mvse default search a0 a0+R a0+RS a0+RS+MS"}
printf '%-24s %-9s %10s %9s %8s %8s\n' blade chain volume_m3 tightness wall_s cpu_s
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
  # Repeats interleave the chains (each repeat runs every chain once), so all see the same load.
  declare -A W=() C=()
  for r in $(seq "$REPEAT"); do
    for c in $ORDER; do
      s=$(date +%s.%N)
      ( "$BIN/fg-cluster" "$T/$b.ply" -k 6 ${CL[$c]} --seed 1 -q | "$BIN/fg-fit" ${FI[$c]} -q -o "$T/$b.$c.json" 2>/dev/null
        times > "$T/cpu" )
      e=$(date +%s.%N)
      W[$c]+="$(echo "$e - $s" | bc) "
      # CPU of both processes (user + system of the subshell's children, from `times`' 2nd line)
      C[$c]+="$(sed -n 2p "$T/cpu" | awk '{s=0; for (i=1;i<=NF;i++) {split($i,a,"m"); s+=a[1]*60+a[2]} print s}') "
    done
  done
  med() { printf '%s\n' $1 | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
  declare -A V=()
  for c in $ORDER; do
    vol=$(python3 -c "import json; print(json.load(open('$T/$b.$c.json'))['total_volume'])")
    V[$c]=$vol
    printf '%-24s %-9s %10.4e %9.4f %8.3f %8.3f\n' "$b" "$c" "$vol" "$(python3 -c "print($vb / $vol)")" \
      "$(med "${W[$c]}")" "$(med "${C[$c]}")"
  done
  [ -n "${V[mvee]:-}" ] && for c in $ORDER; do
    [ "$c" = mvee ] || printf '%-24s tightness %s / mvee %.3f\n' "$b" "$c" "$(python3 -c "print(${V[mvee]} / ${V[$c]})")"
  done
  printf '%-24s default / mvse chain: wall %.2f, cpu %.2f (medians)\n' "$b" \
    "$(echo "$(med "${W[default]}") / $(med "${W[mvse]}")" | bc -l)" "$(echo "$(med "${C[default]}") / $(med "${C[mvse]}")" | bc -l)"
  unset W C V
done
