#!/usr/bin/env bash
# fg-cluster --parts on a real 5-blade sector (testdata/rotor37_sector5.stl, mesh cloud): with the
# default `auto` no cluster holds vertices of two blades (blades found independently in Python
# from the PLY faces), K 20 is split 4 per blade, and the envelope leaves every passage open
# (fg-verify min_clearance > 0 and every passage's minimum free gap > 0), while `--parts whole`
# (one k-means over the sector) does mix blades; byte-identical reruns; K below the number of
# blades and a bad --parts value exit 2 with one error line and write nothing.
. "$(dirname "$0")/lib.bash" fg-cluster-parts
export PYTHONPATH="$FG_SOURCE_DIR/scripts${PYTHONPATH:+:$PYTHONPATH}"
mesh="$FG_SOURCE_DIR/testdata/rotor37_sector5.stl"

"$FG_BIN/fg-sample" "$mesh" --mesh-vertices -q -o "$T/cloud.ply" || bad "fg-sample"
"$FG_BIN/fg-cluster" "$T/cloud.ply" -k 20 --alpha search --evaluations 6 --seed 1 -q -o "$T/parts.ply" ||
  bad "fg-cluster --parts auto"
"$FG_BIN/fg-cluster" "$T/cloud.ply" -k 20 --alpha search --evaluations 6 --seed 1 -q -o "$T/parts2.ply"
cmp -s "$T/parts.ply" "$T/parts2.ply" && ok "byte-identical rerun" || bad "rerun differs"
"$FG_BIN/fg-cluster" "$T/cloud.ply" -k 20 --alpha 0 --parts whole --seed 1 -q -o "$T/whole.ply" || bad "--parts whole"

# Independent blades: union-find over the faces in Python; clusters per blade and blades per cluster.
mixed() {  # labelled.ply -> prints "<clusters spanning two blades> <blades> <clusters per blade...>"
  python3 - "$1" <<'EOF'
import sys
import fgpy
cols, comments, faces = fgpy.read_ply_with_faces(sys.argv[1])
n = len(cols['x'])
up = list(range(n))
def root(v):
    while up[v] != v:
        up[v] = up[up[v]]
        v = up[v]
    return v
for f in faces:
    for v in f[1:]:
        a, b = root(f[0]), root(v)
        if a != b:
            up[max(a, b)] = min(a, b)
blade = {}
for v in range(n):
    blade.setdefault(root(v), len(blade))
by_cluster = {}
for v in range(n):
    by_cluster.setdefault(int(cols['label'][v]), set()).add(blade[root(v)])
per_blade = [sum(1 for s in by_cluster.values() if s == {b}) for b in range(len(blade))]
print(sum(1 for s in by_cluster.values() if len(s) > 1), len(blade), *per_blade)
EOF
}
read -r m nb k0 k1 k2 k3 k4 <<<"$(mixed "$T/parts.ply")"
[ "$m" = 0 ] && [ "$nb" = 5 ] && ok "auto: 5 blades, no cluster spans two" || bad "auto: $m clusters span blades ($nb blades)"
[ "$k0 $k1 $k2 $k3 $k4" = "4 4 4 4 4" ] && ok "auto: 4 clusters per blade" || bad "auto: clusters per blade $k0 $k1 $k2 $k3 $k4"
read -r m _ <<<"$(mixed "$T/whole.ply")"
[ "$m" -gt 0 ] && ok "whole: $m clusters span two blades (what auto avoids)" || bad "whole: no mixed cluster (test not discriminating)"
grep -a -q "^comment fghocbf cluster k 20 .* parts 5 alphas " "$T/parts.ply" && ok "comment records parts and alphas" ||
  bad "comment: $(grep -a 'fghocbf cluster' "$T/parts.ply")"

"$FG_BIN/fg-fit" "$T/parts.ply" -q -o "$T/env.json" || bad "fg-fit"
"$FG_BIN/fg-verify" --mesh "$mesh" --envelope "$T/env.json" --require-coverage 1.0 --require-clearance 0.001 -q \
  -r "$T/verify.json" && ok "coverage 1.0 and clearance >= 1 mm between blades" || bad "fg-verify (exit $?)"
python3 - "$T/verify.json" <<'EOF' && ok "every passage open (min free gap > 0)" || bad "a passage is closed"
import json, sys
r = json.load(open(sys.argv[1]))
closed = [p['blades'] for p in r['free_space']['passages'] if p['free_gap']['min'] <= 0]
print('min_clearance', r['free_space']['min_clearance'], 'closed', closed)
sys.exit(1 if closed else 0)
EOF

# --k-per-part: -k 4 per blade on 5 equal blades is the same clustering (and file) as -k 20.
"$FG_BIN/fg-cluster" "$T/cloud.ply" -k 4 --k-per-part --alpha 0 --seed 1 -q -o "$T/pp4.ply" &&
  "$FG_BIN/fg-cluster" "$T/cloud.ply" -k 20 --alpha 0 --seed 1 -q -o "$T/pp20.ply" &&
  cmp -s "$T/pp4.ply" "$T/pp20.ply" && ok "--k-per-part: -k 4 x 5 blades = -k 20, byte for byte" || bad "--k-per-part differs from -k 20"

# Bad input: one line, exit 2, nothing written.
for args in "-k 3" "-k 20 --parts some"; do
  rm -f "$T/bad.ply"
  "$FG_BIN/fg-cluster" "$T/cloud.ply" $args --alpha 0 -q -o "$T/bad.ply" 2>"$T/err"
  rc=$?
  if [ $rc = 2 ] && [ "$(wc -l <"$T/err")" = 1 ] && [ ! -e "$T/bad.ply" ]; then ok "$args: exit 2: $(cat "$T/err")"
  else bad "$args: exit $rc, $(wc -l <"$T/err") lines, output $( [ -e "$T/bad.ply" ] && echo written || echo none)"; fi
done
exit $fail
