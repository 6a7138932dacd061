#!/usr/bin/env bash
# fg-filter on the Franka as a binary: whole-body verdict, joint limits, --joint-trajectory.
# Independent checks in Python from the written columns: forward kinematics by the Craig DH
# table (panda.md 1) against x,y,z and for the tool shaft against the plate; the limits of
# panda.md 3 by finite differences of q, dq, tau; the --joint-trajectory file against
# libfranka 0.8.0's rate-limiter limits (rate_limiting.h: kLimitEps = 1e-3 off each limit,
# velocity also less 3 lost packets x 1 ms x the acceleration limit), from rest.
set -u
BIN=${FG_BIN:?}/fg-filter
SRC=${FG_SOURCE_DIR:?}
T=${FG_TMP:-/tmp}/fg-filter-franka.$$
mkdir -p "$T"
trap 'rm -rf "$T"' EXIT
ENV=$SRC/testdata/filter/plate.json
fail=0
check() { if [ "$1" != "$2" ]; then echo "FAIL: $3 (got $1, want $2)"; fail=1; else echo "ok: $3"; fi; }
if ! "$BIN" --help 2>&1 | grep -q franka; then echo "skip: no franka"; exit 0; fi
ref() {  # name x0 y0 z0 x1 y1 z1 seconds: a min-jerk line at 100 Hz, then a 0.5 s dwell at its end
  python3 - "$@" > "$T/$1.csv" <<'PY'
import sys
_, name, x0, y0, z0, x1, y1, z1, T = sys.argv; p0 = [float(x0), float(y0), float(z0)]; p1 = [float(x1), float(y1), float(z1)]; T = float(T)
print("t,x,y,z")
for k in range(int(round((T + 0.5) * 100)) + 1):
    u = min(1.0, k / 100 / T); s = u**3 * (10 - 15 * u + 6 * u * u)
    print(",".join(repr(v) for v in [k / 100] + [a + s * (b - a) for a, b in zip(p0, p1)]))
PY
}
ref beside 0.42 -0.05 0.35 0.42 0.08 0.35 1.5
ref under 0.40 0.0 0.27 0.60 0.0 0.27 2.0

cat > "$T/check.py" <<'PY'
import csv, json, math, sys
env = json.load(open(sys.argv[1]))["superellipsoids"]; rows = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
L = 0.10
def sigma(se, p):
    R = se["rotation"]; c = se["center"]; s = se["semi_axes"]; n = se["exponent"]
    d = [p[i] - c[i] for i in range(3)]; q = [sum(R[r][k] * d[r] for r in range(3)) for k in range(3)]
    return sum(abs(q[k] / s[k]) ** (2 * n) for k in range(3)) - 1
def mul(A, B): return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
def dh(a, d, al, th):  # Craig: RotX(al) TransX(a) RotZ(th) TransZ(d)
    ca, sa, ct, st = math.cos(al), math.sin(al), math.cos(th), math.sin(th)
    return [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]]
A = [0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0]; D = [0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107]
AL = [0, -math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, math.pi / 2, 0]
qmin = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]; qmax = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
dqm = [2.175] * 4 + [2.61] * 3; ddqm = [15, 7.5, 10, 12.5, 15, 20, 20]; jm = [7500, 3750, 5000, 6250, 7500, 10000, 10000]
taum = [87] * 4 + [12] * 3
tip_err = 0; shaft = 1e9; worst = 0; what = ""
for r in rows:
    q = [float(r["q%d" % i]) for i in range(1, 8)]
    T = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    for i in range(8): T = mul(T, dh(A[i], D[i], AL[i], q[i] if i < 7 else 0))
    o = [T[i][3] for i in range(3)]; z = [T[i][2] for i in range(3)]
    tip = [o[i] + L * z[i] for i in range(3)]
    tip_err = max(tip_err, max(abs(tip[0] - float(r["x"])), abs(tip[1] - float(r["y"])), abs(tip[2] - float(r["z"]))))
    for k in range(101):
        p = [o[i] + L * k / 100 * z[i] for i in range(3)]
        shaft = min(shaft, min(sigma(se, p) for se in env))
dt = 1e-3; prev_ddq = [0] * 7; g0 = None
for k, r in enumerate(rows):
    for j in range(7):
        def bump(x, w):
            global worst, what
            if x > worst: worst, what = x, w
        qj = float(r["q%d" % (j + 1)]); bump(0 if qmin[j] <= qj <= qmax[j] else 2, "q")
        bump(abs(float(r["dq%d" % (j + 1)])) / dqm[j], "dq"); bump(abs(float(r["tau%d" % (j + 1)])) / taum[j], "tau")
        if 0 < k < len(rows) - 1: bump(abs(float(r["tau%d" % (j + 1)]) - float(rows[k - 1]["tau%d" % (j + 1)])) / dt / 1000, "dtau")
        if k + 1 < len(rows):
            ddq = (float(rows[k + 1]["dq%d" % (j + 1)]) - float(r["dq%d" % (j + 1)])) / dt
            bump(abs(ddq) / ddqm[j], "ddq"); bump(abs(ddq - prev_ddq[j]) / dt / jm[j], "jerk"); prev_ddq[j] = ddq
print(f"{tip_err:.3e} {shaft:.6g} {worst:.6g} {what}")
PY

cat > "$T/replay.py" <<'PY'
import csv, sys
rows = list(csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#")))
eps, dt = 1e-3, 1e-3
jerk = [7500, 3750, 5000, 6250, 7500, 10000, 10000]; acc = [15, 7.5, 10, 12.5, 15, 20, 20]; vel = [2.175] * 4 + [2.61] * 3
worst = 0.0
for j in range(7):
    jm, am = jerk[j] - eps, acc[j] - eps; vm = vel[j] - eps - 3 * dt * am
    v0 = a0 = 0.0
    for k in range(1, len(rows)):
        v = (float(rows[k]["q%d" % (j + 1)]) - float(rows[k - 1]["q%d" % (j + 1)])) / dt
        a = (v - v0) / dt; jk = (a - a0) / dt
        worst = max(worst, abs(v) / vm, abs(a) / am, abs(jk) / jm); v0, a0 = v, a
steps = {round(float(rows[k]["t"]) - float(rows[k - 1]["t"]), 9) for k in range(1, len(rows))}
rest = all(float(rows[0]["dq%d" % j]) == 0 for j in range(1, 8))
print(f"{worst:.6g} {len(rows)} {sorted(steps)} {rest}")
PY

# Beside the plate: everything holds, exit 0, byte-identical reruns, joint trajectory replayable.
$BIN --envelope "$ENV" "$T/beside.csv" -o "$T/b.csv" --report "$T/b.json" --joint-trajectory "$T/bj.csv" 2> "$T/err"
check $? 0 "beside the plate: exit 0 ($(tail -1 "$T/err"))"
$BIN --envelope "$ENV" "$T/beside.csv" -o "$T/b2.csv" --report "$T/b2.json" --joint-trajectory "$T/bj2.csv" 2> /dev/null
cmp -s "$T/b.csv" "$T/b2.csv" && cmp -s "$T/b.json" "$T/b2.json" && cmp -s "$T/bj.csv" "$T/bj2.csv"
check $? 0 "beside: CSV, report and joint trajectory byte-identical across runs"
check "$(grep -v '^#' "$T/b.csv" | head -1 | tr ',' '\n' | tail -2 | tr '\n' ' ')" "h_body_min body " "beside: h_body_min, body after the contract's columns"
read -r tip_err shaft worst what <<< "$(python3 "$T/check.py" "$ENV" "$T/b.csv")"
check "$(python3 -c "print($tip_err < 1e-9, $worst <= 1)")" "True True" "beside: own FK = x,y,z ($tip_err m); FD limits worst ratio $worst ($what)"
read -r rworst nrows steps rest <<< "$(python3 "$T/replay.py" "$T/bj.csv")"
check "$(python3 -c "print($rworst <= 1)")" True "joint trajectory: libfranka rate-limiter limits, worst ratio $rworst"
check "$nrows $steps $rest" "$(( $(grep -vc '^#' "$T/b.csv") - 1 )) [0.001] True" "joint trajectory: one row per 1 ms, as many as the CSV, starts at rest"
python3 -c "
import json; r = json.load(open('$T/b.json'))
assert r['collision_free'] and r['within_limits'] and r['task_done'] and r['libfranka_rate_limiter']['passes'], r
assert set(r['bodies']) == {'tip', 'tool'} | {'link%d%s' % (i, s) for i in range(1, 8) for s in 'ab'}, r['bodies']
o = r['options']; assert o['whole_body']['tool_length'] == 0.1 and o['whole_body']['tool_radius'] == 0.004 and o['clearance'] == 0.005 and o['whole_body']['clearance'] == 0.001
assert r['limits']['dtau']['ratio'] <= 1 and r['limits']['jerk']['ratio'] <= 1
"
check $? 0 "beside: report verdict true/true/true, every body part listed, options recorded"

# Under the plate: the tip alone would pass 2.5 cm below it, the shaft above the tip would cut
# it. The whole body keeps out: collision free, within limits. The paper's guidance (the tip
# only) does not see the shaft's conflict: the task is not done (exit 1, the default). The
# planned guidance plans for the shaft too and goes round: the task is done (exit 0).
$BIN --envelope "$ENV" --guidance paper "$T/under.csv" -o "$T/u.csv" --report "$T/u.json" 2> "$T/err"
check $? 1 "under the plate (--guidance paper): exit 1"
grep -q "task not done" "$T/err" && ! grep -q unsafe "$T/err"; check $? 0 "under: the only failure is the task ($(tail -1 "$T/err"))"
read -r tip_err shaft worst what <<< "$(python3 "$T/check.py" "$ENV" "$T/u.csv")"
check "$(python3 -c "print($tip_err < 1e-9, $shaft >= 0, $worst <= 1)")" "True True True" "under: own FK: shaft sigma >= 0 ($shaft), limits ($worst $what)"
$BIN --envelope "$ENV" "$T/under.csv" -o "$T/up.csv" --report "$T/up.json" 2> "$T/err"
check $? 0 "under the plate (planned guidance): exit 0 ($(tail -1 "$T/err"))"
read -r tip_err shaft worst what <<< "$(python3 "$T/check.py" "$ENV" "$T/up.csv")"
check "$(python3 -c "print($tip_err < 1e-9, $shaft >= 0, $worst <= 1)")" "True True True" "under, planned: own FK: shaft sigma >= 0 ($shaft), limits ($worst $what)"
python3 -c "
import json; r = json.load(open('$T/up.json'))
assert r['task_done'] and r['collision_free'] and r['within_limits'] and r['planned_detours'][0]['open'], r
"
check $? 0 "under, planned: the report has an open detour and the task done"
$BIN --envelope "$ENV" --no-whole-body "$T/under.csv" -o "$T/un.csv" --report "$T/un.json" 2> "$T/err"
read -r tip_err shaft worst what <<< "$(python3 "$T/check.py" "$ENV" "$T/un.csv")"
check "$(python3 -c "print($shaft < 0)")" True "under, tip rows only (--no-whole-body): the shaft cuts the plate (own FK sigma $shaft)"

# Bad input: one error line, exit 2, nothing written.
expect_err() {  # name, expected substring, args...
  local name=$1 want=$2; shift 2
  rm -f "$T/out.csv" "$T/j.csv"
  $BIN "$@" -o "$T/out.csv" 2> "$T/err"; local rc=$?
  check "$rc" 2 "$name: exit 2"
  grep -q -- "$want" "$T/err" || { echo "FAIL: $name: stderr lacks '$want': $(cat "$T/err")"; fail=1; }
  [ "$(wc -l < "$T/err")" -eq 1 ] || { echo "FAIL: $name: more than one stderr line"; fail=1; }
  [ ! -e "$T/out.csv" ] && [ ! -e "$T/j.csv" ] || { echo "FAIL: $name: output written"; fail=1; }
}
expect_err "tool length 0" "tool-length" --envelope "$ENV" --tool-length 0 "$T/beside.csv"
expect_err "tool radius < 0" "tool-radius" --envelope "$ENV" --tool-radius -0.001 "$T/beside.csv"
{ echo "t,x,y,z"; echo "0,0.42,0,0.35"; echo "1,0.9,0,0.35"; echo "2,1.6,0,0.35"; } > "$T/far.csv"
expect_err "unreachable reference row" "row 2: point .* is out of the arm.s reach" --envelope "$ENV" "$T/far.csv"
# A plate around the shaft at the start (the tip itself is outside it): a body inside at t0.
python3 -c "
import json; e = json.load(open('$ENV')); e['superellipsoids'][0]['center'] = [0.42, -0.05, 0.41]; json.dump(e, open('$T/shaft_env.json', 'w'))"
expect_err "start with the shaft inside" "start pose has tool inside" --envelope "$T/shaft_env.json" "$T/beside.csv"
expect_err "joint trajectory on the point robot" "joint-trajectory" --robot point --envelope "$ENV" --joint-trajectory "$T/j.csv" "$T/beside.csv"
expect_err "joint trajectory at 500 Hz" "joint-trajectory" --rate 500 --envelope "$ENV" --joint-trajectory "$T/j.csv" "$T/beside.csv"
# The Franka runs at libfranka's 1 kHz only (16 Hz ended "solve_qp: H is not positive definite" or a
# task verdict); the point robot keeps every rate (tools/tests/fg-filter.sh).
for r in 16 500 2000; do
  expect_err "Franka at $r Hz" "--rate: the Franka runs at 1000 Hz only .* got $r; other rates need --robot point" \
    --rate $r --envelope "$ENV" "$T/beside.csv"
done
exit $fail
