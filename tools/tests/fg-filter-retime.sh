#!/usr/bin/env bash
# fg-filter on the Franka where a barrier row conflicts with the limit rows (a plate above a fast
# line, --alpha1/--alpha2 80: the shaft's row turns on faster than the jerk and torque-rate rows
# let the arm follow). Checked from the written columns by scripts/limit_scenes.py check (pure
# Python finite differences, panda.md 3): every limit ratio <= 1 with and without re-timing; the
# re-timed run needs no relaxation, its t column stays at 1 ms, its xr,yr,zr lie on the given line
# and end at its end, and its delay equals the written span less the reference's.
. "$(dirname "$0")/lib.bash" fg-filter-retime
BIN=$FG_BIN/fg-filter
CHECK=$FG_SOURCE_DIR/scripts/limit_scenes.py
if ! "$BIN" --help 2>&1 | grep -q franka; then ok "skip: no franka"; exit 0; fi
python3 - "$T" <<'PY'
import json, sys
T = sys.argv[1]
se = {"center": [0.5355187866377853, 0.09708127577439837, 0.26007762322923755],  # limit_scenes.py scene 6009
      "rotation": [[-0.06727695856168962, 0.9977343388130373, 0.0], [-0.9977343388130373, -0.06727695856168962, 0.0], [0, 0, 1]],
      "semi_axes": [0.043533618823457, 0.042395912360179755, 0.0033924268879304007], "exponent": 3}
json.dump({"format": "fghocbf.envelope", "version": 1, "superellipsoids": [se]}, open(T + "/env.json", "w"))
x, z, y0, y1, dur = 0.5355187866377853, 0.20392852015936805, -0.03285629185057995, 0.2270188433993767, 2.28
with open(T + "/ref.csv", "w") as f:
    f.write("t,x,y,z\n")
    n = round(dur * 100)
    for k in range(n + 1):
        u = k / n; s = u ** 3 * (10 - 15 * u + 6 * u * u)
        f.write("%r,%r,%r,%r\n" % (k / 100, x, y0 + s * (y1 - y0), z))
PY
A=(--envelope "$T/env.json" --method hocbf --alpha1 80 --alpha2 80 --allow-unfinished -q)

# 1. No re-timing: the relaxed QP relaxes the shaft's barrier row only; the run exits 1 and says so.
"$BIN" "${A[@]}" --no-retime "$T/ref.csv" -o "$T/plain.csv" --report "$T/plain.json" 2> "$T/plain.err"; rc=$?
[ $rc = 1 ] && grep -q "rows relaxed" "$T/plain.err" && ok "--no-retime: exit 1, the relaxation named" ||
  bad "--no-retime: exit $rc, stderr: $(cat "$T/plain.err")"
python3 - "$T/plain.json" <<'PY' && ok "--no-retime: the report lists tier-1 barrier rows only" || bad "--no-retime: report"
import json, sys
q = json.load(open(sys.argv[1]))["qp"]
assert q["infeasible_steps"] >= 1 and q["relaxed_rows"] >= 1 and q["relaxations"], q
assert all(x["tier"] == 1 and "superellipsoids" in x["row"] and x["amount"] > 0 for x in q["relaxations"]), q
assert q["relaxed_max"]["tier2"] == 0 and q["relaxed_max"]["tier3"] == 0, q
PY
w=$(python3 "$CHECK" check "$T/plain.csv" | python3 -c 'import json,sys; print(json.load(sys.stdin)["worst"])')
python3 -c "import sys; sys.exit(0 if $w <= 1.0 else 1)" && ok "--no-retime: worst limit ratio $w <= 1" ||
  bad "--no-retime: worst limit ratio $w"

# 2. Re-timed (the default): no relaxation, exit 0, the limits kept, the delay reported.
"$BIN" "${A[@]}" "$T/ref.csv" -o "$T/rt.csv" --report "$T/rt.json" 2> "$T/rt.err"; rc=$?
[ $rc = 0 ] && ok "re-timed: exit 0" || bad "re-timed: exit $rc, stderr: $(cat "$T/rt.err")"
w=$(python3 "$CHECK" check "$T/rt.csv" | python3 -c 'import json,sys; print(json.load(sys.stdin)["worst"])')
python3 -c "import sys; sys.exit(0 if $w <= 1.0 else 1)" && ok "re-timed: worst limit ratio $w <= 1" ||
  bad "re-timed: worst limit ratio $w"
python3 - "$T/rt.csv" "$T/rt.json" <<'PY' && ok "re-timed: columns and report agree" || bad "re-timed: columns or report"
import csv, json, sys
rows = list(csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#")))
r = json.load(open(sys.argv[2]))
rt, q = r["retime"], r["qp"]
assert q["infeasible_steps"] == 0 and q["relaxed_rows"] == 0, q
assert rt["runs"] >= 2 and rt["stop"] is None and rt["intervals"], rt
t = [float(x["t"]) for x in rows]
assert all(abs(b - a - 1e-3) < 1e-9 for a, b in zip(t, t[1:])), "t not at 1 ms"
assert abs(rt["delay"] - (t[-1] - t[0] - 2.28)) < 1.5e-3, (rt["delay"], t[-1])
x, z, y0, y1 = 0.5355187866377853, 0.20392852015936805, -0.03285629185057995, 0.2270188433993767
ys = [float(x_["yr"]) for x_ in rows]
assert all(abs(float(x_["xr"]) - x) < 1e-12 and abs(float(x_["zr"]) - z) < 1e-12 for x_ in rows)
assert all(b >= a - 1e-15 for a, b in zip(ys, ys[1:])) and abs(ys[-1] - y1) < 1e-12 and abs(ys[0] - y0) < 1e-12
# slower than the given reference where re-timed: the written yr lags the given time law there
iv = rt["intervals"][0]
k = next(i for i, tt in enumerate(t) if tt >= iv["end"])
u = t[k] / 2.28; s = u ** 3 * (10 - 15 * u + 6 * u * u)
assert ys[k] < y0 + s * (y1 - y0) - 1e-3, (ys[k], y0 + s * (y1 - y0))
PY
"$BIN" "${A[@]}" "$T/ref.csv" -o "$T/rt2.csv" --report "$T/rt2.json" 2> /dev/null
cmp -s "$T/rt.csv" "$T/rt2.csv" && cmp -s "$T/rt.json" "$T/rt2.json" && ok "re-timed: byte-identical rerun" ||
  bad "re-timed: rerun differs"

# 3. Bad --retime-runs: one error line, exit 2, nothing written.
"$BIN" "${A[@]}" --retime-runs 0 "$T/ref.csv" -o "$T/bad.csv" 2> "$T/bad.err"; rc=$?
[ $rc = 2 ] && [ "$(wc -l < "$T/bad.err")" = 1 ] && grep -q "^fg-[a-z]*: error: .*retime-runs" "$T/bad.err" && [ ! -e "$T/bad.csv" ] &&
  ok "--retime-runs 0: exit 2" || bad "--retime-runs 0: exit $rc, stderr: $(cat "$T/bad.err")"
exit $fail
