#!/usr/bin/env bash
# fg-fit as a binary: the default chain on the bundled blades, checked by an independent
# Python evaluation of sigma (every point inside, mesh points inside, closed-form volumes),
# byte-identical reruns, --timing kept out of the JSON, the mesh cloud's faces enclosed by every
# method, and bad inputs (exit 2, nothing written).
. "$(dirname "$0")/lib.bash" fg-fit
check_py="$FG_SOURCE_DIR/tools/tests/fit_check.py"

for b in rotor37_blade.stl rotor67_blade.stl; do
  m=$(blade "$b")
  "$FG_BIN/fg-sample" -q --cover-spacing 0.003 "$m" --ascii > "$T/$b.cloud.ply" || { bad "$b: fg-sample"; continue; }
  "$FG_BIN/fg-cluster" -q -k 6 --alpha 0.5 --seed 1 --ascii "$T/$b.cloud.ply" > "$T/$b.lab.ply" || { bad "$b: fg-cluster"; continue; }
  for meth in optimal paper sphere mvse; do
    if "$FG_BIN/fg-fit" -q --method $meth "$T/$b.lab.ply" --timing "$T/$b.$meth.time.json" > "$T/$b.$meth.json"; then
      if out=$(python3 "$check_py" "$T/$b.$meth.json" "$T/$b.lab.ply" "$m"); then ok "$b $meth: $out"; else bad "$b $meth: $out"; fi
    else bad "$b $meth: fg-fit exit $?"; fi
  done
  "$FG_BIN/fg-fit" -q "$T/$b.lab.ply" > "$T/$b.again.json"
  cmp -s "$T/$b.optimal.json" "$T/$b.again.json" && ok "$b: byte-identical rerun" || bad "$b: rerun differs"
  grep -q solve_time "$T/$b.optimal.json" && bad "$b: solve time in the envelope" || ok "$b: no time in envelope"
  grep -q solve_time_s "$T/$b.optimal.time.json" && ok "$b: --timing written" || bad "$b: --timing missing"
done

# Mesh cloud (fg-sample --mesh-vertices): every method encloses every triangle (each one's three
# vertices at sigma <= 0 in one super-ellipsoid, by fgpy's reader and sigma), and fit_check's
# mesh points are inside; "enclosure": "faces" recorded.
m=$(blade rotor37_blade.stl)
"$FG_BIN/fg-sample" -q --mesh-vertices "$m" > "$T/mesh.cloud.ply" &&
  "$FG_BIN/fg-cluster" -q -k 6 --alpha 0.3 --seed 1 --ascii "$T/mesh.cloud.ply" > "$T/mesh.lab.ply" || bad "mesh cloud: sample/cluster"
for meth in optimal paper sphere mvse; do
  if "$FG_BIN/fg-fit" -q --method $meth "$T/mesh.lab.ply" > "$T/mesh.$meth.json" 2> "$T/mesh.err"; then
    [ -s "$T/mesh.err" ] && bad "mesh $meth: stderr not empty: $(cat "$T/mesh.err")"
    if out=$(python3 "$check_py" "$T/mesh.$meth.json" "$T/mesh.lab.ply" "$m") &&
       out2=$(PYTHONPATH="$FG_SOURCE_DIR/scripts" python3 - "$T/mesh.$meth.json" "$T/mesh.lab.ply" <<'EOF'
import sys, fgpy
env = fgpy.read_envelope(sys.argv[1]); c, _, F = fgpy.read_ply_with_faces(sys.argv[2])
P = list(zip(c['x'], c['y'], c['z']))
assert env['enclosure'] == 'faces' and env['faces'] == len(F) == sum(s['faces'] for s in env['superellipsoids'])
bad = sum(1 for f in F if not any(all(fgpy.sigma(s, P[v]) <= 0 for v in f) for s in env['superellipsoids']))
print('%d faces, %d outside' % (len(F), bad)); sys.exit(1 if bad else 0)
EOF
); then ok "mesh $meth: $out; $out2"; else bad "mesh $meth: $out ${out2:-}"; fi
  else bad "mesh $meth: fg-fit exit $?: $(cat "$T/mesh.err")"; fi
done

# Refinement (--refine): a point or triangle may move to another super-ellipsoid than its label's;
# fit_check then checks the union (every point, every face's three vertices in one common
# super-ellipsoid) and that the volume did not grow against the unrefined fit (--refine 0; the
# default is --refine 10).
"$FG_BIN/fg-fit" -q --refine 0 "$T/mesh.lab.ply" > "$T/mesh.unrefined.json" || bad "mesh --refine 0"
if "$FG_BIN/fg-fit" -q --refine 5 "$T/mesh.lab.ply" > "$T/mesh.refined.json" &&
   out=$(python3 "$check_py" "$T/mesh.refined.json" "$T/mesh.lab.ply" "$m") &&
   python3 -c "import json, sys; a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
sys.exit(0 if a['total_volume'] <= b['total_volume'] and a['refine_moves'] > 0 else 1)" "$T/mesh.refined.json" "$T/mesh.unrefined.json"
then ok "mesh --refine 5: $out"; else bad "mesh --refine 5: ${out:-fg-fit or volume check failed}"; fi

# Bad input: one "error:" line, exit 2, no output file.
m=$(blade rotor37_blade.stl)
expect2() {  # name, substring, command...
  local name="$1" sub="$2"; shift 2
  rm -f "$T/out.json"
  "$@" -o "$T/out.json" 2> "$T/err.txt" > /dev/null; local rc=$?
  if [ $rc -eq 2 ] && grep -q "^fg-[a-z]*: error: .*$sub" "$T/err.txt" && [ ! -e "$T/out.json" ] && [ "$(grep -c '^fg-[a-z]*: error:' "$T/err.txt")" -eq 1 ]; then ok "bad input: $name"
  else bad "bad input: $name (rc $rc: $(cat "$T/err.txt"))"; fi
}
L="$T/rotor37_blade.stl.lab.ply"
expect2 "unlabelled cloud" "label" "$FG_BIN/fg-fit" "$T/rotor37_blade.stl.cloud.ply"
expect2 "zero thickness" "thickness" "$FG_BIN/fg-fit" --method paper --thickness -1 "$L"
expect2 "unknown method" "method" "$FG_BIN/fg-fit" --method cube "$L"
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nend_header\n' > "$T/empty.ply"
expect2 "empty cloud" "empty" "$FG_BIN/fg-fit" "$T/empty.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nend_header\n0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n2 0 0 0 0 1 0\n3 0 0 0 0 1 0\n' > "$T/line.ply"
expect2 "collinear cluster" "collinear" "$FG_BIN/fg-fit" --thickness 0.01 "$T/line.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nend_header\n0 0 0 0 0 0 0\n1 0 0 0 0 1 0\n0 1 0 0 0 1 0\n' > "$T/zeronormal.ply"
expect2 "zero normal" "normal" "$FG_BIN/fg-fit" --thickness 0.01 "$T/zeronormal.ply"
sed 's/^0 0 0 0 0 0 0$/0 0 0 nan 0 1 0/' "$T/zeronormal.ply" > "$T/nannormal.ply"
expect2 "NaN normal" "" "$FG_BIN/fg-fit" --thickness 0.01 "$T/nannormal.ply"
exit $fail
