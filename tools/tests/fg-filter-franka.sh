#!/usr/bin/env bash
# fg-filter on the Franka as a binary: whole-body verdict, joint limits, --joint-trajectory.
# Independent checks in Python from the written columns: forward kinematics by the Craig DH
# table (scripts/check_trajectory.py's, from testdata/franka/panda.json) against x,y,z and for
# the tool shaft against the plate; panda.json's limits by finite differences of q, dq, tau; the --joint-trajectory file against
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
import csv, json, os, sys
import numpy as np
sys.path.insert(0, os.path.join(os.environ["FG_SOURCE_DIR"], "scripts"))
import check_trajectory as ct  # the independent checker's forward kinematics and limits table
panda = ct.read_panda(os.path.join(os.environ["FG_SOURCE_DIR"], "testdata/franka/panda.json"))
env = json.load(open(sys.argv[1]))["superellipsoids"]; rows = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
L = 0.10
col = lambda name: np.array([[float(r["%s%d" % (name, i)]) for i in range(1, 8)] for r in rows])
q, dq, tau = col("q"), col("dq"), col("tau")
F7 = ct.dh_frames(q, panda["dh"])[6]
z = F7[:, :3, 2]; o = F7[:, :3, 3] + ct.FLANGE_D * z
tip = o + L * z
xyz = np.array([[float(r[c]) for c in "xyz"] for r in rows])
tip_err = float(np.abs(tip - xyz).max())
def sigma(se, P):
    R = np.array(se["rotation"]); Q = (P - np.array(se["center"])) @ R
    return (np.abs(Q / np.array(se["semi_axes"])) ** (2 * se["exponent"])).sum(axis=1) - 1
P = (o[:, None, :] + L * np.linspace(0, 1, 101)[None, :, None] * z[:, None, :]).reshape(-1, 3)
shaft = min(float(sigma(se, P).min()) for se in env)
lim = panda["lim"]; dt = 1e-3
ratios = {"q": np.where((q >= lim["q_min"]) & (q <= lim["q_max"]), 0.0, 2.0).max(),
          "dq": (np.abs(dq) / lim["qdot_max"]).max(), "tau": (np.abs(tau) / lim["tau_max"]).max(),
          "dtau": (np.abs(np.diff(tau[:-1], axis=0)) / dt / lim["taudot_max"]).max() if len(rows) > 2 else 0.0}
ddq = np.diff(dq, axis=0) / dt
ratios["ddq"] = (np.abs(ddq) / lim["qddot_max"]).max()
jerk = np.diff(np.vstack([np.zeros((1, 7)), ddq]), axis=0) / dt
ratios["jerk"] = (np.abs(jerk) / lim["qdddot_max"]).max()
what = max(ratios, key=lambda k: ratios[k]); worst = float(ratios[what])
print(f"{tip_err:.3e} {shaft:.6g} {worst:.6g} {what if worst > 0 else ''}")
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
read -r tip_err shaft worst what <<< "$(/usr/bin/python3 "$T/check.py" "$ENV" "$T/b.csv")"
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
read -r tip_err shaft worst what <<< "$(/usr/bin/python3 "$T/check.py" "$ENV" "$T/u.csv")"
check "$(python3 -c "print($tip_err < 1e-9, $shaft >= 0, $worst <= 1)")" "True True True" "under: own FK: shaft sigma >= 0 ($shaft), limits ($worst $what)"
$BIN --envelope "$ENV" "$T/under.csv" -o "$T/up.csv" --report "$T/up.json" 2> "$T/err"
check $? 0 "under the plate (planned guidance): exit 0 ($(tail -1 "$T/err"))"
read -r tip_err shaft worst what <<< "$(/usr/bin/python3 "$T/check.py" "$ENV" "$T/up.csv")"
check "$(python3 -c "print($tip_err < 1e-9, $shaft >= 0, $worst <= 1)")" "True True True" "under, planned: own FK: shaft sigma >= 0 ($shaft), limits ($worst $what)"
python3 -c "
import json; r = json.load(open('$T/up.json'))
assert r['task_done'] and r['collision_free'] and r['within_limits'] and r['planned_detours'][0]['open'], r
"
check $? 0 "under, planned: the report has an open detour and the task done"
$BIN --envelope "$ENV" --no-whole-body "$T/under.csv" -o "$T/un.csv" --report "$T/un.json" 2> "$T/err"
read -r tip_err shaft worst what <<< "$(/usr/bin/python3 "$T/check.py" "$ENV" "$T/un.csv")"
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
