#!/usr/bin/env bash
# fg-sample as a binary: points on the surface with outward normals, the modes, and every kind of
# bad input.
set -euo pipefail
: "${FG_BIN:?}" "${FG_SOURCE_DIR:?}" "${FG_TMP:?}"
T="$FG_TMP/fg-sample"
rm -rf "$T" && mkdir -p "$T"
S="$FG_BIN/fg-sample"
MESH="$FG_SOURCE_DIR/testdata/rotor37_blade.stl"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }

# Independent checker in plain python3: PLY and STL parsed here, distances by brute force over
# the triangles of a grid cell, outwardness by ray parity along +z.
cat > "$T/check.py" <<'EOF'
import math, struct, sys
def read_ply(path):
    b = open(path, 'rb').read()
    end = b.index(b'end_header\n') + len(b'end_header\n')
    head = b[:end].decode().split('\n')
    n = 0; props = []; fmt = None; comments = []
    for l in head:
        w = l.split()
        if not w: continue
        if w[0] == 'format': fmt = w[1]
        if w[0] == 'comment': comments.append(' '.join(w[1:]))
        if w[0] == 'element' and w[1] == 'vertex': n = int(w[2])
        if w[0] == 'property': props.append((w[1], w[2]))
    assert fmt == 'binary_little_endian', fmt
    code = ''.join({'double': 'd', 'float': 'f', 'int': 'i'}[t] for t, _ in props)
    size = struct.calcsize('<' + code)
    assert len(b) - end == n * size, 'body length %d != %d' % (len(b) - end, n * size)
    names = [p for _, p in props]
    rows = [dict(zip(names, struct.unpack_from('<' + code, b, end + i * size))) for i in range(n)]
    return rows, comments
def read_stl(path):
    b = open(path, 'rb').read()
    n = struct.unpack_from('<I', b, 80)[0]
    tris = []
    for i in range(n):
        v = struct.unpack_from('<12f', b, 84 + 50 * i)
        tris.append((v[3:6], v[6:9], v[9:12]))
    return tris
def sub(a, b): return (a[0]-b[0], a[1]-b[1], a[2]-b[2])
def dot(a, b): return a[0]*b[0]+a[1]*b[1]+a[2]*b[2]
def add(a, b, s): return (a[0]+s*b[0], a[1]+s*b[1], a[2]+s*b[2])
def closest(p, a, b, c):
    ab, ac, ap = sub(b, a), sub(c, a), sub(p, a)
    d1, d2 = dot(ab, ap), dot(ac, ap)
    if d1 <= 0 and d2 <= 0: return a
    bp = sub(p, b); d3, d4 = dot(ab, bp), dot(ac, bp)
    if d3 >= 0 and d4 <= d3: return b
    vc = d1*d4 - d3*d2
    if vc <= 0 and d1 >= 0 and d3 <= 0: return add(a, ab, d1/(d1-d3))
    cp = sub(p, c); d5, d6 = dot(ab, cp), dot(ac, cp)
    if d6 >= 0 and d5 <= d6: return c
    vb = d5*d2 - d1*d6
    if vb <= 0 and d2 >= 0 and d6 <= 0: return add(a, ac, d2/(d2-d6))
    va = d3*d6 - d5*d4
    if va <= 0 and d4-d3 >= 0 and d5-d6 >= 0: return add(b, sub(c, b), (d4-d3)/((d4-d3)+(d5-d6)))
    den = 1.0/(va+vb+vc)
    return add(add(a, ab, vb*den), ac, vc*den)
cloud, comments = read_ply(sys.argv[1]); tris = read_stl(sys.argv[2]); expect = int(sys.argv[3])
assert len(cloud) == expect, 'points %d != %d' % (len(cloud), expect)
H = 0.002
grid = {}
for t, (a, b, c) in enumerate(tris):
    lo = [min(a[k], b[k], c[k]) - 2e-6 for k in range(3)]; hi = [max(a[k], b[k], c[k]) + 2e-6 for k in range(3)]
    for i in range(math.floor(lo[0]/H), math.floor(hi[0]/H)+1):
        for j in range(math.floor(lo[1]/H), math.floor(hi[1]/H)+1):
            for k in range(math.floor(lo[2]/H), math.floor(hi[2]/H)+1):
                grid.setdefault((i, j, k), []).append(t)
col = {}
for t, (a, b, c) in enumerate(tris):
    for i in range(math.floor(min(a[0], b[0], c[0])/H), math.floor(max(a[0], b[0], c[0])/H)+1):
        for j in range(math.floor(min(a[1], b[1], c[1])/H), math.floor(max(a[1], b[1], c[1])/H)+1):
            col.setdefault((i, j), []).append(t)
def inside(p):
    hits = 0
    for t in col.get((math.floor(p[0]/H), math.floor(p[1]/H)), []):
        a, b, c = tris[t]
        d = (b[0]-a[0])*(c[1]-a[1]) - (c[0]-a[0])*(b[1]-a[1])
        if d == 0: continue
        u = ((p[0]-a[0])*(c[1]-a[1]) - (c[0]-a[0])*(p[1]-a[1])) / d
        v = ((b[0]-a[0])*(p[1]-a[1]) - (p[0]-a[0])*(b[1]-a[1])) / d
        if u < 0 or v < 0 or u + v > 1: continue
        if a[2] + u*(b[2]-a[2]) + v*(c[2]-a[2]) > p[2]: hits += 1
    return hits % 2 == 1
worst = 0.0; badn = 0; outside_fail = 0
for r in cloud:
    p = (r['x'], r['y'], r['z']); n = (r['nx'], r['ny'], r['nz'])
    if abs(math.sqrt(dot(n, n)) - 1) > 1e-9: badn += 1
    cell = tuple(math.floor(p[k]/H) for k in range(3))
    d = min(math.dist(p, closest(p, *tris[t])) for t in grid.get(cell, [0]))
    worst = max(worst, d)
    if inside(add(p, n, 1e-4)): outside_fail += 1
print('points %d, worst distance %.3g m, non-unit normals %d, offset points inside %d' % (len(cloud), worst, badn, outside_fail))
assert worst < 1e-6 and badn == 0 and outside_fail == 0
EOF

# 1. The must-show run: 5000 points, on the surface, unit outward normals.
"$S" "$MESH" --points 5000 --seed 1 > "$T/a.ply"
if python3 "$T/check.py" "$T/a.ply" "$MESH" 5000; then ok "5000 points on the surface, unit outward normals"; else bad "checker"; fi
# 2. Byte-identical on a second run, and through stdin.
"$S" "$MESH" --points 5000 --seed 1 > "$T/b.ply"
cmp -s "$T/a.ply" "$T/b.ply" && ok "byte-identical second run" || bad "second run differs"
cat "$MESH" | "$S" - --points 5000 --seed 1 > "$T/c.ply"
# the same bytes but the source line (stdin: no file name, no digest)
nosrc() { LC_ALL=C sed '/^comment fghocbf source /d' "$1"; }
cmp -s <(nosrc "$T/a.ply") <(nosrc "$T/c.ply") && ok "stdin gives the same bytes (but the source line)" || bad "stdin differs"
LC_ALL=C grep -a -q "^comment fghocbf source scale 1 transform 1 0 0 0 0 1 0 0 0 0 1 0 mesh <stdin>$" "$T/c.ply" &&
  ok "stdin: source line without a digest" || bad "stdin source line"
"$S" "$MESH" --points 5000 --seed 2 > "$T/d.ply"
cmp -s "$T/a.ply" "$T/d.ply" && bad "seed 2 equals seed 1" || ok "another seed gives other points"
# 3. -o writes the same bytes atomically.
"$S" "$MESH" --points 5000 --seed 1 -o "$T/o.ply"
cmp -s "$T/a.ply" "$T/o.ply" && ok "-o file equals stdout" || bad "-o differs"
# 4. The default on a mesh is the mesh cloud, split to 0.02 x the box diagonal; cover
# mode (--cover, or implied by --cover-spacing) carries its radius; blue noise works.
"$S" "$MESH" -o "$T/default.ply"
python3 - "$T/default.ply" "$MESH" "$FG_SOURCE_DIR/scripts" <<'EOF2' && ok "default: the mesh cloud, max_edge 0.02 x diagonal" || bad "default mode"
import struct, sys
sys.path.insert(0, sys.argv[3]); import fgpy
c, comments, F = fgpy.read_ply_with_faces(sys.argv[1])
b = open(sys.argv[2], 'rb').read(); n = struct.unpack_from('<I', b, 80)[0]
P = [struct.unpack_from('<3f', b, 84 + 50 * i + 12 + 12 * k) for i in range(n) for k in range(3)]
d = sum((max(p[j] for p in P) - min(p[j] for p in P)) ** 2 for j in range(3)) ** 0.5
line = [x for x in comments if x.startswith('fghocbf sampler mesh-vertices max_edge ')]
assert len(line) == 1 and abs(float(line[0].split()[-1]) - 0.02 * d) < 1e-12 * d, (line, 0.02 * d)
assert len(F) > n and not any('cover_radius' in x for x in comments) and ('fghocbf faces %d' % len(F)) in comments
print('default: %d vertices, %d faces, max_edge %s (0.02 x %.6g)' % (len(c['x']), len(F), line[0].split()[-1], d))
EOF2
L=$(grep -a -m1 '^comment fghocbf sampler mesh-vertices max_edge ' "$T/default.ply" | awk '{print $NF}')
"$S" "$MESH" --mesh-vertices --max-edge "$L" -o "$T/mv_diag.ply"
cmp -s "$T/default.ply" "$T/mv_diag.ply" && ok "default = --mesh-vertices --max-edge <0.02 diagonal>" || bad "default differs from the explicit mesh mode"
"$S" "$MESH" --cover -o "$T/cover.ply"
grep -a -q "^comment fghocbf cover_radius " "$T/cover.ply" && grep -a -q "^comment fghocbf sampler cover spacing " "$T/cover.ply" \
  && ok "cover mode comments" || bad "cover comments missing"
"$S" "$MESH" --cover-spacing 0.004 -o "$T/cover4.ply"
grep -a -q "^comment fghocbf cover_radius " "$T/cover4.ply" && ok "--cover-spacing implies cover mode" || bad "--cover-spacing"
"$S" "$MESH" --spacing 0.002 --seed 3 -o "$T/bn.ply" && grep -a -q "sampler blue-noise seed 3" "$T/bn.ply" && ok "blue noise" || bad "blue noise"
# 5. A raw cloud (PLY with x y z only) gets estimated normals, same points.
python3 - "$T/a.ply" "$T/raw.ply" <<'EOF'
import struct, sys
b = open(sys.argv[1], 'rb').read(); end = b.index(b'end_header\n') + 11
n = (len(b) - end) // 48
with open(sys.argv[2], 'w') as f:
    f.write('ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\nend_header\n' % n)
    for i in range(n):
        x, y, z = struct.unpack_from('<3d', b, end + 48 * i)
        f.write('%r %r %r\n' % (x, y, z))
EOF
"$S" "$T/raw.ply" -o "$T/est.ply" && grep -a -q "estimated-normals" "$T/est.ply" && grep -a -q "element vertex 5000" "$T/est.ply" \
  && ok "raw cloud gets estimated normals" || bad "raw cloud"
# 6. Other mesh formats via fg-scene (OBJ, PLY mesh) and a transform.
"$FG_BIN/fg-scene" -o "$T/blade.obj"
"$S" "$T/blade.obj" --points 100 --transform 1 0 0 0.1 0 1 0 0 0 0 1 0 -o "$T/obj.ply" && ok "OBJ input with --transform" || bad "OBJ input"

# 6b. Mesh mode: the STL's own corners (welded), its triangles as faces, outward orientation
# (positive signed volume, independent of the C++ topology code), unit normals agreeing with
# the winding; --max-edge keeps the surface (area) and bounds every edge.
"$S" "$MESH" --mesh-vertices -o "$T/mv.ply"  # explicit --mesh-vertices: no splitting unless --max-edge
"$S" "$MESH" --mesh-vertices --max-edge 0.002 -o "$T/mvL.ply"
if python3 - "$T/mv.ply" "$T/mvL.ply" "$MESH" "$FG_SOURCE_DIR/scripts" <<'EOF'; then ok "mesh vertices: welded corners, faces, outward"; else bad "mesh vertices"; fi
import math, struct, sys
sys.path.insert(0, sys.argv[4]); import fgpy
b = open(sys.argv[3], 'rb').read(); n = struct.unpack_from('<I', b, 80)[0]
stl = [tuple(struct.unpack_from('<3f', b, 84 + 50 * i + 12 + 12 * k) for k in range(3)) for i in range(n)]
def check(path, max_edge):
    c, comments, F = fgpy.read_ply_with_faces(path)
    P = list(zip(c['x'], c['y'], c['z'])); N = list(zip(c['nx'], c['ny'], c['nz']))
    assert not any('cover_radius' in x for x in comments), comments
    assert ('fghocbf faces %d' % len(F)) in comments, comments
    vol = area = 0.0
    for f in F:
        a, b_, c_ = (P[i] for i in f)
        u = [b_[k] - a[k] for k in range(3)]; v = [c_[k] - a[k] for k in range(3)]
        cr = (u[1]*v[2]-u[2]*v[1], u[2]*v[0]-u[0]*v[2], u[0]*v[1]-u[1]*v[0])
        area += 0.5 * math.sqrt(sum(x * x for x in cr))
        vol += sum(a[k] * cr[k] for k in range(3)) / 6
        nv = [sum(N[i][k] for i in f) for k in range(3)]
        assert sum(nv[k] * cr[k] for k in range(3)) > 0, 'normals disagree with the winding'
        if max_edge:
            assert max(math.dist(P[f[i]], P[f[(i + 1) % 3]]) for i in range(3)) <= max_edge
    assert all(abs(math.sqrt(sum(x * x for x in m)) - 1) < 1e-12 for m in N)
    assert vol > 0, 'inward'
    return P, F, area
P, F, A = check(sys.argv[1], 0)
corners = {p for t in stl for p in t}
assert set(P) == corners and len(P) == len(corners), (len(P), len(corners))
assert sorted(tuple(sorted(P[i] for i in f)) for f in F) == sorted(tuple(sorted(t)) for t in stl)
P2, F2, A2 = check(sys.argv[2], 0.002)
assert len(F2) > len(F) and abs(A2 - A) < 1e-9 * A, (A, A2)
print('mesh vertices: %d corners, %d faces; --max-edge 0.002: %d faces, area %.9g vs %.9g' % (len(P), len(F), len(F2), A, A2))
EOF

# 7. Bad input: exit 2, one line "error: ...", nothing written.
printf '' > "$T/empty.stl"
head -c 2000 /dev/urandom > "$T/garbage.stl"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\n' > "$T/notri.obj"
expect_2() {
  local what="$1"; shift
  rm -f "$T/out.ply"
  set +e; "$S" "$@" -o "$T/out.ply" 2> "$T/err.txt"; local rc=$?; set -e
  local lines; lines=$(wc -l < "$T/err.txt")
  if [[ $rc -eq 2 && $lines -eq 1 && ! -e "$T/out.ply" ]] && grep -q '^fg-[a-z]*: error: ' "$T/err.txt"; then
    ok "$what: $(cat "$T/err.txt")"
  else
    bad "$what: rc=$rc lines=$lines $(cat "$T/err.txt")"
  fi
}
expect_2 "nonexistent file" "$T/nope.stl"
expect_2 "empty file" "$T/empty.stl"
expect_2 "garbage" "$T/garbage.stl"
expect_2 "no triangles" "$T/notri.obj"
expect_2 "points 0" "$MESH" --points 0
expect_2 "points negative" "$MESH" --points -5
expect_2 "spacing 0" "$MESH" --spacing 0
expect_2 "spacing negative" "$MESH" --spacing -0.1
expect_2 "scale NaN" "$MESH" --scale nan
expect_2 "transform wrong count" "$MESH" --transform 1 2 3
expect_2 "unknown flag" "$MESH" --bogus
expect_2 "max-edge with cover mode" "$MESH" --max-edge 0.01 --cover
expect_2 "max-edge with random points" "$MESH" --max-edge 0.01 --points 100
expect_2 "cover with random points" "$MESH" --cover --points 100
expect_2 "smooth normals in mesh mode" "$MESH" --smooth-normals
expect_2 "max-edge negative" "$MESH" --mesh-vertices --max-edge -1
expect_2 "mesh mode on a raw cloud" "$T/raw.ply" --mesh-vertices
cp "$MESH" "$T/self.stl"
set +e; "$S" "$T/self.stl" -o "$T/self.stl" 2>/dev/null; rc=$?; set -e
cmp -s "$MESH" "$T/self.stl" && [[ $rc -eq 2 ]] && ok "refuses to overwrite its input" || bad "overwrote its input (rc=$rc)"
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
