#!/usr/bin/env bash
# Whether two builds give the same envelopes: the envelope chain on every bundled mesh with the
# binaries of OLD_BIN and of NEW_BIN, outputs compared byte for byte, total volumes printed side by
# side (a check for changes meant to be byte-identical, and a volume comparison for the others).
# Cases: every single blade at 20k points (fg-sample --points 20000 --seed 1), K 6; every mesh as
# fg-sample's default mesh cloud, K 6 for blades, 20 for rotor37_sector5, 48 for
# hecc_impeller_sector3. Chains: default (fg-cluster --alpha search | fg-fit) and mvse
# (fg-cluster --alpha 0 | fg-fit --method mvse). Exit 0 when every output is identical, 1 otherwise.
# Usage: scripts/chain_identity.sh OLD_BIN NEW_BIN [MESHES...]   (CHAINS="default mvse" to choose)
set -euo pipefail
cd "$(dirname "$0")/.."
OLD=$1
NEW=$2
shift 2
MESHES=${*:-rotor37_blade rotor67_blade naca2410_blade naca4412_twisted_blade cascade3_naca2406 rotor37_sector5 hecc_impeller_sector3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
declare -A K=([rotor37_sector5]=20 [hecc_impeller_sector3]=48)
declare -A FIT=([default]="" [mvse]="--method mvse")
declare -A CL=([default]="--alpha search" [mvse]="--alpha 0")
differ=0
printf '%-24s %-6s %-8s %12s %12s %9s %s\n' mesh cloud chain old_m3 new_m3 new/old same
for m in $MESHES; do
  clouds="mesh"
  case $m in *sector*) ;; *) clouds="20k mesh" ;; esac
  for c in $clouds; do
    k=${K[$m]:-6}
    args=""
    [ "$c" = 20k ] && args="--points 20000"
    for ch in ${CHAINS:-default mvse}; do
      for side in old new; do
        b=$OLD
        [ $side = new ] && b=$NEW
        "$b/fg-sample" "testdata/$m.stl" $args --seed 1 -q -o "$T/$side.ply"
        "$b/fg-cluster" "$T/$side.ply" -k "$k" ${CL[$ch]} --seed 1 -q -o "$T/$side-l.ply" 2>/dev/null
        "$b/fg-fit" "$T/$side-l.ply" ${FIT[$ch]} -q -o "$T/$side.json" 2>/dev/null
      done
      same=yes
      cmp -s "$T/old-l.ply" "$T/new-l.ply" && cmp -s "$T/old.json" "$T/new.json" || { same=no; differ=1; }
      python3 - "$T/old.json" "$T/new.json" "$m" "$c" "$ch" "$same" <<'PY'
import json, sys
o, n = (json.load(open(p))['total_volume'] for p in sys.argv[1:3])
print('%-24s %-6s %-8s %12.6e %12.6e %9.6f %s' % (sys.argv[3], sys.argv[4], sys.argv[5], o, n, n / o, sys.argv[6]))
PY
    done
  done
done
exit $differ
