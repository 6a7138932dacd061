#!/usr/bin/env bash
# fg-plot as a binary: each subcommand on small generated data, PNG size and determinism, stdout
# output, and bad input of each kind (exit 2, one "error: " line, no file left behind).
set -euo pipefail
: "${FG_BIN:?}" "${FG_TMP:?}"
T="$FG_TMP/fg-plot"
rm -rf "$T" && mkdir -p "$T"
P="$FG_BIN/fg-plot"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two clusters of points on two flat boxes, labels 0 and 1.
{
  echo "ply"; echo "format ascii 1.0"; echo "element vertex 200"
  echo "property double x"; echo "property double y"; echo "property double z"; echo "property int label"
  echo "end_header"
  awk 'BEGIN { for (i = 0; i < 100; i++) { a = i * 0.0628; printf "%.6f %.6f %.6f 0\n", 0.5 + 0.04*cos(a), 0.1 + 0.02*sin(a), 0.3 + 0.004*sin(3*a) }
               for (i = 0; i < 100; i++) { a = i * 0.0628; printf "%.6f %.6f %.6f 1\n", 0.56 + 0.03*cos(a), 0.16 + 0.02*sin(a), 0.31 }}'
} > "$T/cloud.ply"
cat > "$T/env.json" <<'JSON'
{"format": "fghocbf.envelope", "version": 1, "units": "m", "method": "fg-normal-kmeans", "alpha": 0.37,
 "superellipsoids": [
  {"center": [0.5, 0.1, 0.3], "rotation": [[1,0,0],[0,1,0],[0,0,1]], "semi_axes": [0.041, 0.021, 0.006], "exponent": 2, "points": 100, "volume": 1.6e-5},
  {"center": [0.56, 0.16, 0.31], "rotation": [[1,0,0],[0,1,0],[0,0,1]], "semi_axes": [0.031, 0.021, 0.004], "exponent": 1, "points": 100, "volume": 1.1e-5}],
 "total_volume": 2.7e-5}
JSON
awk 'BEGIN { print "t,x,y,z"; for (i = 0; i <= 40; i++) { t = i * 0.05; printf "%g,%g,0.1,0.32\n", t, 0.4 + 0.1*t } }' > "$T/ref.csv"
for m in fg-hocbf:0.03 hocbf:-0.08 apf:0.05; do
  name=${m%%:*}; amp=${m#*:}
  awk -v A="$amp" 'BEGIN { print "t,x,y,z,vx,vy,vz,xr,yr,zr,h_min"; for (i = 0; i <= 40; i++) { t = i * 0.05
    printf "%g,%g,%g,0.32,0,0,0,%g,0.1,0.32,0.5\n", t, 0.4 + 0.1*t, 0.1 + A*sin(3.14159265*t/2), 0.4 + 0.1*t } }' > "$T/$name.csv"
done
{
  echo "# envelope table"; echo "mesh,method,k,total_volume,union_volume,time_s"
  for k in 2 4 6 8; do
    awk -v k=$k 'BEGIN { printf "blade,fg-normal-kmeans,%d,%g,0,1\nblade,mvse,%d,%g,0,2\nblade,spheres,%d,%g,0,0.5\n", k, 2e-3/k, k, 3e-3/k, k, 6e-3/k }'
  done
} > "$T/table.csv"

png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%d %d\n", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8 }'; }
check_png() {  # file width height
  [ -s "$1" ] || fail "$1 missing"
  [ "$(od -An -c -j1 -N3 "$1" | tr -d ' ')" = "PNG" ] || fail "$1 is not a PNG"
  [ "$(png_size "$1")" = "$2 $3" ] || fail "$1 is $(png_size "$1"), expected $2 $3"
  [ "$(stat -c %s "$1")" -gt 20000 ] || fail "$1 is suspiciously small (blank?)"
}

"$P" envelope --cloud "$T/cloud.ply" --envelope "$T/env.json" -o "$T/env.png" -q
check_png "$T/env.png" 1600 1250
"$P" envelope --cloud "$T/cloud.ply" --envelope "$T/env.json" -q > "$T/env-stdout.png"
cmp "$T/env.png" "$T/env-stdout.png" || fail "stdout output differs from -o output"
"$P" envelope --cloud "$T/cloud.ply" --envelope "$T/env.json" -o "$T/env2.png" -q
cmp "$T/env.png" "$T/env2.png" || fail "envelope picture not deterministic"

"$P" trajectories --envelope "$T/env.json" --ref "$T/ref.csv" --safe "fg-hocbf=$T/fg-hocbf.csv" \
  --safe "hocbf=$T/hocbf.csv" --safe "$T/apf.csv" -o "$T/fig7.png" --width 1200 --height 900 2> "$T/fig7.err"
check_png "$T/fig7.png" 1200 900
# Detour = max |p - p_ref| = |amplitude| (the sine peaks at a sample); apf's name is its file stem.
for m in fg-hocbf:0.03 hocbf:0.08 apf:0.05; do
  awk -v n="${m%%:*}" -v want="${m#*:}" '$2 == n":" && $3 == "detour" { v = $5; found = 1 }
    END { d = v - want; if (!found || d > 1e-6 || d < -1e-6) exit 1 }' "$T/fig7.err" ||
    fail "${m%%:*}: detour length wrong or missing: $(cat "$T/fig7.err")"
done

"$P" sweep --table "$T/table.csv" -o "$T/sweep.png" -q
check_png "$T/sweep.png" 1400 595
"$P" sweep --table "$T/table.csv" -o "$T/sweep2.png" -q
cmp "$T/sweep.png" "$T/sweep2.png" || fail "sweep picture not deterministic"

# Endoscope on the bundled Rotor 37 blade: a straight pass beside it, looking along +x/+y.
: "${FG_SOURCE_DIR:?}"
BLADE="$FG_SOURCE_DIR/testdata/rotor37_blade.stl"
awk 'BEGIN { print "t,x,y,z"; for (i = 0; i <= 20; i++) { t = i * 0.1; printf "%g,%g,%g,0.02\n", t, -0.09 + 0.035*t, 0.16 + 0.05*t } }' > "$T/pass.csv"
sed -e 's/0.5, 0.1, 0.3/0.0, 0.195, 0.02/' -e 's/0.56, 0.16, 0.31/0.0, 0.235, 0.02/' "$T/env.json" > "$T/blade-env.json"
"$P" endoscope --mesh "$BLADE" --envelope "$T/blade-env.json" --safe "$T/pass.csv" --frames 4 \
  --frame-width 160 --frame-height 120 --video "$T/endo.avi" -o "$T/endo.png" -q
[ -s "$T/endo.png" ] || fail "endoscope strip missing"
[ "$(png_size "$T/endo.png")" = "710 277" ] || fail "endoscope strip is $(png_size "$T/endo.png")"
[ -s "$T/endo.avi" ] || fail "endoscope video missing (MJPG works in this OpenCV)"
"$P" endoscope --mesh "$BLADE" --envelope "$T/blade-env.json" --safe "$T/pass.csv" --frames 4 \
  --frame-width 160 --frame-height 120 -o "$T/endo2.png" -q
cmp "$T/endo.png" "$T/endo2.png" || fail "endoscope strip not deterministic"

# The arm on a real Franka run of fg-filter: links 1-7 and the endoscope (the reference ends moving:
# its task is not the point here).
awk 'BEGIN { print "t,x,y,z"; for (i = 0; i <= 500; i++) { t = i * 0.002; printf "%g,%g,0.0,0.35\n", t, 0.45 + 0.1*t } }' > "$T/arm-ref.csv"
"$FG_BIN/fg-filter" --envelope "$T/env.json" --robot franka --allow-unfinished "$T/arm-ref.csv" -q -o "$T/arm-safe.csv"
"$P" arm --envelope "$T/env.json" --safe "$T/arm-safe.csv" --frames 3 -o "$T/arm.png" -q
check_png "$T/arm.png" 1099 1427
"$P" arm --envelope "$T/env.json" --safe "$T/arm-safe.csv" --frames 3 -q > "$T/arm2.png"
cmp "$T/arm.png" "$T/arm2.png" || fail "arm picture not deterministic"
# The endoscope looks along the tool axis when the CSV has q, along the velocity when not.
"$P" endoscope --mesh "$BLADE" --envelope "$T/blade-env.json" --safe "$T/arm-safe.csv" --frames 2 \
  --frame-width 160 --frame-height 120 -o "$T/endo-q.png" 2> "$T/endo-q.err"
grep -q "camera along the tool axis" "$T/endo-q.err" || fail "endoscope with q: $(cat "$T/endo-q.err")"
"$P" endoscope --mesh "$BLADE" --envelope "$T/blade-env.json" --safe "$T/arm-safe.csv" --frames 2 \
  --frame-width 160 --frame-height 120 -q -o "$T/endo-q2.png"
cmp "$T/endo-q.png" "$T/endo-q2.png" || fail "endoscope from q not deterministic"
"$P" endoscope --mesh "$BLADE" --envelope "$T/blade-env.json" --safe "$T/pass.csv" --frames 4 \
  --frame-width 160 --frame-height 120 -o "$T/endo3.png" 2> "$T/endo3.err"
grep -q "camera along the velocity" "$T/endo3.err" || fail "endoscope without q: $(cat "$T/endo3.err")"
# --from/--to: the frames spread over that span only; the last instant is the span's last row.
"$P" arm --envelope "$T/env.json" --safe "$T/arm-safe.csv" --frames 2 --from 0.25 --to 0.5 -o "$T/arm-w.png" -q
"$P" arm --envelope "$T/env.json" --safe "$T/arm-safe.csv" --frames 2 -o "$T/arm-2.png" -q
check_png "$T/arm-w.png" 1099 1427
cmp -s "$T/arm-2.png" "$T/arm-w.png" && fail "arm --from/--to changed nothing"

# Bad input: exit 2, exactly one line starting "error: " that contains $2, and no output file.
expect_bad() {  # name, expected substring, args...
  local name=$1 want=$2; shift 2
  rm -f "$T/bad.png"
  set +e; "$P" "$@" -o "$T/bad.png" > "$T/bad.out" 2> "$T/bad.err"; local rc=$?; set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat "$T/bad.err"))"
  [ "$(wc -l < "$T/bad.err")" -eq 1 ] || fail "$name: stderr not one line: $(cat "$T/bad.err")"
  grep -q '^fg-[a-z]*: error: ' "$T/bad.err" || fail "$name: no 'error: ' prefix: $(cat "$T/bad.err")"
  grep -qF -- "$want" "$T/bad.err" || fail "$name: stderr lacks '$want': $(cat "$T/bad.err")"
  [ ! -e "$T/bad.png" ] || fail "$name: output file written"
  ls "$T" | grep -q '^bad.png.' && fail "$name: temporary file left behind"
  return 0
}
echo "ply" > "$T/broken.ply"
sed 's/"semi_axes": \[0.041/"semi_axes": [-0.041/' "$T/env.json" > "$T/neg.json"
printf 't,x,z\n0,1,2\n' > "$T/noy.csv"
printf 'mesh,method,k,total_volume\nblade,fg,x,1\n' > "$T/badk.csv"
expect_bad "missing cloud file" "$T/nope.ply" envelope --cloud "$T/nope.ply"
expect_bad "broken ply" "broken.ply" envelope --cloud "$T/broken.ply"
expect_bad "negative semi-axis" "semi_axes" envelope --cloud "$T/cloud.ply" --envelope "$T/neg.json"
expect_bad "safe csv without y" "noy.csv" trajectories --ref "$T/ref.csv" --safe "x=$T/noy.csv"
expect_bad "bad safe spec" "--safe" trajectories --ref "$T/ref.csv" --safe "=$T/apf.csv"
expect_bad "bad k" "line 2: k: not a number" sweep --table "$T/badk.csv"
expect_bad "unknown mesh" "no rows for mesh 'other'" sweep --table "$T/table.csv" --mesh other
expect_bad "no subcommand" "subcommand"
expect_bad "missing --ref" "--ref" trajectories --safe "$T/apf.csv"
expect_bad "missing mesh" "nope.stl" endoscope --mesh "$T/nope.stl" --safe "$T/pass.csv" --video "$T/bad.avi"
[ ! -e "$T/bad.avi" ] || fail "video written on bad input"
expect_bad "zero frames" "--frames" endoscope --mesh "$BLADE" --safe "$T/pass.csv" --frames 0
expect_bad "video to stdout" "--video" endoscope --mesh "$BLADE" --safe "$T/pass.csv" --frames 1 --video -
expect_bad "arm without q columns" "no joint columns" arm --safe "$T/pass.csv"
expect_bad "arm with another tool" "tip from q" arm --safe "$T/arm-safe.csv" --tool-length 0.2
expect_bad "arm too many frames" "--frames" arm --safe "$T/arm-safe.csv" --frames 13
expect_bad "arm zero radius" "--tool-radius" arm --safe "$T/arm-safe.csv" --tool-radius 0
awk -F, 'NR > 1 { $12 = "nan" } { print }' OFS=, "$T/arm-safe.csv" > "$T/arm-nan.csv"
expect_bad "arm q not finite" "q1" arm --safe "$T/arm-nan.csv"
expect_bad "arm missing csv" "nope.csv" arm --safe "$T/nope.csv"
expect_bad "arm window reversed" "--from" arm --safe "$T/arm-safe.csv" --from 0.8 --to 0.2
expect_bad "endoscope empty window" "no row with t in" endoscope --mesh "$BLADE" --safe "$T/pass.csv" --from 5 --to 6
echo "fg-plot: all checks passed"
