#!/usr/bin/env bash
# fg-filter as a binary: exit codes, stderr messages for each kind of bad input, no partial
# outputs, byte-identical reruns, and an independent recomputation of sigma from the written
# x,y,z (python, from the envelope file) that must be >= 0 for the CBF methods and match h_min.
set -u
BIN=${FG_BIN:?}/fg-filter
SRC=${FG_SOURCE_DIR:?}
T=${FG_TMP:-/tmp}/fg-filter.$$
mkdir -p "$T"
trap 'rm -rf "$T"' EXIT
ENV=$SRC/testdata/filter/plate.json
REF=$SRC/testdata/filter/ref_through.csv
fail=0
check() { if [ "$1" != "$2" ]; then echo "FAIL: $3 (got $1, want $2)"; fail=1; else echo "ok: $3"; fi; }
expect_err() {  # name, expected substring, args...
  local name=$1 want=$2; shift 2
  rm -f "$T/out.csv"
  $BIN --robot point "$@" -o "$T/out.csv" 2> "$T/err"; local rc=$?
  check "$rc" 2 "$name: exit 2"
  grep -q -- "$want" "$T/err" || { echo "FAIL: $name: stderr lacks '$want': $(cat "$T/err")"; fail=1; }
  [ "$(wc -l < "$T/err")" -eq 1 ] || { echo "FAIL: $name: more than one stderr line"; fail=1; }
  [ ! -e "$T/out.csv" ] || { echo "FAIL: $name: output written"; fail=1; }
}

sigma_check() {  # csv: independent sigma from x,y,z vs h_min; prints the minimum
  python3 - "$ENV" "$1" <<'PY'
import csv, json, sys
env = json.load(open(sys.argv[1]))["superellipsoids"]
def sigma(se, p):
    R = se["rotation"]; c = se["center"]; s = se["semi_axes"]; n = se["exponent"]
    d = [p[i] - c[i] for i in range(3)]
    q = [sum(R[r][k] * d[r] for r in range(3)) for k in range(3)]  # R^T d (columns are axes)
    return sum(abs(q[k] / s[k]) ** (2 * n) for k in range(3)) - 1
rows = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
worst = min(min(sigma(se, [float(r["x"]), float(r["y"]), float(r["z"])]) for se in env) for r in rows)
bad = sum(1 for r in rows if abs(min(sigma(se, [float(r["x"]), float(r["y"]), float(r["z"])]) for se in env)
                                 - float(r["h_min"])) > 1e-9 * (1 + abs(float(r["h_min"]))))
print(f"{worst} {bad}")
PY
}

for m in fg-hocbf hocbf; do
  # Determinism: the report has no wall-clock figure (those go to --timing); two runs compare equal.
  $BIN --robot point --envelope "$ENV" --method $m --allow-unfinished "$REF" -o "$T/$m.a.csv" --report "$T/$m.a.json" \
    --timing "$T/$m.ta.json" 2> /dev/null
  $BIN --robot point --envelope "$ENV" --method $m --allow-unfinished "$REF" -o "$T/$m.b.csv" --report "$T/$m.b.json" \
    --timing "$T/$m.tb.json" 2> /dev/null
  cmp -s "$T/$m.a.json" "$T/$m.b.json"; check $? 0 "$m: report byte-identical across runs"
  cmp -s "$T/$m.a.csv" "$T/$m.b.csv"; check $? 0 "$m: CSV byte-identical across runs"
  python3 -c "
import json, sys
t = json.load(open('$T/$m.ta.json')); r = json.load(open('$T/$m.a.json'))
keys = ('qp_median_us', 'qp_max_us', 'step_median_us')
assert all(k in t and t[k] > 0 for k in keys), t
s = open('$T/$m.a.json').read(); assert '_us' not in s and 'solve_s' not in s and 'median' not in s
"
  check $? 0 "$m: timing file has qp_median_us/qp_max_us/step_median_us, report has none"
  $BIN --robot point --envelope "$ENV" --method $m --allow-unfinished "$REF" -o "$T/$m.csv" --report "$T/$m.json" 2> "$T/err"
  check $? 0 "$m: exit 0 (--allow-unfinished: hocbf stalls in front of the plate)"
  check "$(grep -v '^#' "$T/$m.csv" | head -1)" "t,x,y,z,vx,vy,vz,xr,yr,zr,h_min" "$m: header"
  check "$(grep -v '^#' "$T/$m.csv" | wc -l)" 1002 "$m: header + 1001 rows at 1 kHz"
  read -r worst bad <<< "$(sigma_check "$T/$m.csv")"
  check "$bad" 0 "$m: h_min equals independent sigma"
  check "$(python3 -c "print(float('$worst') >= 0)")" True "$m: independent sigma >= 0 ($worst)"
  $BIN --robot point --envelope "$ENV" --method $m --allow-unfinished - < "$REF" > "$T/$m.2.csv" 2> /dev/null
  cmp -s "$T/$m.csv" "$T/$m.2.csv"; check $? 0 "$m: stdin/stdout rerun byte-identical"
done
# The default guidance (plan) goes round the plate and reaches the goal; its report lists the
# planned detour (open, on the nearer side) and the smoothness figures.
python3 -c "
import json; r = json.load(open('$T/fg-hocbf.json'))
assert r['guidance'] == 'plan' and r['planned_detours'][0]['open'] and r['plan_residual_conflicts'] == 0, r
d = r['planned_detours'][0]; assert d['shift'] <= d['opposite_shift'], d
assert r['qp']['infeasible_steps'] == 0 and r['collision_free'] and r['within_limits'] and r['task_done'], r
s = r['smoothness']; assert s['lateral_reversals'] == 0 and 0 < s['peak_lateral_deviation'] <= r['detour_length'] + 1e-12, s
assert r['options']['goal_tolerance'] == 0.001 and r['options']['clearance'] == 0 and r['options']['guidance_mode'] == 'plan'
"
check $? 0 "fg-hocbf (plan): report has an open planned detour, the verdict and the task done"
# The paper's guidance (eqs. 15-19): a guided event; ref_through ends under the plate, and the
# guided tip is not at the last point at t = 1 s: task_done false, exit 1 (the default), or a
# warning and exit 0 with --allow-unfinished.
$BIN --robot point --envelope "$ENV" --method fg-hocbf --guidance paper --allow-unfinished "$REF" -o "$T/pp.csv" \
  --report "$T/pp.json" 2> /dev/null
python3 -c "
import json; r = json.load(open('$T/pp.json'))
assert r['guidance'] == 'paper' and r['guidance_events'][0]['guided'] and r['qp']['infeasible_steps'] == 0, r
assert r['collision_free'] and r['within_limits'] and not r['task_done'] and r['feasible'], r
assert r['task']['final_distance'] > r['task']['goal_tolerance'] == 0.001, r['task']
t = r['task']['targets']; assert len(t) == 1 and not t[0]['reached'] and t[0]['reason'], t
"
check $? 0 "fg-hocbf --guidance paper: a guided event; collision_free, within_limits, not task_done"
$BIN --robot point --envelope "$ENV" --method fg-hocbf --guidance paper "$REF" -o "$T/rt.csv" 2> "$T/err"
check $? 1 "fg-hocbf --guidance paper: the task is not done -> exit 1"
grep -q "error: task not done" "$T/err" && ! grep -q unsafe "$T/err"; check $? 0 "task not done: the only failure named is the task"
$BIN --robot point --envelope "$ENV" --method fg-hocbf --guidance paper --goal-tolerance 0.05 "$REF" -o "$T/rt.csv" 2> "$T/err"
check $? 0 "fg-hocbf --guidance paper --goal-tolerance 0.05: the guided tip ends within 5 cm -> exit 0"
$BIN --robot point --envelope "$ENV" --method hocbf "$REF" -o "$T/rt.csv" 2> "$T/err"
check $? 1 "hocbf (stalls in front of the plate): exit 1 by default"
$BIN --robot point --envelope "$ENV" --method hocbf --require-task "$REF" -o "$T/rt.csv" 2> "$T/err"
check $? 2 "--require-task is not an option (an unfinished task fails by default): exit 2"
$BIN --robot point --envelope "$ENV" --guidance sideways "$REF" -o "$T/rt.csv" 2> "$T/err"
check $? 2 "--guidance sideways: exit 2"

$BIN --robot point --envelope "$ENV" --method apf --allow-unfinished "$REF" -o "$T/apf.csv" 2> "$T/err"
check $? 0 "apf (defaults): stays out of the plate (stalls in front of it) -> exit 0 (--allow-unfinished)"
read -r worst bad <<< "$(sigma_check "$T/apf.csv")"
check "$(python3 -c "print(float('$worst') >= 0)")" True "apf (defaults): independent sigma >= 0 ($worst)"
# A repulsion too weak to stop the tip: APF has no guarantee -> exit 1, or 0 with --allow-unsafe.
$BIN --robot point --envelope "$ENV" --method apf --apf-gain 1e-9 "$REF" -o "$T/apf.csv" 2> "$T/err"
check $? 1 "apf (weak gain): enters the plate -> exit 1"
grep -q "unsafe trajectory: enters superellipsoids\[0\]" "$T/err" || { echo "FAIL: apf message"; fail=1; }
$BIN --robot point --envelope "$ENV" --method apf --apf-gain 1e-9 --allow-unsafe "$REF" -o "$T/apf.csv" 2> "$T/err"
check $? 0 "apf --allow-unsafe: exit 0"
grep -q "warning" "$T/err" || grep -q "allow-unsafe" "$T/err" || { echo "FAIL: no warning"; fail=1; }

# On the boundary: head-on into the plate with margin floor 0 and stiff gains the tip settles at
# h = 0, and rounding puts some samples at sigma ~ -1e-13: within sigma_tolerance, so safe (exit 0),
# while the independent sigma agrees that it is rounding, not intrusion (> -1e-11).
$BIN --robot point --envelope "$ENV" --method hocbf --allow-unfinished --margin-floor 0 --alpha1 100 --alpha2 100 --speed-limit 0 \
  "$REF" -o "$T/edge.csv" --report "$T/edge.json" 2> "$T/err"
check $? 0 "hocbf on the boundary (rounding below 0): exit 0"
read -r worst bad <<< "$(sigma_check "$T/edge.csv")"
check "$(python3 -c "print(-1e-11 < float('$worst') < 0)")" True "on the boundary: independent sigma in (-1e-11, 0) ($worst)"
python3 -c "import json; r = json.load(open('$T/edge.json')); assert r['safe'] and r['entering']['samples'] == 0, r['entering']"
check $? 0 "on the boundary: report safe, 0 entering samples"

# Bad input, one line each, exit 2, nothing written.
{ echo "t,x,y,z"; echo "0,0.5,0,0.4"; echo "0.1,0.5,0,0.39"; echo "0.1,0.5,0,0.38"; } > "$T/nonincr.csv"
expect_err "non-increasing t" "not strictly increasing" --envelope "$ENV" "$T/nonincr.csv"
{ echo "t,x,y,z"; echo "0,0.5,0,0.4"; echo "0.1,nan,0,0.39"; } > "$T/nan.csv"
expect_err "NaN" "nan.csv: " --envelope "$ENV" "$T/nan.csv"
{ echo "t,x,y,z"; echo "0,0.5,0,0.4"; echo "0.01,0.6,0,0.4"; } > "$T/jump.csv"
expect_err "jump" "jump the robot cannot follow" --envelope "$ENV" "$T/jump.csv"
{ echo "t,x,y,z"; echo "0,0.5,0,0.3"; echo "0.1,0.5,0,0.35"; } > "$T/inside.csv"
expect_err "start inside" "row 1: start point" --envelope "$ENV" "$T/inside.csv"
sed 's/"semi_axes": \[0.04/"semi_axes": [-0.04/' "$ENV" > "$T/badenv.json"
expect_err "invalid envelope" "badenv.json" --envelope "$T/badenv.json" "$REF"
expect_err "unknown method" "unknown method" --envelope "$ENV" --method foo "$REF"
if "$BIN" --help 2>&1 | grep -q franka; then
  { echo "t,x,y,z"; echo "0,3,0,0.4"; echo "1,3,0.1,0.4"; } > "$T/far.csv"
  "$BIN" --envelope "$ENV" --robot franka "$T/far.csv" -o "$T/out.csv" 2> "$T/err"
  rc=$?
  if [ $rc -eq 2 ]; then echo "ok: unreachable start: exit 2 ($(cat "$T/err"))"; else echo "FAIL: unreachable start rc $rc"; fail=1; fi
fi
# A hand-written envelope: only format, version and the geometry of each super-ellipsoid.
printf '%s' '{"format": "fghocbf.envelope", "version": 1, "superellipsoids": [{"center": [0.5, 0.0, 0.3],
  "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": [0.04, 0.03, 0.005], "exponent": 2}]}' > "$T/hand.json"
for robot in point franka; do
  "$BIN" -q --robot $robot --envelope "$T/hand.json" "$REF" -o "$T/hand-$robot.csv" 2> "$T/err"; rc=$?
  if [ $rc -le 1 ] && [ -s "$T/hand-$robot.csv" ] && ! grep -q "missing" "$T/err"; then echo "ok: hand-written envelope accepted ($robot, exit $rc)"
  else echo "FAIL: hand-written envelope ($robot): exit $rc, $(cat "$T/err")"; fail=1; fi
done
# A sigma barrier or the paper guidance on a near-box super-ellipsoid (n 8): one warning that
# names what and n; none on n 2, or with the default guidance and barrier.
sed 's/"exponent": 2/"exponent": 8/' "$T/hand.json" > "$T/box.json"
warned() { "$BIN" --robot point "$@" "$REF" -o "$T/w.csv" 2>&1 | grep -c -- "$W on super-ellipsoids of n up to 8: on near-box"; }
W="a sigma barrier (eq. 15)"
check "$(warned --envelope "$T/box.json" --barrier sigma)" 1 "--barrier sigma on n 8: the near-box warning"
W="--guidance paper"
check "$(warned --envelope "$T/box.json" --guidance paper)" 1 "--guidance paper on n 8: the near-box warning"
W=""
check "$(warned --envelope "$T/box.json")" 0 "default guidance and barrier on n 8: no warning"
check "$("$BIN" --robot point --envelope "$T/hand.json" --barrier sigma --guidance paper "$REF" -o "$T/w.csv" 2>&1 | grep -c "near-box")" 0 \
  "--barrier sigma --guidance paper on n 2: no warning"
exit $fail
