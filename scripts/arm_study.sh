#!/usr/bin/env bash
# arm_study.sh N [OUT]: N random plate scenes, fg-filter --method fg-hocbf and hocbf on each, every
# run checked by scripts/check_trajectory.py; prints a markdown table (also OUT/table.md).
#   BIN=folder of fg-scene, fg-sample, fg-cluster, fg-fit, fg-filter (default build/bin)
#   PY=python with numpy (default /usr/bin/python3); SEED0=first seed (default 7001)
#   FILTER_ARGS=extra fg-filter options for both methods (default none)
# Scene i (seed SEED0 + i): a thin symmetric NACA blade (a plate: thickness 4-8 % of a
# 0.06-0.10 m chord, span 0.06-0.10 m) laid about flat (roll 90 +- 20 deg, pitch +- 15, yaw +- 30)
# with its centre in x 0.45-0.55, y -0.03-0.03, z 0.27-0.35 m; its envelope by
# fg-sample | fg-cluster -k 4 --alpha search | fg-fit; a 2 s min-jerk reference (100 Hz, then a
# 1 s dwell at its end) of one of four kinds: down (vertical, through the plate), under
# (horizontal, 1-3 cm below the plate: the tip passes, the shaft above it would cut the plate),
# deep (horizontal, 10-13 cm below the plate: the tool passes, the flange and link 7 would cut
# it), through (horizontal, at the plate).
set -u
N=${1:?usage: arm_study.sh N [OUT]}
OUT=${2:-out/arm_study}
HERE=$(cd "$(dirname "$0")" && pwd)
BIN=${BIN:-$HERE/../build/bin}
PY=${PY:-/usr/bin/python3}
SEED0=${SEED0:-7001}
read -r -a EXTRA <<< "${FILTER_ARGS:-}"
for t in fg-scene fg-sample fg-cluster fg-fit fg-filter; do
  [ -x "$BIN/$t" ] || { echo "arm_study: error: $BIN/$t: not an executable (set BIN)" >&2; exit 2; }
done
"$PY" -c "import numpy" 2> /dev/null || { echo "arm_study: error: $PY has no numpy (set PY)" >&2; exit 2; }
mkdir -p "$OUT"
rows=()
for ((i = 0; i < N; i++)); do
  seed=$((SEED0 + i))
  D="$OUT/s$seed"
  mkdir -p "$D"
  # scene parameters and the reference kind from the seed
  read -r naca chord span roll pitch yaw kind < <("$PY" - "$seed" <<'PY'
import random, sys
r = random.Random(int(sys.argv[1]))
print("00%02d" % r.randint(4, 8), "%.4f" % r.uniform(0.06, 0.10), "%.4f" % r.uniform(0.06, 0.10),
      "%.2f" % (90 + r.uniform(-20, 20)), "%.2f" % r.uniform(-15, 15), "%.2f" % r.uniform(-30, 30),
      r.choice(["down", "under", "through", "deep"]))
PY
  )
  # place it: generate at the origin, then move its bounding-box centre to the chosen point
  "$BIN/fg-scene" --naca "$naca" --chord "$chord" --span "$span" --rpy "$roll,$pitch,$yaw" --position 0,0,0 -o "$D/raw.stl" -q || continue
  read -r px py pz < <("$PY" - "$seed" "$D/raw.stl" <<'PY'
import random, struct, sys
r = random.Random(int(sys.argv[1]) * 7919)
b = open(sys.argv[2], "rb").read(); n = struct.unpack_from("<I", b, 80)[0]
v = [struct.unpack_from("<12f", b, 84 + 50 * i)[3:] for i in range(n)]
lo = [min(min(t[k], t[k + 3], t[k + 6]) for t in v) for k in range(3)]
hi = [max(max(t[k], t[k + 3], t[k + 6]) for t in v) for k in range(3)]
c = [r.uniform(0.45, 0.55), r.uniform(-0.03, 0.03), r.uniform(0.27, 0.35)]
print(*["%.5f" % (c[k] - 0.5 * (lo[k] + hi[k])) for k in range(3)])
PY
  )
  "$BIN/fg-scene" --naca "$naca" --chord "$chord" --span "$span" --rpy "$roll,$pitch,$yaw" \
    --position "$px,$py,$pz" -o "$D/plate.stl" -q || continue
  "$BIN/fg-sample" "$D/plate.stl" -q | "$BIN/fg-cluster" -k 4 --alpha search -q | "$BIN/fg-fit" -q > "$D/env.json" || continue
  "$PY" - "$seed" "$kind" "$D/plate.stl" > "$D/ref.csv" <<'PY'
import random, struct, sys
r = random.Random(int(sys.argv[1]) * 104729); kind = sys.argv[2]
b = open(sys.argv[3], "rb").read(); n = struct.unpack_from("<I", b, 80)[0]
v = [struct.unpack_from("<12f", b, 84 + 50 * i)[3:] for i in range(n)]
lo = [min(min(t[k], t[k + 3], t[k + 6]) for t in v) for k in range(3)]
hi = [max(max(t[k], t[k + 3], t[k + 6]) for t in v) for k in range(3)]
c = [0.5 * (lo[k] + hi[k]) for k in range(3)]
if kind == "down":
    x, y = c[0] + r.uniform(-0.01, 0.01), c[1] + r.uniform(-0.01, 0.01)
    p0, p1 = [x, y, hi[2] + 0.08], [x, y, lo[2] - 0.05]
else:
    z = {"under": lo[2] - r.uniform(0.01, 0.03), "deep": lo[2] - r.uniform(0.10, 0.13), "through": c[2]}[kind]
    y = c[1] + r.uniform(-0.01, 0.01)
    p0, p1 = [lo[0] - 0.08, y, z], [hi[0] + 0.08, y, z]
print("t,x,y,z")
for k in range(301):  # the 2 s move, then a 1 s dwell at its end (the task's target)
    u = min(1.0, k / 200); s = u ** 3 * (10 - 15 * u + 6 * u * u)
    print(",".join(repr(q) for q in [k / 100] + [a + s * (bb - a) for a, bb in zip(p0, p1)]))
PY
  for method in fg-hocbf hocbf; do
    "$BIN/fg-filter" --envelope "$D/env.json" --method "$method" "$D/ref.csv" -o "$D/$method.csv" \
      --report "$D/$method.json" "${EXTRA[@]}" 2> "$D/$method.err"
    frc=$?
    if [ "$frc" -eq 2 ]; then
      rows+=("| $seed | $kind | $method | 2: $(head -c 80 "$D/$method.err" | tr '|\n' '/ ') | | | | | | | | |")
      continue
    fi
    "$PY" "$HERE/check_trajectory.py" "$D/$method.csv" --envelope "$D/env.json" --mesh "$D/plate.stl" \
      -o "$D/$method.check.json" 2> "$D/$method.check.err"
    crc=$?
    rows+=("$("$PY" - "$seed" "$kind" "$method" "$frc" "$crc" "$D/$method.json" "$D/$method.check.json" <<'PY'
import json, sys
seed, kind, method, frc, crc, rep, chk = sys.argv[1:]
r = json.load(open(rep)); c = json.load(open(chk))["checks"] if crc != "2" else None
v = "%s/%s/%s" % tuple("y" if r[k] else "n" for k in ("collision_free", "within_limits", "task_done"))
if c is None:
    print("| %s | %s | %s | %s %s | | checker exit 2 | | | | | | |" % (seed, kind, method, frc, v)); sys.exit()
L = c["limits"]
fail = [k for k, x in c.items() if not x["pass"]]
parts = [k for k, b in r["bodies"].items() if b["inside_samples"] > 0]
safe = r["collision_free"] and r["within_limits"]
S = c["shaft"]
real_bad = (not c["tip"]["pass"] or S["axis_distance_m"] < S["radius_m"] or c["links"]["inside_samples"] > 0
            or not c["limits"]["pass"] or c["mesh"]["tip_distance_m"] <= 0 or c["mesh"]["shaft_surface_distance_m"] < 0)
agree = "yes" if safe != real_bad else ("fg-filter conservative" if real_bad is False else "NO: fg-filter missed it")
lm = c["links"].get("mesh")
print("| %s | %s | %s | %s %s | %s | %s | %d | %s | %.2f | %.2f | %s %.3f | %s |" % (
    seed, kind, method, frc, v, " ".join("%s %d" % (k, r["bodies"][k]["inside_samples"]) for k in parts) or "-",
    "pass" if not fail else "fail: " + " ".join(fail),
    c["links"]["inside_samples"], "-" if lm is None else "%.3f (link %d%s)" % (1e3 * lm["distance_m"], lm["link"],
    ", %d points inside it" % lm["inside_mesh_samples"] if lm["inside_mesh_samples"] else ""),
    1e3 * S["clearance_m"], 1e3 * c["mesh"]["shaft_surface_distance_m"],
    L["worst"], L["worst_ratio"], agree))
PY
    )")
  done
done
{
  echo "| seed | reference | method | fg-filter exit, collision free/within limits/task done | fg-filter: parts inside (samples) | checker | link points inside | link surface to mesh (mm) | shaft clearance to envelope (mm) | shaft surface to mesh (mm) | worst limit ratio | verdict consistent |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
} | tee "$OUT/table.md"
