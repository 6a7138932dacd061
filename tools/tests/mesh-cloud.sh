#!/usr/bin/env bash
# The mesh-cloud chain as binaries: fg-sample --mesh-vertices | fg-cluster --alpha search | fg-fit |
# fg-verify --require-coverage 1.0 on a blade (K 6) and a 5-blade sector (K 20): exit 0, every
# triangle certified (fg-verify), and independently (scripts/fgpy.py: the faces read back from the
# PLY, each triangle's three vertices at sigma <= 0 in one super-ellipsoid); byte-identical reruns;
# --max-edge keeps coverage 1.0; bad faces and bad flags exit 2 with one error line, nothing written.
. "$(dirname "$0")/lib.bash" mesh-cloud
export PYTHONPATH="$FG_SOURCE_DIR/scripts${PYTHONPATH:+:$PYTHONPATH}"

# Every face inside one super-ellipsoid, by fgpy's own PLY reader and sigma; prints a summary.
faces_check() {  # envelope.json labelled.ply
  python3 - "$1" "$2" <<'EOF'
import sys
import fgpy
env = fgpy.read_envelope(sys.argv[1])
cols, comments, faces = fgpy.read_ply_with_faces(sys.argv[2])
P = list(zip(cols['x'], cols['y'], cols['z']))
ses = env['superellipsoids']
if not faces:
    sys.exit('no faces in ' + sys.argv[2])
if env.get('enclosure') != 'faces' or env.get('faces') != len(faces):
    sys.exit('envelope does not record the face enclosure: %r %r' % (env.get('enclosure'), env.get('faces')))
if 'cover_radius' in ' '.join(comments):
    sys.exit('mesh cloud carries a cover_radius comment')
bad = 0
for f in faces:
    if not any(all(fgpy.sigma(se, P[v]) <= 0 for v in f) for se in ses):
        bad += 1
print('%d faces, %d not inside one super-ellipsoid' % (len(faces), bad))
sys.exit(1 if bad else 0)
EOF
}

chain() {  # mesh K tag [sample flags...]
  local m="$1" k="$2" tag="$3"; shift 3
  "$FG_BIN/fg-sample" -q --mesh-vertices "$@" "$m" > "$T/$tag.cloud.ply" &&
    "$FG_BIN/fg-cluster" -q -k "$k" --alpha search --seed 1 "$T/$tag.cloud.ply" > "$T/$tag.lab.ply" &&
    "$FG_BIN/fg-fit" -q "$T/$tag.lab.ply" > "$T/$tag.env.json"
}

for spec in "rotor37_blade.stl 6" "rotor37_sector5.stl 20"; do
  set -- $spec
  b="$1" k="$2" m=$(blade "$1")
  if ! chain "$m" "$k" "$b"; then bad "$b: chain failed"; continue; fi
  "$FG_BIN/fg-verify" -q --mesh "$m" --envelope "$T/$b.env.json" --require-coverage 1.0 -r "$T/$b.report.json"
  rc=$?
  cert=$(python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['coverage']; print(c['certified_fraction'], c['covered_fraction'])" "$T/$b.report.json")
  [ $rc -eq 0 ] && [ "$cert" = "1.0 1.0" ] && ok "$b K $k: fg-verify exit 0, certified and covered fraction $cert" ||
    bad "$b K $k: fg-verify rc $rc, certified/covered $cert"
  if out=$(faces_check "$T/$b.env.json" "$T/$b.lab.ply"); then ok "$b: independent check: $out"; else bad "$b: $out"; fi
  # Faces pass through fg-cluster unchanged, labels on the vertices.
  python3 -c "
import sys, fgpy
a = fgpy.read_ply_with_faces(sys.argv[1]); b = fgpy.read_ply_with_faces(sys.argv[2])
sys.exit(0 if a[2] == b[2] and len(b[0]['label']) == len(a[0]['x']) and b[0]['x'] == a[0]['x'] else 1)" \
    "$T/$b.cloud.ply" "$T/$b.lab.ply" && ok "$b: faces and points unchanged by fg-cluster" || bad "$b: fg-cluster changed the faces"
  mkdir -p "$T/again"
  T0="$T"; T="$T/again"; chain "$m" "$k" "$b"; T="$T0"
  for f in cloud.ply lab.ply env.json; do
    cmp -s "$T/$b.$f" "$T/again/$b.$f" && ok "$b: $f byte-identical on rerun" || bad "$b: $f differs on rerun"
  done
done

# Subdivided: more, smaller triangles; the original mesh stays covered.
m=$(blade rotor37_blade.stl)
if chain "$m" 6 sub --max-edge 0.004; then
  "$FG_BIN/fg-verify" -q --mesh "$m" --envelope "$T/sub.env.json" --require-coverage 1.0 -r "$T/sub.report.json" &&
    ok "--max-edge 0.004: fg-verify coverage 1.0" || bad "--max-edge 0.004: fg-verify exit $?"
  if out=$(faces_check "$T/sub.env.json" "$T/sub.lab.ply"); then ok "--max-edge: independent check: $out"; else bad "--max-edge: $out"; fi
  n0=$(grep -a -m1 '^element vertex' "$T/rotor37_blade.stl.cloud.ply"); n1=$(grep -a -m1 '^element vertex' "$T/sub.cloud.ply")
  [ "${n1##* }" -gt "${n0##* }" ] && ok "--max-edge: ${n0##* } -> ${n1##* } vertices" || bad "--max-edge: $n0 -> $n1"
else bad "--max-edge: chain failed"; fi

# Bad input: one "error:" line, exit 2, no output file.
expect2() {  # name, substring, command...
  local name="$1" sub="$2"; shift 2
  rm -f "$T/out"
  "$@" -o "$T/out" 2> "$T/err.txt" > /dev/null; local rc=$?
  if [ $rc -eq 2 ] && grep -q "^fg-[a-z]*: error: .*$sub" "$T/err.txt" && [ ! -e "$T/out" ] && [ "$(grep -c '^fg-[a-z]*: error:' "$T/err.txt")" -eq 1 ]; then ok "bad input: $name"
  else bad "bad input: $name (rc $rc: $(cat "$T/err.txt"))"; fi
}
H='ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n0 1 0 0 0 1 0\n1 1 0 0 0 1 0\n'
printf "$H"'3 0 1 2\n4 0 1 3 2\n' > "$T/quad.ply"
printf "$H"'3 0 1 2\n3 1 3 4\n' > "$T/range.ply"
printf "$H"'3 0 1 2\n3 1 3 3\n' > "$T/degenerate.ply"
for tool in fg-cluster fg-fit; do
  expect2 "$tool: quad face" "face 1: has 4 vertices, expected 3" "$FG_BIN/$tool" --thickness 0.01 "$T/quad.ply"
  expect2 "$tool: face index out of range" "face 1: vertex index 4 out of range" "$FG_BIN/$tool" --thickness 0.01 "$T/range.ply"
  expect2 "$tool: degenerate face" "face 1: repeated vertex index 3" "$FG_BIN/$tool" --thickness 0.01 "$T/degenerate.ply"
done
printf 'ply\nformat ascii 1.0\ncomment fghocbf cover_radius 0.001\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n0 1 0 0 0 1 0\n3 0 1 2\n' > "$T/both.ply"
expect2 "fg-fit: faces and a cover radius" "faces and a cover_radius" "$FG_BIN/fg-fit" --thickness 0.01 "$T/both.ply"
"$FG_BIN/fg-sample" -q --points 50 "$m" > "$T/raw.ply"
expect2 "fg-sample: --mesh-vertices on a point cloud" "no faces" "$FG_BIN/fg-sample" --mesh-vertices "$T/raw.ply"
expect2 "fg-sample: negative --max-edge" "max-edge" "$FG_BIN/fg-sample" --mesh-vertices --max-edge -1 "$m"
expect2 "fg-sample: --max-edge with --cover" "max-edge" "$FG_BIN/fg-sample" --max-edge 0.01 --cover "$m"
expect2 "fg-sample: --mesh-vertices with --points" "points" "$FG_BIN/fg-sample" --mesh-vertices --points 10 "$m"
exit $fail
