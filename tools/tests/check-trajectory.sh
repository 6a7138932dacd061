#!/usr/bin/env bash
# scripts/check_trajectory.py, the independent check of Franka safe trajectories: its geometry
# against brute force (--self-test), its figures against fg-filter's where both measure the same
# thing (h_min, the tip's sigma, the limit ratios of the report, the whole-body verdict), its
# failure on corrupted CSVs (a q row pushed into the plate, a jerk spike), and bad input.
set -u
BIN=${FG_BIN:?}
SRC=${FG_SOURCE_DIR:?}
T=${FG_TMP:-/tmp}/check-trajectory.$$
mkdir -p "$T"
trap 'rm -rf "$T"' EXIT
PY=/usr/bin/python3  # numpy (python3-numpy, scripts/deps.sh)
CK="$SRC/scripts/check_trajectory.py"
fail=0
check() { if [ "$1" != "$2" ]; then echo "FAIL: $3 (got $1, want $2)"; fail=1; else echo "ok: $3"; fi; }
if ! "$PY" -c "import numpy" 2> /dev/null; then echo "FAIL: $PY has no numpy (scripts/deps.sh installs python3-numpy)"; exit 1; fi
if ! "$BIN/fg-filter" --help 2>&1 | grep -q franka; then echo "skip: no franka"; exit 0; fi

"$PY" "$CK" --self-test > "$T/self.txt"
check $? 0 "self-test: FK at q_ready, super-ellipsoid and triangle distances against brute force"
sed 's/^/  /' "$T/self.txt"

ref() {  # name x0 y0 z0 x1 y1 z1 seconds: a min-jerk line at 100 Hz
  "$PY" - "$@" > "$T/$1.csv" <<'PY'
import sys
_, name, x0, y0, z0, x1, y1, z1, T = sys.argv; p0 = [float(x0), float(y0), float(z0)]; p1 = [float(x1), float(y1), float(z1)]; T = float(T)
print("t,x,y,z")
for k in range(int(round(T * 100)) + 1):
    u = k / 100 / T; s = u**3 * (10 - 15 * u + 6 * u * u)
    print(",".join(repr(v) for v in [k / 100] + [a + s * (b - a) for a, b in zip(p0, p1)]))
PY
}

# Agreement with fg-filter where both measure the same thing.
agree() {  # fg-filter report, checker report
  "$PY" - "$1" "$2" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); c = json.load(open(sys.argv[2]))["checks"]
bad = []
for k, v in r["limits"].items():
    if k == "rule": continue
    mine = c["limits"]["ratios"][k]
    # fg-filter's dtau also covers row 0 (t = 0 here) against g(q0), which the checker does not model
    if k == "dtau" and v["t"] == 0.0 and mine["ratio"] <= v["ratio"]: continue
    if abs(mine["ratio"] - v["ratio"]) > 1e-9 * max(1, v["ratio"]) or mine["joint"] != v["joint"] or abs(mine["t"] - v["t"]) > 1e-9:
        bad.append("%s: fg-filter %r, checker %r" % (k, v, mine))
# the tip's sigma at the samples: fg-filter's minimum also covers points between samples
if not c["tip"]["min_sigma"] >= r["bodies"]["tip"]["min_sigma"] - 1e-9 * abs(r["bodies"]["tip"]["min_sigma"]):
    bad.append("tip: checker %r below fg-filter %r" % (c["tip"]["min_sigma"], r["bodies"]["tip"]["min_sigma"]))
# fg-filter's grown sets hold every point within the radius: no body inside them, no real part inside
if r["collision_free"] and not (c["shaft"]["axis_distance_m"] >= c["shaft"]["radius_m"] and c["tip"]["pass"]):
    bad.append("fg-filter collision free, the checker finds the shaft or tip inside")
if not (c["fk"]["pass"] and c["h_min"]["pass"]):
    bad.append("fk %r, h_min %r" % (c["fk"], c["h_min"]))
print("; ".join(bad) if bad else "agree")
PY
}

# 1. testdata/filter's plate, the reference under it (the shaft would cut it): fg-hocbf goes round.
ENV="$SRC/testdata/filter/plate.json"
ref under 0.40 0.0 0.27 0.60 0.0 0.27 2.0
"$BIN/fg-filter" --envelope "$ENV" --allow-unfinished "$T/under.csv" -o "$T/u.csv" --report "$T/u.json" 2> "$T/err"
check $? 0 "fg-filter under the plate: exit 0"
"$PY" "$CK" "$T/u.csv" --envelope "$ENV" --link-spacing 0.005 -o "$T/uc.json" 2> "$T/cerr"
check $? 0 "checker: passes ($(cat "$T/cerr"))"
check "$(agree "$T/u.json" "$T/uc.json")" agree "checker = fg-filter: h_min, tip sigma, limit ratios (value, joint, t), verdict"
"$PY" "$CK" "$T/u.csv" --envelope "$ENV" --link-spacing 0.005 -o "$T/uc2.json" 2> /dev/null
cmp -s "$T/uc.json" "$T/uc2.json"; check $? 0 "same inputs: byte-identical report"
# --no-whole-body: the shaft cuts the plate; fg-filter's tip-only verdict is collision free.
"$BIN/fg-filter" --envelope "$ENV" --no-whole-body "$T/under.csv" -o "$T/un.csv" 2> /dev/null
"$PY" "$CK" "$T/un.csv" --envelope "$ENV" --link-spacing 0.005 -o "$T/unc.json" 2> "$T/cerr"
check $? 1 "tip rows only: the checker fails ($(cat "$T/cerr"))"
check "$("$PY" -c "
import json; c = json.load(open('$T/unc.json'))['checks']; print(c['shaft']['pass'], c['shaft']['axis_min_sigma'] < 0, c['tip']['pass'])")" \
  "False True True" "tip rows only: the shaft enters the plate, the tip does not"

# 2. A plate made by fg-scene with its envelope and mesh: the mesh distances too. The envelope
# with n <= 4: its rounder super-ellipsoids reach out to the links' path on the run down, which
# the link checks below need (near-box ones of higher n leave every link outside their bounding
# spheres, and the links' closest approach is then none).
"$BIN/fg-scene" --naca 0006 --chord 0.08 --span 0.1 --rpy 90,0,0 --position 0.5,0.05,0.3 -o "$T/plate.stl" -q
"$BIN/fg-sample" "$T/plate.stl" -q | "$BIN/fg-cluster" -k 4 --alpha search --max-exponent 4 -q |
  "$BIN/fg-fit" --max-exponent 4 -q > "$T/env.json"
ref down 0.51 0.01 0.40 0.51 0.01 0.22 2.0
"$BIN/fg-filter" --envelope "$T/env.json" --allow-unfinished "$T/down.csv" -o "$T/d.csv" --report "$T/d.json" 2> "$T/err"
check $? 0 "fg-filter down through the fg-scene plate: exit 0 (safe; the task may stay unfinished)"
"$PY" "$CK" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/plate.stl" --link-spacing 0.005 -o "$T/dc.json" 2> "$T/cerr"
check $? 0 "checker with the mesh: passes ($(cat "$T/cerr"))"
check "$(agree "$T/d.json" "$T/dc.json")" agree "checker = fg-filter on the fg-scene plate"
check "$("$PY" -c "
import json; c = json.load(open('$T/dc.json'))['checks']
# the envelope holds the mesh: the real distances are at least the envelope's
print(c['mesh']['shaft_axis_distance_m'] >= c['shaft']['axis_distance_m'] - 1e-9, c['mesh']['tip_distance_m'] >= c['tip']['distance_m'] - 1e-9)")" \
  "True True" "mesh distances >= envelope distances (the envelope holds the mesh)"
# The same mesh moved by --transform and back by --scale 1: the same distances.
"$PY" "$CK" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/plate.stl" --transform 1 0 0 0 0 1 0 0 0 0 1 0 --link-spacing 0.005 -o "$T/dt.json" 2> /dev/null
check "$("$PY" -c "
import json; a = json.load(open('$T/dc.json'))['checks']['mesh']; b = json.load(open('$T/dt.json'))['checks']['mesh']
print(a['tip_distance_m'] == b['tip_distance_m'] and a['shaft_axis_distance_m'] == b['shaft_axis_distance_m'])")" True "identity --transform: the same mesh distances"
"$BIN/fg-scene" --naca 0006 --chord 0.08 --span 0.1 --rpy 90,0,0 --position 0.5,0.05,0.3 --format stl -o "$T/plate_ascii.stl" -q
"$PY" "$CK" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/plate_ascii.stl" --link-spacing 0.005 -o "$T/da.json" 2> /dev/null
check "$("$PY" -c "
import json; a = json.load(open('$T/dc.json'))['checks']['mesh']; b = json.load(open('$T/da.json'))['checks']['mesh']
print(open('$T/plate_ascii.stl', 'rb').read(5) == b'solid', abs(a['tip_distance_m'] - b['tip_distance_m']) < 1e-6, abs(a['shaft_axis_distance_m'] - b['shaft_axis_distance_m']) < 1e-6)")" "True True True" "ASCII STL: the same mesh distances to 1e-6 m"

# The links' closest approach on the run down through the plate; --stride 7 refines the rows
# about its worst to the same figure.
"$PY" "$CK" "$T/d.csv" --envelope "$T/env.json" -o "$T/dp.json" 2> /dev/null
"$PY" "$CK" "$T/d.csv" --envelope "$T/env.json" --stride 7 -o "$T/dps.json" 2> /dev/null
check "$("$PY" -c "
import json; a = json.load(open('$T/dp.json'))['checks']['links']; b = json.load(open('$T/dps.json'))['checks']['links']
print(a['min_sigma'] is not None and a['min_sigma'] == b['min_sigma'] and a['row'] == b['row'] and b['rows_checked'] < a['rows_checked'])")" True \
  "the links on the run down; --stride 7: the worst link point refined to the same row and value"

# 3. Corrupted CSVs: a q row pushed into the plate (the tip moved into it by a few Newton steps
# of the checker's own FK), a jerk spike on one dq entry.
"$PY" - "$T/u.csv" "$T/bad_q.csv" "$T/bad_jerk.csv" "$CK" <<'PY'
import importlib.util, sys
spec = importlib.util.spec_from_file_location("ck", sys.argv[4]); ck = importlib.util.module_from_spec(spec); spec.loader.exec_module(ck)
import numpy as np
lines = open(sys.argv[1]).read().splitlines()
h = [i for i, l in enumerate(lines) if not l.startswith("#")][0]
head = lines[h].split(","); qi = [head.index("q%d" % j) for j in range(1, 8)]
k = h + 1 + 1000  # t = 1.0 s, under the plate
f = lines[k].split(",")
q = np.array([float(f[i]) for i in qi])
dh = ck.read_panda(ck.DEFAULT_PANDA)["dh"]
def tip(q):
    F = ck.dh_frames(q[None], dh)[6][0]; return F[:3, 3] + 0.207 * F[:3, 2]
goal = np.array([0.5, 0.0, 0.3])  # the plate's centre
for _ in range(8):
    J = np.stack([(tip(q + 1e-6 * e) - tip(q)) / 1e-6 for e in np.eye(7)], 1)
    q = q + np.linalg.lstsq(J, goal - tip(q), rcond=None)[0]
for j, i in enumerate(qi): f[i] = repr(float(q[j]))
out = list(lines); out[k] = ",".join(f); open(sys.argv[2], "w").write("\n".join(out) + "\n")
f = lines[k].split(","); d = head.index("dq4"); f[d] = repr(float(f[d]) + 0.01)  # ddq 10 rad/s^2 for one period
out = list(lines); out[k] = ",".join(f); open(sys.argv[3], "w").write("\n".join(out) + "\n")
PY
"$PY" "$CK" "$T/bad_q.csv" --envelope "$ENV" --link-spacing 0.005 -o "$T/bq.json" 2> "$T/cerr"
check $? 1 "q row pushed into the plate: exit 1 ($(cat "$T/cerr"))"
check "$("$PY" -c "
import json; c = json.load(open('$T/bq.json'))['checks']
print(c['fk']['pass'], c['fk']['row'], c['tip']['pass'], c['tip']['row'], c['shaft']['pass'], c['tip']['inside_rows'])")" \
  "False 1000 False 1000 False 1" "q row pushed into the plate: fk, tip and shaft fail at that row only"
"$PY" "$CK" "$T/bad_jerk.csv" --envelope "$ENV" --link-spacing 0.005 -o "$T/bj.json" 2> "$T/cerr"
check $? 1 "jerk spike: exit 1 ($(cat "$T/cerr"))"
check "$("$PY" -c "
import json; c = json.load(open('$T/bj.json'))['checks']; L = c['limits']['ratios']
print([k for k, v in c.items() if not v['pass']], L['jerk']['joint'], L['jerk']['row'] in (999, 1000), L['jerk']['ratio'] > 1)")" \
  "['limits'] 4 True True" "jerk spike: only the limits fail, jerk on joint 4 at the spike"

# 4. Bad input: one error line, exit 2, no report written.
expect_err() {  # name, expected substring, args...
  local name=$1 want=$2; shift 2
  rm -f "$T/out.json"
  "$PY" "$CK" "$@" -o "$T/out.json" 2> "$T/err"; local rc=$?
  check "$rc" 2 "$name: exit 2"
  grep -q -- "error: .*$want" "$T/err" || { echo "FAIL: $name: stderr lacks '$want': $(cat "$T/err")"; fail=1; }
  [ "$(wc -l < "$T/err")" -eq 1 ] || { echo "FAIL: $name: not one stderr line: $(cat "$T/err")"; fail=1; }
  [ ! -e "$T/out.json" ] || { echo "FAIL: $name: report written"; fail=1; }
}
cut -d, -f1-11 "$T/u.csv" > "$T/noq.csv"
expect_err "no q columns" "missing column q1" "$T/noq.csv" --envelope "$ENV"
sed -E '5s/^([^,]*),[^,]*/\1,nan/' "$T/u.csv" > "$T/nan.csv"
expect_err "a NaN field" "line 5" "$T/nan.csv" --envelope "$ENV"
head -3 "$T/u.csv" > "$T/short.csv"; sed -n 3p "$T/u.csv" >> "$T/short.csv"
expect_err "t not increasing" "not strictly increasing" "$T/short.csv" --envelope "$ENV"
expect_err "missing file" "cannot read" "$T/none.csv" --envelope "$ENV"
echo '{"format": "fghocbf.envelope", "version": 1, "superellipsoids": [{"center": [0,0,0], "rotation": [[1,0,0],[0,2,0],[0,0,1]], "semi_axes": [1,1,1], "exponent": 2}]}' > "$T/rot.json"
expect_err "envelope: not a rotation" "rotation" "$T/u.csv" --envelope "$T/rot.json"
echo '{"format": "fghocbf.envelope", "version": 2, "superellipsoids": []}' > "$T/v2.json"
expect_err "envelope: version 2" "version" "$T/u.csv" --envelope "$T/v2.json"
echo '{"format": ' > "$T/broken.json"
expect_err "envelope: broken JSON" "invalid JSON" "$T/u.csv" --envelope "$T/broken.json"
expect_err "transform: not rigid" "not rigid" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/plate.stl" --transform 2 0 0 0 0 1 0 0 0 0 1 0
expect_err "transform: 5 numbers" "12 or 16" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/plate.stl" --transform 1 0 0 0 0
printf 'not a mesh' > "$T/junk.stl"
expect_err "mesh: not STL" "STL" "$T/d.csv" --envelope "$T/env.json" --mesh "$T/junk.stl"
expect_err "tool length 0" "tool-length" "$T/u.csv" --envelope "$ENV" --tool-length 0
expect_err "unknown option" "unrecognized" "$T/u.csv" --envelope "$ENV" --frobnicate
exit $fail
