#!/usr/bin/python3
"""dwell_study.py: a dwell where fg-hocbf's planned detour is under way, measured.

    scripts/dwell_study.py [--bin build/bin] [--dwell 3] [--move 1,2,3] [--method fg-hocbf ...]
                           [--tracking paper|decoupled]

The Franka beside the bundled plate (testdata/filter/plate.json): a reference of two rest-to-rest
minimum-jerk moves, (0.503, 0.002, 0.42) -> (0.52, 0.002, 0.318) -> (0.58, 0.002, 0.22), each of
--move seconds, the second past the plate's +x rim, so that fg-hocbf plans a detour whose rise
is under way at the junction, where the reference rests; 0.5 s at rest at the end. The same
reference with a --dwell s dwell inserted at the junction (consecutive equal rows). Per method
and move time: the tip's path with the dwell against the path without it (the largest distance
from a point of one, every 5th row, to the other's polyline, both ways), the tip's distance to
the reference at the end of the dwell, and the planned detours. Tip positions are the written
x,y,z columns. Prints a markdown table; exit 0. docs/inspection.md has the figures.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True  # no __pycache__ in scripts/
from inspect_study import path_distance  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WAYPOINTS = [(0.503, 0.002, 0.42), (0.52, 0.002, 0.318), (0.58, 0.002, 0.22)]


def reference(path, move, dwell):
    rows, t = [], 0.0
    n = int(round(move * 100))
    for k in range(1, len(WAYPOINTS)):
        a, b = WAYPOINTS[k - 1], WAYPOINTS[k]
        for i in range(n):
            u = i / n
            s = u ** 3 * (10 - 15 * u + 6 * u * u)
            rows.append((t, [a[j] + s * (b[j] - a[j]) for j in range(3)]))
            t += 0.01
        hold = int(round(dwell * 100)) if k < len(WAYPOINTS) - 1 else 50
        for _ in range(max(1, hold)):
            rows.append((t, list(b)))
            t += 0.01
    with open(path, "w") as f:
        f.write("t,x,y,z\n")
        for tt, p in rows:
            f.write(",".join(repr(v) for v in [round(tt, 9)] + p) + "\n")
    return n / 100.0  # the junction's time


def path(f):
    r = list(csv.DictReader(open(f)))
    return (np.array([float(x["t"]) for x in r]), np.array([[float(x[c]) for c in "xyz"] for x in r]),
            np.array([[float(x[c]) for c in ("xr", "yr", "zr")] for x in r]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--dwell", type=float, default=3.0, help="s at the junction (default 3)")
    ap.add_argument("--move", default="1,2,3", help="durations of each move, s (default 1,2,3)")
    ap.add_argument("--method", action="append", help="fg-hocbf and/or hocbf (default both)")
    ap.add_argument("--tracking", default="paper", choices=("paper", "decoupled"),
                    help="fg-filter --tracking (default paper)")
    a = ap.parse_args()
    methods = a.method or ["fg-hocbf", "hocbf"]
    env = os.path.join(ROOT, "testdata", "filter", "plate.json")
    tmp = tempfile.mkdtemp(prefix="dwell_study.")
    print("| method | move (s) | dwell path -> no-dwell path (mm) | no-dwell -> dwell (mm) | tip to reference at "
          "the end of the dwell (mm) | planned detours (hold, s; shift, mm) |")
    print("|---|---|---|---|---|---|")
    for move in [float(x) for x in a.move.split(",")]:
        for m in methods:
            out = {}
            for d in (0.0, a.dwell):
                ref = os.path.join(tmp, "r%g-%g.csv" % (move, d))
                tj = reference(ref, move, d)
                safe, rep = os.path.join(tmp, "s.csv"), os.path.join(tmp, "r.json")
                subprocess.run(["nice", os.path.join(a.bin, "fg-filter"), "--envelope", env, "--method", m, ref,
                                "-o", safe, "--report", rep, "--allow-unfinished", "--tracking", a.tracking, "-q"],
                               check=True,
                               stderr=subprocess.DEVNULL)
                t, p, pr = path(safe)
                i = int(np.argmin(np.abs(t - (tj + d))))
                out[d] = (p, float(np.linalg.norm(p[i] - pr[i])), json.load(open(rep)).get("planned_detours", []))
            (p0, _, _), (p1, end1, det) = out[0.0], out[a.dwell]
            dets = "; ".join("%.2f-%.2f, %.1f" % (x["hold"][0], x["hold"][1], 1e3 * x["shift"]) for x in det) or "-"
            print("| %s | %.1f | %.3f | %.3f | %.2f | %s |" % (m, move, 1e3 * path_distance(p1, p0),
                                                            1e3 * path_distance(p0, p1), 1e3 * end1, dets))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
