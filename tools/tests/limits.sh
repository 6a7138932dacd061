#!/usr/bin/env bash
# Input and work bounds (docs/robustness.md): endless devices, oversized counts, extreme
# coordinates, extreme tables. Each case: exit 2, one stderr line `error: ...` naming the problem,
# nothing written, within 2 s of CPU time and 200 MB of peak memory (/usr/bin/time %U %S %M).
. "$(dirname "$0")/lib.bash" limits
B=$FG_BIN
small_inputs

bounded() {  # name, stderr substring, stdin file, command... (its output, if any, goes to $T/out)
  local name=$1 want=$2 in=$3; shift 3
  rm -f "$T/out"
  local rc
  /usr/bin/time -o "$T/res" -f '%e %U %S %M' timeout 20 "$@" < "$in" > "$T/stdout" 2> "$T/err"; rc=$?
  # The 2 s bound is on CPU time (user + system): wall time depends on what else the machine runs
  # (ctest -j2 beside two other builds); a hang still ends at the 20 s timeout.
  local wall cpu kb
  read -r wall cpu kb < <(tail -1 "$T/res" | awk '{ printf "%s %d %d\n", $1, ($2 + $3) * 1000, $4 }')
  # Under the sanitizers (scripts/sanitize.sh sets FG_SANITIZED) time and memory are ASan's, not ours.
  local fast=1; [ -n "${FG_SANITIZED:-}" ] || { [ "$cpu" -le 2000 ] && [ "$kb" -le 204800 ]; } || fast=0
  if [ $rc = 2 ] && [ "$(wc -l < "$T/err")" = 1 ] && grep -q "^fg-[a-z]*: error: .*$want" "$T/err" && [ ! -e "$T/out" ] &&
     [ ! -s "$T/stdout" ] && [ $fast = 1 ]; then ok "$name (cpu $cpu ms, wall $wall s, $((kb / 1024)) MB)"
  else bad "$name: exit $rc, cpu $cpu ms, wall $wall s, $kb kB, stderr: $(head -c 300 "$T/err")"; fi
}

# 1. Endless devices: /dev/zero (reading it is safe) as a path and as stdin, for every reader.
Z=/dev/zero N=/dev/null L="larger than the limit of"
bounded "fg-cluster /dev/zero" "$L 64 MiB" $N "$B/fg-cluster" -k 2 $Z -o "$T/out"
bounded "fg-cluster < /dev/zero" "$L 64 MiB" $Z "$B/fg-cluster" -k 2 - -o "$T/out"
bounded "fg-fit /dev/zero" "$L" $N "$B/fg-fit" $Z -o "$T/out"
bounded "fg-fit < /dev/zero" "$L" $Z "$B/fg-fit" -o "$T/out"
bounded "fg-filter /dev/zero" "$L" $N "$B/fg-filter" --robot point --envelope "$PLATE" $Z -o "$T/out"
bounded "fg-filter < /dev/zero" "$L" $Z "$B/fg-filter" --robot point --envelope "$PLATE" - -o "$T/out"
bounded "fg-filter --envelope /dev/zero" "$L 4 MiB" $N "$B/fg-filter" --robot point --envelope $Z "$REF" -o "$T/out"
bounded "fg-verify --mesh /dev/zero" "$L" $N "$B/fg-verify" --mesh $Z --envelope "$T/env.json" -r "$T/out"
bounded "fg-verify --envelope /dev/zero" "$L" $N "$B/fg-verify" --mesh "$MESH" --envelope $Z -r "$T/out"
bounded "fg-verify --envelope - < /dev/zero" "$L" $Z "$B/fg-verify" --mesh "$MESH" --envelope - -r "$T/out"
bounded "fg-plot envelope --cloud /dev/zero" "$L" $N "$B/fg-plot" envelope --cloud $Z -o "$T/out"
bounded "fg-plot envelope --cloud - < /dev/zero" "$L" $Z "$B/fg-plot" envelope --cloud - -o "$T/out"
bounded "fg-plot trajectories --ref /dev/zero" "$L" $N "$B/fg-plot" trajectories --ref $Z --safe "$T/safe.csv" -o "$T/out"
bounded "fg-plot sweep --table /dev/zero" "$L 16 MiB" $N "$B/fg-plot" sweep --table $Z -o "$T/out"
bounded "fg-sample /dev/zero" "$L" $N "$B/fg-sample" $Z -o "$T/out"
bounded "fg-sample < /dev/zero" "$L" $Z "$B/fg-sample" - -o "$T/out"
# A character device made here (never the real /dev nodes): the same bound.
if mknod "$T/zero" c 1 5 2>/dev/null; then
  bounded "fg-cluster on a mknod'ed zero device" "$L" $N "$B/fg-cluster" -k 2 "$T/zero" -o "$T/out"
else ok "mknod not permitted here: skipped the mknod'ed device case"; fi
# A regular file over the limit is refused from its size, before reading (sparse: no disk used).
truncate -s 200M "$T/big.ply"
bounded "fg-cluster on a 200 MB file" "$L 64 MiB (209715200 bytes)" $N "$B/fg-cluster" -k 2 "$T/big.ply" -o "$T/out"
rm -f "$T/big.ply"

# 2. Work bounds: super-ellipsoids per envelope, vertices per cloud, rows per table, sweep panels.
python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
se = '{"center":[0.5,0,0.3],"rotation":[[1,0,0],[0,1,0],[0,0,1]],"semi_axes":[0.04,0.02,0.004],"exponent":2}'
open(f"{T}/env20000.json", "w").write('{"format":"fghocbf.envelope","version":1,"superellipsoids":[' + ",".join([se] * 20000) + "]}")
big = '{"center":[1e308,0,0.3],"rotation":[[1,0,0],[0,1,0],[0,0,1]],"semi_axes":[0.04,0.02,0.004],"exponent":2}'
open(f"{T}/env_far.json", "w").write('{"format":"fghocbf.envelope","version":1,"superellipsoids":[' + big + "]}")
h = "ply\nformat ascii 1.0\nelement vertex {n}\nproperty {t} x\nproperty {t} y\nproperty {t} z\nproperty {t} nx\nproperty {t} ny\nproperty {t} nz\nproperty int label\nend_header\n"
rows = "".join(f"{i * 0.01} 0 0 0 0 1 0\n" for i in range(10))
open(f"{T}/far.ply", "w").write(h.format(n=11, t="double") + rows + "1e308 0 0 0 0 1 0\n")
open(f"{T}/f39.ply", "w").write(h.format(n=11, t="float") + rows + "1e39 0 0 0 0 1 0\n")
open(f"{T}/huge_count.ply", "w").write(h.format(n=10**11, t="float") + rows)
mh = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
open(f"{T}/mesh39.ply", "w").write(mh + "0 0 0\n1e39 0 0\n1 1 0\n0 1 0\n3 0 1 2\n")
open(f"{T}/far.csv", "w").write("t,x,y,z\n0,0.5,0,0.5\n1,1e308,0,0.5\n")
open(f"{T}/one_row.csv", "w").write("t,x,y,z\n0,0.5,0,0.5\n")
open(f"{T}/long.csv", "w").write("t,x,y,z\n0,0.5,0,0.5\n1e9,0.5,0.1,0.5\n")
open(f"{T}/vx_only.csv", "w").write("t,x,y,z,vx\n0,0.5,0,0.5,0\n1,0.5,0.1,0.5,0\n")
open(f"{T}/sweep1000.csv", "w").write("mesh,method,k,total_volume\n" + "".join(f"m{i},fg,{k},1e-5\n" for i in range(1000) for k in (1, 2)))
open(f"{T}/rows.csv", "w").write("t,x,y,z\n" + "".join(f"{i},0.5,0,0.5\n" for i in range(1000001)))
open(f"{T}/face20k.obj", "w").write("".join(f"v {i} {i*i % 7} 0\n" for i in range(20000)) + "f " + " ".join(str(i + 1) for i in range(20000)) + "\n")
PY
bounded "fg-verify: 20,000 identical super-ellipsoids" "superellipsoids: 20000 entries, more than the limit of 1000" /dev/null \
  "$B/fg-verify" --mesh "$MESH" --envelope "$T/env20000.json" -r "$T/out"
bounded "fg-plot: 20,000 identical super-ellipsoids" "more than the limit of 1000" /dev/null \
  "$B/fg-plot" envelope --cloud "$T/lab.ply" --envelope "$T/env20000.json" -o "$T/out"
bounded "fg-filter: 20,000 identical super-ellipsoids" "more than the limit of 1000" /dev/null \
  "$B/fg-filter" --robot point --envelope "$T/env20000.json" "$REF" -o "$T/out"
bounded "fg-cluster: 1e11 vertices in the header" "element vertex: 100000000000 vertices, more than the limit of 5000000" /dev/null \
  "$B/fg-cluster" -k 2 "$T/huge_count.ply" -o "$T/out"
bounded "fg-filter: 1,000,001 rows" "more than the limit of 1000000 rows" /dev/null \
  "$B/fg-filter" --robot point --envelope "$PLATE" "$T/rows.csv" -o "$T/out"
bounded "fg-plot sweep: 1,000 meshes" "1000 meshes, more than the limit of 16 panels" /dev/null \
  "$B/fg-plot" sweep --table "$T/sweep1000.csv" -o "$T/out"
bounded "fg-sample --max-edge 1e-9" "more than the limit of 4000000" /dev/null \
  "$B/fg-sample" "$MESH" --mesh-vertices --max-edge 1e-9 -o "$T/out"
bounded "fg-sample: OBJ polygon of 20,000 corners" "face with 20000 corners" /dev/null "$B/fg-sample" "$T/face20k.obj" -o "$T/out"

# 3. Extreme coordinates: refused, not allocated for; float overflow is not finite.
P="outside the plotting range"
bounded "fg-plot envelope: cloud at 1e308" "vertex 10: x = 1e+308 m is outside the range |c| <= 1e+06 m" /dev/null \
  "$B/fg-plot" envelope --cloud "$T/far.ply" -o "$T/out"
bounded "fg-plot envelope: envelope at 1e308" "super-ellipsoid 0 .*$P" /dev/null \
  "$B/fg-plot" envelope --cloud "$T/lab.ply" --envelope "$T/env_far.json" -o "$T/out"
bounded "fg-plot trajectories: safe CSV at 1e308" "$P" /dev/null \
  "$B/fg-plot" trajectories --ref "$REF" --safe "$T/far.csv" -o "$T/out"
bounded "fg-plot trajectories: reference at 1e308" "$P" /dev/null \
  "$B/fg-plot" trajectories --ref "$T/far.csv" --safe "$T/safe.csv" -o "$T/out"
bounded "fg-plot endoscope: safe CSV at 1e308" "$P" /dev/null \
  "$B/fg-plot" endoscope --mesh "$MESH" --safe "$T/far.csv" -o "$T/out"
printf 'solid far\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e30 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid far\n' > "$T/far.stl"
sed 's/1e30/1e300/' "$T/far.stl" > "$T/overflow.stl"
M="vertex 1: coordinate 1.0000000150474662e+30 m is outside the range |c| <= 1e+06 m"
bounded "fg-plot endoscope: mesh at 1e30" "$M" /dev/null \
  "$B/fg-plot" endoscope --mesh "$T/far.stl" --safe "$T/safe.csv" -o "$T/out"
bounded "fg-plot envelope: mesh at 1e30" "$M" /dev/null \
  "$B/fg-plot" envelope --cloud "$T/lab.ply" --mesh "$T/far.stl" -o "$T/out"
bounded "fg-sample: ASCII STL vertex 1e300 (float overflow)" "line 5: '1e300' is outside the float range of STL" /dev/null \
  "$B/fg-sample" "$T/overflow.stl" -o "$T/out"
for tool in fg-cluster fg-plot; do
  args=(-k 2 "$T/f39.ply"); [ $tool = fg-plot ] && args=(envelope --cloud "$T/f39.ply")
  bounded "$tool: float 1e39 (overflow to inf)" "vertex 10: x is not finite" /dev/null "$B/$tool" "${args[@]}" -o "$T/out"
done
bounded "fg-sample: float 1e39 in a PLY mesh" "vertex 1: x is not finite" /dev/null "$B/fg-sample" "$T/mesh39.ply" -o "$T/out"

# 4. Safe-trajectory tables fg-plot cannot draw honestly.
bounded "fg-plot trajectories: one-row CSV" "need at least 2 rows, got 1" /dev/null \
  "$B/fg-plot" trajectories --ref "$REF" --safe "$T/one_row.csv" -o "$T/out"
bounded "fg-plot trajectories: CSV spanning 1e9 s" "t spans 0 .. 1e+09 s, $P" /dev/null \
  "$B/fg-plot" trajectories --ref "$REF" --safe "$T/long.csv" -o "$T/out"
bounded "fg-plot trajectories: vx only" "vx, vy, vz come together" /dev/null \
  "$B/fg-plot" trajectories --ref "$REF" --safe "$T/vx_only.csv" -o "$T/out"

# 5. Mesh files whose name and content disagree; a non-rigid transform.
cp "$MESH" "$T/stl_named.ply"
bounded "fg-sample: an STL named .ply" "not a PLY file" /dev/null "$B/fg-sample" "$T/stl_named.ply" -o "$T/out"
bounded "fg-sample --transform with a scale" "not rigid" /dev/null \
  "$B/fg-sample" "$MESH" --transform 2 0 0 0 0 2 0 0 0 0 2 0 -o "$T/out"
bounded "fg-sample --transform with a reflection" "not rigid" /dev/null \
  "$B/fg-sample" "$MESH" --transform -1 0 0 0 0 1 0 0 0 0 1 0 -o "$T/out"

# 6. A degenerate cluster (one point, two, collinear, identical): one error line from fg-fit.
i=0
for body in "0 0 0 0 0 1 0" "0 0 0 0 0 1 0\n0.1 0 0 0 0 1 0" "0 0 0 0 0 1 0\n0.1 0 0 0 0 1 0\n0.2 0 0 0 0 1 0" \
            "0 0 0 0 0 1 0\n0 0 0 0 0 1 0\n0 0 0 0 0 1 0\n0 0 0 0 0 1 0"; do
  n=$(printf "$body\n" | wc -l); i=$((i + 1))
  printf "ply\nformat ascii 1.0\nelement vertex $n\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nproperty int label\nend_header\n$body\n" > "$T/degenerate$i.ply"
  bounded "fg-fit: degenerate cluster of $n points ($i)" "cluster 0: $n points: a single point or collinear" /dev/null "$B/fg-fit" "$T/degenerate$i.ply" -o "$T/out"
done
exit $fail
