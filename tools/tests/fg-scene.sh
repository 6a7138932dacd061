#!/usr/bin/env bash
# fg-scene as a binary: formats, cascade, placement, bad options.
set -euo pipefail
: "${FG_BIN:?}" "${FG_SOURCE_DIR:?}" "${FG_TMP:?}"
T="$FG_TMP/fg-scene"
rm -rf "$T" && mkdir -p "$T"
G="$FG_BIN/fg-scene"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }

# Independent check of a binary STL: closed and consistently oriented by edge counting (every
# directed edge exactly once, and its reverse exactly once) on the float vertices, and the
# divergence-theorem volume positive (outward) and near the closed form.
cat > "$T/check_stl.py" <<'EOF'
import struct, sys, collections
b = open(sys.argv[1], 'rb').read(); n = struct.unpack_from('<I', b, 80)[0]
assert len(b) == 84 + 50 * n, 'size'
edges = collections.Counter(); vol = 0.0
for i in range(n):
    v = struct.unpack_from('<12f', b, 84 + 50 * i)
    p = [v[3:6], v[6:9], v[9:12]]
    for k in range(3): edges[(p[k], p[(k + 1) % 3])] += 1
    a, bb, c = p
    vol += (a[0]*(bb[1]*c[2]-bb[2]*c[1]) - a[1]*(bb[0]*c[2]-bb[2]*c[0]) + a[2]*(bb[0]*c[1]-bb[1]*c[0])) / 6
bad = sum(1 for (a, bb), m in edges.items() if m != 1 or edges.get((bb, a), 0) != 1)
print('triangles %d, volume %.6g, unmatched directed edges %d' % (n, vol, bad))
assert bad == 0 and vol > 0
if len(sys.argv) > 2: assert n == int(sys.argv[2]), n
if len(sys.argv) > 3: assert abs(vol - float(sys.argv[3])) < 0.005 * float(sys.argv[3]), vol
EOF
# Default blade: 48 chord intervals x 24 stations x 2 x 2 sides + 2 caps of 94 = 4796 triangles;
# volume = 0.68088 t c^2 span (NACA section area in closed form) = 1.3618e-4 m^3.
"$G" -o "$T/blade.stl"
python3 "$T/check_stl.py" "$T/blade.stl" 4796 1.36176e-4 && ok "default blade closed, oriented, volume" || bad "default blade"
"$G" > "$T/stdout.stl"
cmp -s "$T/blade.stl" "$T/stdout.stl" && ok "stdout is binary STL, same bytes" || bad "stdout differs"
# The paper's scene: three surfaces 0.2 m and 0.1 m apart.
"$G" --cascade 3 --gaps 0.2,0.1 --naca 0206 --twist-tip 10 -o "$T/cascade.stl"
python3 "$T/check_stl.py" "$T/cascade.stl" $((3 * 4796)) $(python3 -c 'print(3*0.68088*0.06*0.01*0.2)') && ok "cascade of 3" || bad "cascade"
for ext in obj ply glb; do
  "$G" --cascade 2 --pitch 0.05 -o "$T/c.$ext" && "$FG_BIN/fg-sample" "$T/c.$ext" --points 10 -q > /dev/null && ok "$ext output reads back" || bad "$ext output"
done
"$G" --position 0.4,0.1,0.3 --rpy 0,0,90 -o "$T/placed.stl"
python3 "$T/check_stl.py" "$T/placed.stl" 4796 1.36176e-4 && ok "placed and rotated" || bad "placed"

expect_2() {
  local what="$1"; shift
  rm -f "$T/out.stl"
  set +e; "$G" "$@" -o "$T/out.stl" 2> "$T/err.txt"; local rc=$?; set -e
  local lines; lines=$(wc -l < "$T/err.txt")
  if [[ $rc -eq 2 && $lines -eq 1 && ! -e "$T/out.stl" ]] && grep -q '^fg-[a-z]*: error: ' "$T/err.txt"; then
    ok "$what: $(cat "$T/err.txt")"
  else
    bad "$what: rc=$rc lines=$lines $(cat "$T/err.txt")"
  fi
}
expect_2 "chord 0" --chord 0
expect_2 "negative span" --span -1
expect_2 "bad naca" --naca 12
expect_2 "gaps count" --cascade 3 --gaps 0.2
expect_2 "overlapping blades" --cascade 2 --pitch 0.001
expect_2 "thickness too large" --thickness 0.9
expect_2 "position wrong count" --position 1,2
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
