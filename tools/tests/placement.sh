#!/usr/bin/env bash
# Placement, one way everywhere (--scale, --transform), provenance, precision-aware coverage and
# fg-verify query, on testdata/rotor37_sector5.stl placed in the Franka's workspace (rotated
# 112 deg about z, rotor axis moved to x 0.72 m, z 0.28 m). Independent checks in Python: the
# placed vertices, SHA-256 (hashlib), the float32 bound from the STL bytes, placed envelope
# centres, and the exact point-to-mesh distance by brute force over every triangle.
. "$(dirname "$0")/lib.bash" placement
B=$FG_BIN
mesh="$FG_SOURCE_DIR/testdata/rotor37_sector5.stl"
P="-0.37460659341591207,-0.9271838545667874,0,0.72,0.9271838545667874,-0.37460659341591207,0,0,0,0,1,0.28"
Ps=$(echo "$P" | tr , ' ')

# 1. The placed mesh as float32 STL (fg-scene --mesh), and the envelope of the mesh placed in double.
"$B/fg-scene" --mesh "$mesh" --transform "$P" -o "$T/placed.stl" || bad "fg-scene --mesh --transform"
"$B/fg-sample" "$mesh" --transform $Ps -q -o "$T/cloud.ply" &&
  "$B/fg-cluster" "$T/cloud.ply" -k 2 --k-per-part --alpha 0 --seed 1 -q -o "$T/lab.ply" &&
  "$B/fg-fit" "$T/lab.ply" -q -o "$T/env.json" || { bad "placed chain"; exit 1; }
python3 - "$mesh" "$T/env.json" "$T/cloud.ply" "$P" <<'PY' && ok "source recorded (mesh, sha256, transform) in cloud and envelope" || bad "source record"
import hashlib, json, sys
mesh, env, cloud, P = sys.argv[1:]
digest = hashlib.sha256(open(mesh, 'rb').read()).hexdigest()
s = json.load(open(env))["source"]
T = [float(x) for x in P.split(',')]
assert s["sha256"] == digest, s
assert s["scale"] == 1.0 and s["mesh"] == "rotor37_sector5.stl", s["mesh"]
assert [v for row in s["transform"][:3] for v in row] == T and s["transform"][3] == [0, 0, 0, 1], s
head = open(cloud, 'rb').read(4000).split(b"end_header")[0].decode()
assert ("sha256 " + digest) in head and "fghocbf source scale 1 transform" in head, head
PY

# 2. fg-verify --transform with the same transform as fg-sample: accepted, coverage 1.0 (comma and space forms).
"$B/fg-verify" --mesh "$mesh" --transform "$P" --envelope "$T/env.json" --require-coverage 1.0 -q -r "$T/r1.json" &&
  "$B/fg-verify" --mesh "$mesh" --transform $Ps --envelope "$T/env.json" --require-coverage 1.0 -q -r "$T/r1s.json" &&
  ok "fg-verify --transform as fg-sample's: coverage 1.0" || bad "fg-verify --transform rejected or coverage < 1"

# 3. The placed float32 STL verifies with coverage 1.0 within its own precision, stated in the report.
"$B/fg-verify" --mesh "$T/placed.stl" --envelope "$T/env.json" --require-coverage 1.0 -q -r "$T/r2.json" 2> "$T/r2.err" &&
  ok "placed float32 STL: coverage 1.0" || bad "placed float32 STL: $(cat "$T/r2.err")"
grep -q "warning: .*env.json: the envelope was made from .*rotor37_sector5.stl placed with scale 1, transform .*not from .*placed.stl" "$T/r2.err" &&
  ok "another mesh file: a warning naming both" || bad "no warning naming both meshes: $(cat "$T/r2.err")"
python3 - "$T/placed.stl" "$T/r2.json" <<'PY' && ok "tolerance = 2^-24 x max |v| (from the STL bytes)" || bad "precision tolerance"
import json, math, struct, sys
d = open(sys.argv[1], 'rb').read()
n = struct.unpack('<I', d[80:84])[0]
m = 0.0
for i in range(n):
    v = struct.unpack('<12f', d[84 + 50 * i:84 + 50 * i + 48])
    for k in range(1, 4):
        m = max(m, math.sqrt(sum(c * c for c in v[3 * k:3 * k + 3])))
r = json.load(open(sys.argv[2]))
c, p = r["coverage"], r["mesh"]["precision"]
assert p["float32"] is True and p["max_norm"] == m, (p, m)
assert m * 2 ** -24 <= c["tolerance"] <= m * 2 ** -24 * (1 + 1e-6), (c["tolerance"], m)
assert c["complete"] is True and c["covered_fraction"] == 1.0
PY

# 4. The same mesh file placed differently: an error naming both placements (exit 2, one line).
"$B/fg-verify" --mesh "$mesh" --envelope "$T/env.json" -q -r "$T/r3.json" 2> "$T/r3.err"; rc=$?
[ $rc -eq 2 ] && [ "$(wc -l < "$T/r3.err")" -eq 1 ] && [ ! -e "$T/r3.json" ] &&
  grep -q "^fg-[a-z]*: error: .*env.json: different frames: .*placed with scale 1, transform \[\[-0.37460659341591207.* but fg-verify places .* with scale 1, no transform" "$T/r3.err" &&
  ok "frame mismatch: one error naming both" || bad "frame mismatch: exit $rc: $(cat "$T/r3.err")"

# 5. fg-fit --place: the unplaced envelope moved exactly (centres = T c, checked in Python), verified placed.
"$B/fg-sample" "$mesh" -q | "$B/fg-cluster" -k 2 --k-per-part --alpha 0 --seed 1 -q | "$B/fg-fit" -q -o "$T/env0.json"
"$B/fg-fit" --place "$T/env0.json" --transform "$P" -o "$T/envp.json" && ok "fg-fit --place" || bad "fg-fit --place"
python3 - "$T/env0.json" "$T/envp.json" "$P" <<'PY' && ok "placed centres, rotations, semi-axes, volumes" || bad "fg-fit --place values"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
T = [float(x) for x in sys.argv[3].split(',')]
R = [T[0:3], T[4:7], T[8:11]]; t = [T[3], T[7], T[11]]
for s, u in zip(a["superellipsoids"], b["superellipsoids"]):
    c = [sum(R[i][k] * s["center"][k] for k in range(3)) + t[i] for i in range(3)]
    assert max(abs(c[i] - u["center"][i]) for i in range(3)) < 1e-12, (c, u["center"])
    rot = [[sum(R[i][k] * s["rotation"][k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    assert max(abs(rot[i][j] - u["rotation"][i][j]) for i in range(3) for j in range(3)) < 1e-12
    assert u["semi_axes"] == s["semi_axes"] and abs(u["volume"] - s["volume"]) <= 1e-15 * s["volume"]
assert b["source"]["transform"][0][3] == 0.72
PY
"$B/fg-verify" --mesh "$mesh" --transform "$P" --envelope "$T/envp.json" --require-coverage 1.0 -q -r "$T/r4.json" &&
  ok "placed envelope verifies against the placed mesh" || bad "placed envelope coverage"
"$B/fg-fit" --place "$T/env0.json" --scale 0.5 -o "$T/half.json" &&
  python3 -c "import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); assert all(abs(v-0.5*w)<1e-18 for s,u in zip(a['superellipsoids'],b['superellipsoids']) for v,w in zip(u['semi_axes'],s['semi_axes']))" "$T/env0.json" "$T/half.json" &&
  ok "fg-fit --place --scale halves the semi-axes" || bad "fg-fit --place --scale"

# 6. Bad placements: one error line naming --transform (or --scale), exit 2, nothing written, on every tool.
expect2() {  # name pattern command...
  local name=$1 pat=$2; shift 2
  rm -f "$T/out"
  "$@" 2> "$T/err" > /dev/null; local rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && grep -q "^fg-[a-z]*: error: .*$pat" "$T/err" && [ ! -e "$T/out" ] &&
    ok "$name" || bad "$name: exit $rc: $(cat "$T/err")"
}
small=$(blade rotor37_blade.stl)
for tr in "2 0 0 0 0 2 0 0 0 0 2 0" "-1 0 0 0 0 1 0 0 0 0 1 0"; do
  expect2 "fg-sample non-rigid ($tr)" "--transform: not rigid" "$B/fg-sample" "$small" --transform $tr -o "$T/out"
  expect2 "fg-verify non-rigid ($tr)" "--transform: not rigid" "$B/fg-verify" --mesh "$small" --envelope "$T/env.json" --transform $tr -r "$T/out"
  expect2 "fg-scene non-rigid ($tr)" "--transform: not rigid" "$B/fg-scene" --transform $tr -o "$T/out"
  expect2 "fg-fit --place non-rigid ($tr)" "--transform: not rigid" "$B/fg-fit" --place "$T/env0.json" --transform $tr -o "$T/out"
  expect2 "fg-plot non-rigid ($tr)" "--transform: not rigid" "$B/fg-plot" envelope --cloud "$T/lab.ply" --mesh "$small" --transform $tr -o "$T/out"
done
expect2 "9 numbers" "--transform: expected 12 or 16 numbers .*got 9" "$B/fg-verify" --mesh "$small" --envelope "$T/env.json" --transform 1,0,0,0,1,0,0,0,1 -r "$T/out"
expect2 "fg-fit --transform without --place" "only with --place" "$B/fg-fit" "$T/lab.ply" --transform $Ps -o "$T/out"
expect2 "query: bad --point" "--point: expected 3 comma-separated numbers" "$B/fg-verify" query --mesh "$small" --envelope "$T/env.json" --point 1,2 -r "$T/out"

# 7. fg-verify query on the placed sector: a point and a shaft segment in the first passage.
"$B/fg-verify" query --mesh "$T/placed.stl" --envelope "$T/env.json" --point 0.545,-0.062,0.289 \
  --segment 0.60,-0.062,0.289,0.545,-0.062,0.289 --stations 17 -q -r "$T/q.json" && ok "fg-verify query" || bad "fg-verify query"
python3 - "$T/placed.stl" "$T/q.json" <<'PY' && ok "query: mesh distance = brute force, envelope bounds, 4 neighbouring passages with centrelines" || bad "query figures"
import json, math, struct, sys
def sub(a, b): return [a[i] - b[i] for i in range(3)]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def closest(p, a, b, c):  # closest point of triangle abc to p: minimise over the plane, else the edges
    ab, ac, ap = sub(b, a), sub(c, a), sub(p, a)
    d00, d01, d11, d20, d21 = dot(ab, ab), dot(ab, ac), dot(ac, ac), dot(ap, ab), dot(ap, ac)
    den = d00 * d11 - d01 * d01
    if den > 0:
        v = (d11 * d20 - d01 * d21) / den; w = (d00 * d21 - d01 * d20) / den
        if v >= 0 and w >= 0 and v + w <= 1:
            return [a[i] + v * ab[i] + w * ac[i] for i in range(3)]
    best = None
    for x, y in ((a, b), (b, c), (c, a)):
        e = sub(y, x); l = dot(e, e)
        t = 0 if l == 0 else max(0, min(1, dot(sub(p, x), e) / l))
        q = [x[i] + t * e[i] for i in range(3)]
        if best is None or dot(sub(p, q), sub(p, q)) < dot(sub(p, best), sub(p, best)): best = q
    return best
d = open(sys.argv[1], 'rb').read()
n = struct.unpack('<I', d[80:84])[0]
tris = [struct.unpack('<12f', d[84 + 50 * i:84 + 50 * i + 48])[3:] for i in range(n)]
r = json.load(open(sys.argv[2]))
assert r["format"] == "fghocbf.query" and r["blades"] == 5
p = r["queries"][0]["point"]
brute = min(math.dist(p, closest(p, t[0:3], t[3:6], t[6:9])) for t in tris)
m = r["queries"][0]["mesh"]
assert abs(m["distance"] - brute) < 1e-12, (m["distance"], brute)
assert abs(math.dist(m["on_mesh"], p) - m["distance"]) < 1e-12
for q in r["queries"]:
    e = q["envelope"]
    assert e["lower_bound"] <= e["distance"] <= e["lower_bound"] + 1e-9, e
    assert e["distance"] == min(s["distance"] for s in e["superellipsoids"])
    assert abs(math.dist(e["on_query"], e["on_envelope"]) - e["distance"]) < 1e-9
seg = r["queries"][1]
assert seg["mesh"]["distance"] <= m["distance"] + 1e-15 and seg["envelope"]["distance"] <= r["queries"][0]["envelope"]["distance"] + 1e-12
assert [p["blades"] for p in r["passages"]] == [[0, 1], [1, 2], [2, 3], [3, 4]], [p["blades"] for p in r["passages"]]
for p in r["passages"]:
    a, b = p["narrowest"]["points"]
    assert abs(math.dist(a, b) - p["narrowest"]["width"]) < 1e-12 and 0.017 < p["narrowest"]["width"] < 0.019
    assert 0 < p["narrowest"]["envelope_gap"] <= p["narrowest"]["width"] + 1e-12
    line = p["centreline"]
    assert len(line) >= 5, len(line)
    s = [dot(c["point"], p["axis"]) for c in line]
    assert all(x < y for x, y in zip(s, s[1:])), "not ordered along the axis"
    for c in line:
        da, db = math.dist(c["point"], c["on_blades"][0]), math.dist(c["point"], c["on_blades"][1])
        assert abs(da - db) < 1e-3 * (da + db) and abs(c["width"] - da - db) < 1e-12 and abs(c["clearance"] - min(da, db)) < 1e-15
        assert 0 <= c["envelope_width"] <= math.dist(*c["on_blades"]) + 1e-12
PY

# 8. fg-verify's passage figures: neighbouring pairs only, with their locations.
python3 - "$T/r2.json" <<'PY' && ok "report: passages of neighbouring blades, with locations" || bad "report passages"
import json, sys
f = json.load(open(sys.argv[1]))["free_space"]
assert [p["blades"] for p in f["passages"]] == [[0, 1], [1, 2], [2, 3], [3, 4]], [p["blades"] for p in f["passages"]]
for p in f["passages"]:
    assert len(p["free_min_ray"]) == 2 and len(p["narrowest"]["points"]) == 2 and p["narrowest"]["width"] > 0.017
PY

# 9. fg-cluster: -k spread unevenly over the sector's blades is a loud warning; an even split is not.
"$B/fg-cluster" "$T/cloud.ply" -k 6 --alpha 0 -q -o "$T/k6.ply" 2> "$T/k6.err" &&
  grep -q "warning: .*-k 6 is spread over 5 separate parts (blades) by vertex count: 1 to 2 super-ellipsoids per part; -k 2 --k-per-part" "$T/k6.err" &&
  ok "-k 6 over 5 blades: warning" || bad "-k 6 warning: $(cat "$T/k6.err")"
"$B/fg-cluster" "$T/cloud.ply" -k 10 --alpha 0 -q -o "$T/k10.ply" 2> "$T/k10.err" && [ ! -s "$T/k10.err" ] &&
  ok "-k 10 over 5 equal blades: no warning" || bad "-k 10: $(cat "$T/k10.err")"
exit $fail
