#!/usr/bin/env bash
# fg-plot's inspection pictures as a binary: section, targets, arm's chosen view and mesh, and
# trajectories' stops, on bundled data (testdata/filter/plate.json with a generated reference
# of two targets run through fg-filter; testdata/rotor37_blade.stl placed beside the first
# target): PNG size, determinism, one content check per picture, and bad input.
set -euo pipefail
: "${FG_BIN:?}" "${FG_TMP:?}" "${FG_SOURCE_DIR:?}"
T="$FG_TMP/fg-plot-inspect"
rm -rf "$T" && mkdir -p "$T"
P="$FG_BIN/fg-plot"
fail() { echo "FAIL: $*" >&2; exit 1; }
PLATE="$FG_SOURCE_DIR/testdata/filter/plate.json"
BLADE="$FG_SOURCE_DIR/testdata/rotor37_blade.stl"
# The blade standing up (its span along z), 0.45 m out along x, beside target 1 at (0.45, 0, 0.36).
TR=1,0,0,0.45,0,0,-1,0.053,0,1,0,0.15

# Two targets: min-jerk moves of 1 s, 0.5 s of settling, then a 0.5 s dwell at each (100 Hz).
python3 - > "$T/ref.csv" <<'PY'
wps = [[0.42, -0.05, 0.36], [0.45, 0.0, 0.36], [0.50, 0.05, 0.33]]
rows, t = [], 0.0
for k in range(1, len(wps)):
    a, b = wps[k - 1], wps[k]
    for i in range(100):
        u = i / 100; s = u**3 * (10 - 15 * u + 6 * u * u)
        rows.append((t, [a[j] + s * (b[j] - a[j]) for j in range(3)], 0)); t += 0.01
    for i in range(50): rows.append((t, b, 0)); t += 0.01
    for i in range(51): rows.append((t, b, k)); t += 0.01
print("t,x,y,z,target")
for t, p, k in rows: print(",".join(repr(v) for v in [round(t, 9)] + p) + "," + str(k))
PY
set +e
"$FG_BIN/fg-filter" --envelope "$PLATE" "$T/ref.csv" -o "$T/safe.csv" --report "$T/report.json" -q 2> "$T/filter.err"
rc=$?
set -e
[ $rc -le 1 ] || fail "fg-filter: exit $rc: $(cat "$T/filter.err")"
"$FG_BIN/fg-sample" -q "$BLADE" --transform $TR --mesh-vertices --max-edge 0.01 | "$FG_BIN/fg-cluster" -q -k 2 --alpha 0 |
  "$FG_BIN/fg-fit" -q -o "$T/blade-env.json"

# Pixels of a PNG (8-bit RGB, any filter) without third-party modules: png.py FILE prints
# "r g b col row" lines for the colours asked (r,g,b arguments), or all non-white with none.
cat > "$T/png.py" <<'PY'
import struct, sys, zlib
def read(path):
    d = open(path, "rb").read(); pos = 8; idat = b""
    while pos < len(d):
        n, typ = struct.unpack(">I4s", d[pos:pos + 8]); body = d[pos + 8:pos + 8 + n]; pos += 12 + n
        if typ == b"IHDR": w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        elif typ == b"IDAT": idat += body
    assert depth == 8 and ctype == 2, "8-bit RGB expected"
    raw = zlib.decompress(idat); stride = 3 * w; out = []; prev = bytearray(stride); i = 0
    for r in range(h):
        f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0; b = prev[x]; c = prev[x - 3] if x >= 3 else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out.append(bytes(line)); prev = line
    return w, h, out
w, h, rows = read(sys.argv[1])
want = {tuple(int(v) for v in a.split(",")) for a in sys.argv[2:]}
for r, line in enumerate(rows):
    for c in range(w):
        px = (line[3 * c + 2], line[3 * c + 1], line[3 * c])  # OpenCV writes B, G, R: decoded as R, G, B
        px = (px[2], px[1], px[0])
        if (want and px in want) or (not want and px != (255, 255, 255)): print(*px, c, r)
PY
pixels() { python3 "$T/png.py" "$@"; }
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%d %d\n", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8 }'; }
check_png() {  # file width height
  [ -s "$1" ] || fail "$1 missing"
  [ "$(od -An -c -j1 -N3 "$1" | tr -d ' ')" = "PNG" ] || fail "$1 is not a PNG"
  [ "$(png_size "$1")" = "$2 $3" ] || fail "$1 is $(png_size "$1"), expected $2 $3"
}

# --- targets: the curve reaches the tolerance line where the report says it first did.
"$P" targets --safe "$T/safe.csv" --report "$T/report.json" --reference "$T/ref.csv" -o "$T/targets.png" 2> "$T/targets.err"
check_png "$T/targets.png" 1200 762
"$P" targets --safe "$T/safe.csv" --report "$T/report.json" --reference "$T/ref.csv" -q -o "$T/targets2.png"
cmp "$T/targets.png" "$T/targets2.png" || fail "targets picture not deterministic"
grep -q "target 1: reached" "$T/targets.err" || fail "targets: $(cat "$T/targets.err")"
grep -q "target 2: missed (blocked on the way)" "$T/targets.err" || fail "targets: $(cat "$T/targets.err")"
pixels "$T/targets.png" 148,0,211 214,39,40 31,119,180 > "$T/targets.px"
python3 - "$T/targets.px" "$T/report.json" <<'PY'
import json, sys
px = [tuple(map(int, l.split())) for l in open(sys.argv[1])]
targets = json.load(open(sys.argv[2]))["task"]["targets"]
for i, tg in enumerate(targets):  # panel i: rows 120 + 322 i .. + 260 (plot_targets' layout)
    top, bottom = 120 + 322 * i, 120 + 322 * i + 260
    mine = [p for p in px if top < p[4] < bottom]
    mark = [(c, r) for (R, G, B, c, r) in mine if (R, G, B) == (148, 0, 211)]
    assert mark, "target %d: no first-within marker" % tg["id"]
    mc = sum(c for c, r in mark) / len(mark); mr = sum(r for c, r in mark) / len(mark)
    tol = [r for (R, G, B, c, r) in mine if (R, G, B) == (214, 39, 40) and c > 110 and c < 1160]
    tol_row = max(set(tol), key=tol.count)
    assert abs(mr - tol_row) <= 1, ("marker row", mr, "tolerance row", tol_row)
    curve = [(c, r) for (R, G, B, c, r) in mine if (R, G, B) == (31, 119, 180)]
    near = [r for c, r in curve if abs(c - mc) <= 10]  # the disc (radius 5) hides the curve under it
    assert near and min(near) <= tol_row <= max(near), ("the curve does not cross the line at the marker", near, tol_row)
    before = [r for c, r in curve if 101 < c < mc - 3]
    assert before and max(before) < tol_row, "target %d: the curve is below the tolerance before first_within_t" % tg["id"]
print("targets: marker on the tolerance line, curve above it before")
PY
"$P" targets --safe "$T/safe.csv" --report "$T/report.json" --linear -o "$T/targets-lin.png" 2> "$T/targets-lin.err"
grep -q "target 1: reached, first within 0.001 m at t = .* s, dwell 1 \.\. 2\.01" "$T/targets-lin.err" ||
  fail "targets without --reference: the standing time as the dwell: $(cat "$T/targets-lin.err")"
cmp -s "$T/targets.png" "$T/targets-lin.png" && fail "targets --linear changed nothing"

# --- section: at target 1's dwell, normal to the tool axis, the blade beside the shaft.
"$P" section --mesh "$BLADE" --transform $TR --envelope "$T/blade-env.json" --safe "$T/safe.csv" \
  --target 1 --report "$T/report.json" --reference "$T/ref.csv" -o "$T/section.png" 2> "$T/section.err"
check_png "$T/section.png" 965 1090
"$P" section --mesh "$BLADE" --transform $TR --envelope "$T/blade-env.json" --safe "$T/safe.csv" \
  --target 1 --report "$T/report.json" --reference "$T/ref.csv" -q -o "$T/section2.png"
cmp "$T/section.png" "$T/section2.png" || fail "section picture not deterministic"
# The envelope holds the mesh, so it is never farther from the shaft than the mesh (to the pixel).
awk '/shaft to mesh/ { m = $(NF-6); e = $(NF-1); ok = m > 0.005 && m < 0.05 && e <= m + 1e-4 }
     END { exit !ok }' "$T/section.err" || fail "section distances: $(cat "$T/section.err")"
n_mesh=$(pixels "$T/section.png" 120,60,20 | wc -l)
n_shaft=$(pixels "$T/section.png" 235,120,20 | wc -l)
[ "$n_mesh" -gt 200 ] || fail "section: $n_mesh mesh-coloured pixels"
# The shaft's section: a disc of radius 4 mm at 800 px / 60 mm, about pi (53 px)^2 less its rim.
[ "$n_shaft" -gt 6000 ] && [ "$n_shaft" -lt 10000 ] || fail "section: $n_shaft shaft pixels"
"$P" section --mesh "$BLADE" --transform $TR --safe "$T/safe.csv" --t 1.75 --normal 0,0,1 -q -o "$T/section-t.png"
check_png "$T/section-t.png" 965 1090

# --- arm: the default view unchanged by the new flags; a chosen view and the mesh change it.
"$P" arm --envelope "$T/blade-env.json" --safe "$T/safe.csv" --frames 2 -q -o "$T/arm.png"
"$P" arm --envelope "$T/blade-env.json" --safe "$T/safe.csv" --frames 2 --view -60,30 -q -o "$T/arm-v.png"
cmp "$T/arm.png" "$T/arm-v.png" || fail "arm --view -60,30 differs from the default view"
"$P" arm --envelope "$T/blade-env.json" --safe "$T/safe.csv" --frames 2 --eye 1,1,1 --look-at 0.45,0,0.36 -q -o "$T/arm-e.png"
cmp -s "$T/arm.png" "$T/arm-e.png" && fail "arm --eye/--look-at changed nothing"
"$P" arm --envelope "$T/blade-env.json" --safe "$T/safe.csv" --frames 2 --mesh "$BLADE" --transform $TR -q -o "$T/arm-m.png"
"$P" arm --envelope "$T/blade-env.json" --safe "$T/safe.csv" --frames 2 --mesh "$BLADE" --transform $TR -q -o "$T/arm-m2.png"
cmp "$T/arm-m.png" "$T/arm-m2.png" || fail "arm --mesh not deterministic"
# Mesh pixels (no envelope over them): grey shaded (r = g, b a little lower), none without --mesh.
"$P" arm --safe "$T/safe.csv" --frames 1 -q -o "$T/arm-n.png"
"$P" arm --safe "$T/safe.csv" --frames 1 --mesh "$BLADE" --transform $TR -q -o "$T/arm-nm.png"
grey() { pixels "$1" | awk '$1 == $2 && $1 - $3 >= 2 && $1 - $3 <= 10 && $1 > 90' | wc -l; }
g0=$(grey "$T/arm-n.png"); g1=$(grey "$T/arm-nm.png")
[ "$g1" -gt $((g0 + 2000)) ] || fail "arm --mesh: $g1 mesh-grey pixels against $g0 without"

# --- trajectories: a tip that stops for 0.55 s is marked, one that goes round is not.
awk 'BEGIN { print "t,x,y,z"; for (i = 0; i <= 40; i++) { t = i * 0.05; printf "%g,%g,0.1,0.32\n", t, 0.4 + 0.1*t } }' > "$T/line.csv"
awk 'BEGIN { print "t,x,y,z,vx,vy,vz,xr,yr,zr,h_min"; for (i = 0; i <= 40; i++) { t = i * 0.05; x = 0.4 + 0.1*t
  if (t > 0.8 && t < 1.4) x = 0.48; else if (t >= 1.4) x = 0.48 + 0.1*(t - 1.4)
  printf "%g,%g,0.12,0.32,0,0,0,%g,0.1,0.32,0.5\n", t, x, 0.4 + 0.1*t } }' > "$T/stop.csv"
awk 'BEGIN { print "t,x,y,z,vx,vy,vz,xr,yr,zr,h_min"; for (i = 0; i <= 40; i++) { t = i * 0.05; a = 3.14159265*t
  printf "%g,%g,%g,0.32,0,0,0,%g,0.1,0.32,0.5\n", t, 0.4 + 0.1*t + 0.02*sin(a), 0.08 - 0.02*cos(a), 0.4 + 0.1*t } }' > "$T/round.csv"
"$P" trajectories --ref "$T/line.csv" --safe "fg-hocbf=$T/stop.csv" --safe "hocbf=$T/round.csv" -o "$T/traj.png" 2> "$T/traj.err"
check_png "$T/traj.png" 1600 1250
grep -q "fg-hocbf: detour length .* 1 stops" "$T/traj.err" || fail "trajectories: $(cat "$T/traj.err")"
grep -q "hocbf: detour length .* 0 stops" "$T/traj.err" || fail "trajectories: $(cat "$T/traj.err")"
"$P" trajectories --ref "$T/line.csv" --safe "fg-hocbf=$T/stop.csv" --safe "hocbf=$T/round.csv" --stop-time 0 -q -o "$T/traj0.png"
s1=$(pixels "$T/traj.png" 214,39,40 | wc -l); s0=$(pixels "$T/traj0.png" 214,39,40 | wc -l)
[ "$s1" -gt $((s0 + 150)) ] || fail "trajectories: stop marks add $((s1 - s0)) fg-hocbf pixels"
"$P" trajectories --ref "$T/line.csv" --safe "hocbf=$T/round.csv" -q -o "$T/traj-r.png"
"$P" trajectories --ref "$T/line.csv" --safe "hocbf=$T/round.csv" --stop-time 0 -q -o "$T/traj-r0.png"
cmp "$T/traj-r.png" "$T/traj-r0.png" || fail "trajectories without a stop: the picture changed"

# --- bad input: exit 2, one "fg-plot: error: " line naming the problem, no output file.
expect_bad() {  # name, expected substring, args...
  local name=$1 want=$2; shift 2
  rm -f "$T/bad.png"
  set +e; "$P" "$@" -o "$T/bad.png" > "$T/bad.out" 2> "$T/bad.err"; local rc=$?; set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat "$T/bad.err"))"
  [ "$(wc -l < "$T/bad.err")" -eq 1 ] || fail "$name: stderr not one line: $(cat "$T/bad.err")"
  grep -q '^fg-plot: error: ' "$T/bad.err" || fail "$name: no 'error: ' prefix: $(cat "$T/bad.err")"
  grep -qF -- "$want" "$T/bad.err" || fail "$name: stderr lacks '$want': $(cat "$T/bad.err")"
  [ ! -e "$T/bad.png" ] || fail "$name: output file written"
  ls -a "$T" | grep -q 'bad.png.' && fail "$name: temporary file left behind"
  return 0
}
S=(section --mesh "$BLADE" --transform $TR --safe "$T/safe.csv")
expect_bad "section without --t or --target" "give either --t or --target" "${S[@]}"
expect_bad "section --target without --report" "--target: needs --report" "${S[@]}" --target 1
expect_bad "section, unknown target" "no target 9 (its targets: 1, 2)" "${S[@]}" --target 9 --report "$T/report.json"
expect_bad "section, plane misses the mesh" "misses the mesh" section --mesh "$BLADE" --safe "$T/safe.csv" --t 1.75
expect_bad "section, zero normal" "--normal: must not be zero" "${S[@]}" --t 1 --normal 0,0,0
expect_bad "section, t outside the run" "outside the rows' span" "${S[@]}" --t 99
expect_bad "section, mesh out of view" "none of it within --half-width" "${S[@]}" --t 1.75 --half-width 0.005
cut -d, -f1-3 "$T/safe.csv" > "$T/noz.csv"
expect_bad "section, missing column" "missing column 'z'" section --mesh "$BLADE" --safe "$T/noz.csv" --t 1
echo '{"format": "fghocbf.filter-report"}' > "$T/notask.json"
expect_bad "targets, no task.targets" "no task.targets" targets --safe "$T/safe.csv" --report "$T/notask.json"
echo '{"task": ' > "$T/broken.json"
expect_bad "targets, broken JSON" "not a JSON report" targets --safe "$T/safe.csv" --report "$T/broken.json"
expect_bad "targets, another run" "never stands at target 1" targets --safe "$T/stop.csv" --report "$T/report.json"
cut -d, -f1-7 "$T/safe.csv" > "$T/noref.csv"
expect_bad "targets, no xr,yr,zr" "no xr,yr,zr columns" targets --safe "$T/noref.csv" --report "$T/report.json"
expect_bad "targets, reference without targets" "no target column" targets --safe "$T/safe.csv" --report "$T/report.json" --reference "$T/line.csv"
expect_bad "arm --eye without --look-at" "--eye and --look-at come together" arm --safe "$T/safe.csv" --eye 1,1,1
expect_bad "arm --eye = --look-at" "the same point as --look-at" arm --safe "$T/safe.csv" --eye 1,1,1 --look-at 1,1,1
expect_bad "arm --view and --azimuth" "either --view or --azimuth" arm --safe "$T/safe.csv" --view 10,20 --azimuth 5
expect_bad "arm --view out of range" "--view: expected azimuth,elevation" arm --safe "$T/safe.csv" --view 10,100
echo "fg-plot-inspect: all checks passed"
