#!/usr/bin/env python3
"""limit_scenes.py: random plate scenes for the Franka filter, and an independent check of the
Panda's limits (testdata/franka/panda.md 3) from the columns fg-filter writes.

  limit_scenes.py scene SEED DIR    writes DIR/env.json (1-3 thin super-ellipsoids near
                                    (0.5, 0, 0.3) m; scene() says which kinds) and DIR/ref.csv
                                    (a rest-to-rest minimum-jerk line at 100 Hz)
  limit_scenes.py check CSV [REPORT]  prints one JSON line: the worst ratio of each limit from
                                    the written t, q, dq, tau columns (finite differences at the
                                    written period; at rest before the first row), and, with the
                                    report, the tau before t0 for the first torque rate

Ratios (1 = the limit): q: distance beyond the box over the half range, plus 1 when outside
(|q - mid| / half); dq: max(|dq|, |q(k+1) - q(k)| / dt) / dq_max; ddq: |dq(k+1) - dq(k)| / dt and
the second difference of q; jerk: the differences of those; tau: |tau| / tau_max; dtau:
|tau(k) - tau(k-1)| / dt (the last row repeats the one before it and is skipped). Pure Python,
nothing from the project.
"""
import csv
import json
import math
import os
import random
import sys

QMIN = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
QMAX = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
DQ = [2.175] * 4 + [2.61] * 3
DDQ = [15, 7.5, 10, 12.5, 15, 20, 20]
JERK = [7500, 3750, 5000, 6250, 7500, 10000, 10000]
TAU = [87] * 4 + [12] * 3
DTAU = [1000] * 7


def rot(axis, ang):
    x, y, z = axis
    c, s = math.cos(ang), math.sin(ang)
    C = 1 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def unit(v):
    n = math.sqrt(sum(a * a for a in v))
    return [a / n for a in v]


def sigma(se, p):
    R, c, s, n = se["rotation"], se["center"], se["semi_axes"], se["exponent"]
    d = [p[i] - c[i] for i in range(3)]
    q = [sum(R[r][k] * d[r] for r in range(3)) for k in range(3)]  # local = R^T d
    return sum(abs(q[k] / s[k]) ** (2 * n) for k in range(3)) - 1


def frame(normal, rnd):
    z = unit(normal)
    x = unit([-z[1], z[0], 0.0]) if abs(z[2]) < 0.9 else unit([0.0, -z[2], z[1]])
    R = rot(z, rnd.uniform(-0.1, 0.1))
    x = [sum(R[i][k] * x[k] for k in range(3)) for i in range(3)]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    return [[x[i], y[i], z[i]] for i in range(3)]  # columns: x, y, thin axis = normal


def plate(c, R, s, n):
    return {"center": c, "rotation": R, "semi_axes": s, "exponent": n, "points": 0, "volume": 0.0}


def scene(seed, out):
    """Kind seed % 4: 0 through a vertical plate, 1 under a horizontal plate (the shaft would cut
    it), 2 through the gap between two vertical plates, 3 a line at random through 1-3 plates
    at random orientations. Mean speed 0.08-0.4 m/s (the peak 1.875 times that)."""
    rnd = random.Random(seed)
    kind = seed % 4
    u = rnd.uniform
    c = [u(0.45, 0.6), u(-0.15, 0.15), u(0.24, 0.34)]
    n = rnd.choice([2, 3, 4])
    side = [1.0, 0.0, 0.0] if rnd.random() < 0.5 else [0.0, 1.0, 0.0]
    other = [0.0, 1.0, 0.0] if side[0] > 0 else [1.0, 0.0, 0.0]
    length = u(0.16, 0.28)
    ses = []
    if kind == 0:
        R = frame(side, rnd)
        ses.append(plate(c, R, [u(0.03, 0.06), u(0.03, 0.06), u(0.002, 0.006)], n))
        off = [R[i][0] * u(-0.02, 0.02) + R[i][1] * u(-0.02, 0.02) for i in range(3)]
        a, b = [c[i] + off[i] - side[i] * length / 2 for i in range(3)], [c[i] + off[i] + side[i] * length / 2 for i in range(3)]
    elif kind == 1:
        ses.append(plate(c, frame([0, 0, 1], rnd), [u(0.03, 0.05), u(0.03, 0.05), u(0.002, 0.004)], n))
        below = [c[0], c[1], c[2] - u(0.03, 0.06)]
        a, b = [below[i] - side[i] * length / 2 for i in range(3)], [below[i] + side[i] * length / 2 for i in range(3)]
    elif kind == 2:
        gap, th, w = u(0.03, 0.06), u(0.002, 0.004), u(0.03, 0.05)
        for sg in (-1, 1):
            ses.append(plate([c[i] + sg * other[i] * (gap / 2 + th) for i in range(3)], frame(other, rnd),
                             [w, u(0.03, 0.05), th], n))
        a, b = [c[i] - side[i] * length / 2 for i in range(3)], [c[i] + side[i] * length / 2 for i in range(3)]
    else:
        for i in range(rnd.randint(1, 3)):
            axis = unit([rnd.gauss(0, 1) for _ in range(3)])
            ci = c if i == 0 else [c[k] + u(-0.07, 0.07) for k in range(3)]
            ses.append(plate(ci, rot(axis, u(0, math.pi)), [u(0.025, 0.06), u(0.02, 0.05), u(0.003, 0.008)], n))
        d = unit([rnd.gauss(0, 1), rnd.gauss(0, 1), 0.3 * rnd.gauss(0, 1)])
        a, b = [c[k] - length / 2 * d[k] for k in range(3)], [c[k] + length / 2 * d[k] for k in range(3)]
    T = length / u(0.08, 0.4) * 1.875
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "env.json"), "w") as f:
        json.dump({"format": "fghocbf.envelope", "version": 1, "units": "m", "method": "hand-made",
                   "superellipsoids": ses, "total_volume": 0.0}, f, indent=1)
    with open(os.path.join(out, "ref.csv"), "w") as f:
        f.write("t,x,y,z\n")
        m = int(round(T * 100))
        for k in range(m + 1):
            uu = k / m
            s = uu ** 3 * (10 - 15 * uu + 6 * uu * uu)
            f.write(",".join(repr(v) for v in [k / 100.0] + [a[i] + s * (b[i] - a[i]) for i in range(3)]) + "\n")


def check(path, report=None):
    rows = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
    col = lambda name: [float(r[name]) for r in rows]
    t = col("t")
    n = len(t)
    dt = (t[-1] - t[0]) / (n - 1)
    tau_before = None
    if report:
        tb = json.load(open(report)).get("joint_limits", {}).get("tau_before")
        tau_before = tb
    worst = {k: [0.0, -1, 0.0] for k in ("q", "dq", "ddq", "jerk", "tau", "dtau")}

    def bump(k, r, j, tt):
        if r > worst[k][0]:
            worst[k] = [r, j + 1, tt]

    for j in range(7):
        q, dq, tau = col("q%d" % (j + 1)), col("dq%d" % (j + 1)), col("tau%d" % (j + 1))
        mid, half = 0.5 * (QMAX[j] + QMIN[j]), 0.5 * (QMAX[j] - QMIN[j])
        a_prev = 0.0  # from dq
        v_prev, qa_prev = 0.0, 0.0  # from q
        for k in range(n):
            bump("q", abs(q[k] - mid) / half, j, t[k])
            bump("dq", abs(dq[k]) / DQ[j], j, t[k])
            bump("tau", abs(tau[k]) / TAU[j], j, t[k])
            if k < n - 1:
                if k > 0:
                    bump("dtau", abs(tau[k] - tau[k - 1]) / dt / DTAU[j], j, t[k])
                elif tau_before is not None:
                    bump("dtau", abs(tau[0] - tau_before[j]) / dt / DTAU[j], j, t[0])
                a = (dq[k + 1] - dq[k]) / dt
                bump("ddq", abs(a) / DDQ[j], j, t[k])
                bump("jerk", abs(a - a_prev) / dt / JERK[j], j, t[k])
                a_prev = a
                v = (q[k + 1] - q[k]) / dt
                qa = (v - v_prev) / dt
                bump("dq", abs(v) / DQ[j], j, t[k])
                bump("ddq", abs(qa) / DDQ[j], j, t[k])
                bump("jerk", abs(qa - qa_prev) / dt / JERK[j], j, t[k])
                v_prev, qa_prev = v, qa
    out = {k: round(v[0], 6) for k, v in worst.items()}
    out["worst"] = max(v[0] for v in worst.values())
    out["where"] = {k: [v[1], round(v[2], 4)] for k, v in worst.items()}
    out["rows"] = n
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "scene":
        scene(int(sys.argv[2]), sys.argv[3])
    elif len(sys.argv) in (3, 4) and sys.argv[1] == "check":
        check(sys.argv[2], sys.argv[3] if len(sys.argv) == 4 else None)
    else:
        sys.stderr.write("error: usage: limit_scenes.py scene SEED DIR | check CSV [REPORT]\n")
        sys.exit(2)
