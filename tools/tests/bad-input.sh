#!/usr/bin/env bash
# Bad option values and malformed meshes, tool by tool: exit 2, exactly one stderr line
# `<tool>: error:` that names the problem, nothing written, within a time limit (a hang is a
# failure, not a wait).
. "$(dirname "$0")/lib.bash" bad-input
B=$FG_BIN
MESH=$(blade rotor37_blade.stl)
"$B/fg-sample" -q "$MESH" --mesh-vertices --max-edge 0.01 -o "$T/cloud.ply" &&
  "$B/fg-cluster" -q -k 2 --alpha 0 "$T/cloud.ply" -o "$T/lab.ply" &&
  "$B/fg-fit" -q "$T/lab.ply" -o "$T/env.json" || { bad "set-up chain"; exit 1; }

expect2() {  # name, stderr substring, command... (its output, if any, goes to $T/out)
  local name=$1 want=$2; shift 2
  rm -f "$T/out"
  timeout 20 "$@" > "$T/stdout" 2> "$T/err"; local rc=$?
  if [ $rc = 2 ] && [ "$(wc -l < "$T/err")" = 1 ] && grep -q "^fg-[a-z]*: error: .*$want" "$T/err" && [ ! -e "$T/out" ] &&
     [ ! -s "$T/stdout" ]; then ok "$name"
  else bad "$name: exit $rc, stderr: $(head -c 300 "$T/err")"; fi
}

# Option values: NaN, negative, zero or beyond a bound.
for v in nan -1 1.5; do
  expect2 "fg-verify --require-coverage $v" "require-coverage" "$B/fg-verify" --mesh "$MESH" --envelope "$T/env.json" --require-coverage $v -r "$T/out"
done
for v in 0 -1 nan; do
  expect2 "fg-verify --sample-spacing $v" "sample-spacing" "$B/fg-verify" --mesh "$MESH" --envelope "$T/env.json" --sample-spacing $v -r "$T/out"
done
expect2 "fg-verify --volume-resolution 100000" "volume-resolution" "$B/fg-verify" --mesh "$MESH" --envelope "$T/env.json" --volume-resolution 100000 -r "$T/out"
expect2 "fg-cluster --max-iterations -1" "max-iterations" "$B/fg-cluster" -k 2 --max-iterations -1 "$T/cloud.ply" -o "$T/out"
expect2 "fg-cluster --tolerance nan" "tolerance" "$B/fg-cluster" -k 2 --tolerance nan "$T/cloud.ply" -o "$T/out"
expect2 "fg-fit --evaluations -1" "evaluations" "$B/fg-fit" --evaluations -1 "$T/lab.ply" -o "$T/out"
expect2 "fg-fit --exponent inf" "exponent" "$B/fg-fit" --exponent inf "$T/lab.ply" -o "$T/out"
for tool in fg-sample fg-cluster; do
  expect2 "$tool --seed -1" "seed.*must be an integer" "$B/$tool" --seed -1 "$( [ $tool = fg-sample ] && echo "$MESH" || echo "$T/cloud.ply")" -o "$T/out"
done
# An empty pipe: the failure is most likely the command before it.
for tool in fg-cluster fg-fit fg-filter; do
  a=""; [ $tool = fg-filter ] && a="--robot point --envelope $T/env.json"
  expect2 "$tool on an empty pipe" "<stdin>: empty input (did the previous command in the pipe fail?)" \
    bash -c "false | \"$B/$tool\" $a -o \"$T/out\""
done
# --seed only where a random choice changes the output (fg-sample, fg-cluster, fg-verify).
expect2 "fg-fit --seed: not an option" "not expected:.*--seed" "$B/fg-fit" --seed 1 "$T/lab.ply" -o "$T/out"
expect2 "fg-scene --seed: not an option" "not expected:.*--seed" "$B/fg-scene" --seed 1 -o "$T/out"
expect2 "fg-sample --scale nan" "scale" "$B/fg-sample" --scale nan "$MESH" -o "$T/out"
expect2 "fg-plot --width 100000" "width" "$B/fg-plot" envelope --cloud "$T/lab.ply" --width 100000 -o "$T/out"
expect2 "fg-plot endoscope --fov 0" "fov" "$B/fg-plot" endoscope --mesh "$MESH" --safe /dev/null --fov 0 -o "$T/out"

# fg-fit: an unclustered cloud says what to run; a failing run with a points-only cloud prints its
# error alone (the cover_radius warning only after a success).
expect2 "fg-fit: unclustered cloud" "property label missing (an unclustered cloud: run fg-cluster first" "$B/fg-fit" "$T/cloud.ply" -o "$T/out"
"$B/fg-sample" -q "$MESH" --points 300 --seed 1 -o "$T/points.ply" && "$B/fg-cluster" -q -k 2 "$T/points.ply" -o "$T/points_lab.ply"
expect2 "fg-fit: points-only cloud, failing output: one line" "no such directory" "$B/fg-fit" "$T/points_lab.ply" -o "$T/missing/out.json"

# fg-filter: option values, and a reference whose time span would need unbounded memory.
PLATE=$FG_SOURCE_DIR/testdata/filter/plate.json
REF=$FG_SOURCE_DIR/testdata/filter/ref_through.csv
for a in "--stiffness -400" "--apf-range 0" "--guide-rim-stiffness nan" "--rate inf" "--alpha1 0" "--beta 2"; do
  expect2 "fg-filter $a" "${a%% *}: must be a finite number" "$B/fg-filter" --robot point --envelope "$PLATE" "$REF" $a -o "$T/out"
done
printf 't,x,y,z\n0,0.5,0,0.5\n1e308,0.5,0,0.5\n' > "$T/long_t.csv"
expect2 "fg-filter: 1e308 s reference" "more than the limit of 500000" "$B/fg-filter" --robot point --envelope "$PLATE" "$T/long_t.csv" -o "$T/out"

# Every value an option may not take (NaN, infinities, 2^64, negative where meaningless), and work
# multiplied by options beyond its documented ceiling (docs/robustness.md "Limits").
for v in nan inf -inf 1e400 2; do
  expect2 "fg-filter --clearance $v" "clearance: must be a finite number" "$B/fg-filter" --robot point --envelope "$PLATE" "$REF" --clearance $v -o "$T/out"
done
for o in --tool-length --tool-radius --cull-distance --target-tolerance; do
  expect2 "fg-filter $o nan" "${o#--}: must be a finite number" "$B/fg-filter" --robot point --envelope "$PLATE" "$REF" $o nan -o "$T/out"
done
# Other control rates stay the point robot's (the Franka's are refused: tools/tests/fg-filter-franka.sh).
"$B/fg-filter" -q --robot point --envelope "$PLATE" "$REF" --rate 500 -o "$T/rate500.csv" && [ -s "$T/rate500.csv" ] &&
  ok "fg-filter --robot point --rate 500 runs" || bad "fg-filter --robot point --rate 500"
expect2 "fg-filter --target-tolerance -1" "target-tolerance: must be a finite number" "$B/fg-filter" --robot point --envelope "$PLATE" "$REF" --target-tolerance -1 -o "$T/out"
expect2 "fg-filter --tracking bogus" "--tracking: expected paper or decoupled" "$B/fg-filter" --robot point --envelope "$PLATE" "$REF" --tracking bogus -o "$T/out"
expect2 "fg-sample --seed 2^64" "seed.*must be an integer in \[0, 2^64)" "$B/fg-sample" --seed 18446744073709551616 "$MESH" -o "$T/out"
"$B/fg-sample" -q --seed 18446744073709551615 "$MESH" --points 10 -o "$T/seed.ply" && ok "fg-sample --seed 2^64-1 accepted" || bad "fg-sample --seed 2^64-1"
expect2 "fg-sample --spacing 1e-5 (too many darts)" "spacing 1e-05 is too small for this mesh (would throw .* darts, limit 1e+07)" \
  "$B/fg-sample" "$MESH" --spacing 1e-5 -o "$T/out"
expect2 "fg-sample --spacing 1e-400 (underflow: 0)" "spacing: must be a positive number, got 0" "$B/fg-sample" "$MESH" --spacing 1e-400 -o "$T/out"
for a in "--chord 1e300" "--span 1e300" "--chord nan" "--pitch nan --cascade 2" "--chord-points 100000 --span-stations 100000" \
         "--cascade 1000 --span-stations 2000 --pitch 0.2"; do
  expect2 "fg-scene $a" "make_blade_scene: \|must be a finite number\|must be" "$B/fg-scene" $a -o "$T/out.stl"
done
expect2 "fg-scene: 4e10 triangles" "more than the limit of 3000000" "$B/fg-scene" --chord-points 100000 --span-stations 100000 -o "$T/out.stl"
# Every fg-scene number is checked by its option's name when parsed (the library's messages named
# its own fields, and 2^64 degrees of twist or rpy were built).
for o in --chord-tip --camber --camber-pos --thickness --twist-hub --twist-tip --lean --sweep --stack --chord-points; do
  for v in nan 18446744073709551616; do
    expect2 "fg-scene $o $v" "${o#--}: must be a finite number in" "$B/fg-scene" $o $v -o "$T/out.stl"
  done
done
expect2 "fg-scene --rpy 0,0,1e30" "rpy: must be a finite number in \[-360, 360\]" "$B/fg-scene" --rpy 0,0,1e30 -o "$T/out.stl"
expect2 "fg-scene --position nan,0,0" "position: must be a finite number" "$B/fg-scene" --position nan,0,0 -o "$T/out.stl"
# fg-sample lengths beyond a kilometre (2^64 m sampled nothing, exit 0).
for o in --spacing --cover-spacing --max-edge; do
  expect2 "fg-sample $o 2^64" "${o#--}: must be at most 1000 m" "$B/fg-sample" "$MESH" $o 18446744073709551616 -o "$T/out"
done
python3 -c "
import json; se={'center':[0.5,0,0.3],'rotation':[[1,0,0],[0,1,0],[0,0,1]],'semi_axes':[0.04,0.02,0.004],'exponent':2}
json.dump({'format':'fghocbf.envelope','version':1,'superellipsoids':[se]*20}, open('$T/env20.json','w'))"
expect2 "fg-verify --export-level 8 of 20 super-ellipsoids" "export-envelope .*: 26214400 triangles, more than the limit of 3000000" \
  "$B/fg-verify" --mesh "$MESH" --envelope "$T/env20.json" --export-level 8 --export-envelope "$T/out.stl" -r "$T/out"
# Within the old 4,000,000-triangle limit but over 1 GB when written through assimp (1.15 and
# 1.14 GB): now refused from the estimate.
expect2 "fg-verify --export-level 7 of 20 super-ellipsoids" "export-envelope .*: 6553600 triangles, more than the limit of 3000000" \
  "$B/fg-verify" --mesh "$MESH" --envelope "$T/env20.json" --export-level 7 --export-envelope "$T/out.stl" -r "$T/out"
expect2 "fg-scene 1000 x 999 stations (4e6 triangles)" "about 4e+06 triangles .* more than the limit of 3000000" \
  "$B/fg-scene" --chord-points 1000 --span-stations 999 -o "$T/out.stl"
python3 -c "print('t,x,y,z'); [print(f'{i / 1000},0.5,{i / 3000},0.5') for i in range(300)]" > "$T/safe.csv"
expect2 "fg-plot endoscope 256 frames of 4096 x 4096" "256 frames of 4096 x 4096 are .* pixels, more than the limit" \
  "$B/fg-plot" endoscope --mesh "$MESH" --safe "$T/safe.csv" --frames 256 --frame-width 4096 --frame-height 4096 -o "$T/out"
# Every documented export format is written and reads back.
for ext in stl obj ply gltf glb; do
  rm -f "$T/export.$ext"
  "$B/fg-verify" -q --mesh "$MESH" --envelope "$T/env.json" --volume-resolution 16 --export-level 1 --export-envelope "$T/export.$ext" -r "$T/r.json"
  [ -s "$T/export.$ext" ] && "$B/fg-sample" -q "$T/export.$ext" --mesh-vertices -o "$T/export.ply.out" && ok "fg-verify --export-envelope .$ext" ||
    bad "fg-verify --export-envelope .$ext"
done

# Malformed meshes, for each tool that reads a mesh (fg-sample, fg-verify, fg-plot).
python3 - "$T" <<'PY'
import struct, sys
T = sys.argv[1]
def ply(fmt, body, nv=4, nf=1):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {nf}\nproperty list uchar int vertex_indices\nend_header\n").encode() + body
verts = struct.pack('<12f', 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
face = struct.pack('<B3i', 3, 0, 1, 2)
open(f"{T}/trunc_bin.ply", "wb").write(ply("binary_little_endian", verts + face)[:-20])
open(f"{T}/count255.ply", "wb").write(ply("binary_little_endian", verts + b"\xff" + b"\0" * 12))
open(f"{T}/trunc_ascii.ply", "wb").write(ply("ascii", b"0 0 0\n1 0 0\n"))
open(f"{T}/more_vertices.ply", "wb").write(ply("ascii", b"0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n"))
open(f"{T}/header_cut.ply", "wb").write(b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n")
open(f"{T}/trunc.stl", "wb").write(b"\0" * 80 + struct.pack('<I', 1000) + b"\0" * 100)
open(f"{T}/long_face.obj", "w").write("v 0 0 0\nv 1 0 0\nv 0 1 0\nf" + " 1 2 3" * 30000 + "\n")
PY
for m in trunc_bin.ply:"truncated body" count255.ply:"truncated body" trunc_ascii.ply:"truncated body" \
         more_vertices.ply:"too many values" header_cut.ply:"header" trunc.stl:"not a valid STL file" \
         long_face.obj:"face with 90000 corners"; do
  f=${m%%:*} want=${m#*:}
  expect2 "fg-sample $f" "$want" "$B/fg-sample" "$T/$f" --mesh-vertices -o "$T/out"
  expect2 "fg-verify $f" "$want" "$B/fg-verify" --mesh "$T/$f" --envelope "$T/env.json" -r "$T/out"
  expect2 "fg-plot $f" "$want" "$B/fg-plot" envelope --cloud "$T/lab.ply" --mesh "$T/$f" -o "$T/out"
done
exit $fail
