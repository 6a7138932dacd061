#!/usr/bin/env python3
"""inspect_reference.py: an endoscope inspection reference for fg-filter, made from the passages
of `fg-verify query` (their centrelines between neighbouring blades).

  inspect_reference.py QUERY.json --target P:F [--target P:F ...] [--blocked P:F:D] -o ref.csv

Each --target P:F is a point on passage P's centreline (P: index in the query's `passages`),
at the fraction F of its length from the outer end (0: the outermost station, 1: the innermost).
--blocked P:F:D is such a point moved towards the passage's first blade until it is D metres
from that blade's surface (a target the envelope's clearance does not allow: fg-filter reports
it missed). For each target, in the order given (the blocked ones last): from the entry point
--standoff metres outside the passage's outer station, along the straight line through the
target (the chord of the centreline), move in, settle, dwell, move out, then across to the next
entry. The tool axis (columns ax,ay,az) is the chord's direction, inwards; it turns during the
moves between entries. Moves are minimum-jerk (rest to rest), the reference is written at
--rate rows per second with the columns t,x,y,z,ax,ay,az,target (target k on the rows of the
dwell of the k-th target, 0 elsewhere).

Prints one line per target on stderr: its id, passage, position and the local passage width.
"""
import argparse
import json
import math
import sys


def fail(msg):
    print("inspect_reference: error: " + msg, file=sys.stderr)
    sys.exit(2)


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def add(a, b): return [a[i] + b[i] for i in range(3)]
def mul(a, s): return [a[i] * s for i in range(3)]
def norm(a): return math.sqrt(sum(x * x for x in a))
def unit(a):
    n = norm(a)
    return [x / n for x in a]


def minjerk(u):
    return u ** 3 * (10 - 15 * u + 6 * u * u)


def parse(spec, n, what):
    parts = spec.split(":")
    if len(parts) != n:
        fail("%s %r: expected %d fields separated by ':'" % (what, spec, n))
    try:
        p = int(parts[0])
        vals = [float(x) for x in parts[1:]]
    except ValueError:
        fail("%s %r: not numbers" % (what, spec))
    if not all(math.isfinite(v) for v in vals):
        fail("%s %r: not finite" % (what, spec))
    return p, vals


def centreline_point(passage, f):
    """The point at fraction f of the centreline's length from its outer end, and the passage's
    local width there (the nearest station's)."""
    pts = [c["point"] for c in passage["centreline"]][::-1]  # outer end first
    widths = [c["width"] for c in passage["centreline"]][::-1]
    if len(pts) < 2:
        fail("passage %s has no centreline (query with --stations > 1)" % passage["blades"])
    seg = [norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1)]
    goal = f * sum(seg)
    acc = 0.0
    for i, L in enumerate(seg):
        if acc + L >= goal or i == len(seg) - 1:
            u = 0.0 if L == 0 else min(1.0, max(0.0, (goal - acc) / L))
            w = widths[i] if u < 0.5 else widths[i + 1]
            return add(pts[i], mul(sub(pts[i + 1], pts[i]), u)), pts[0], w
        acc += L
    return pts[-1], pts[0], widths[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("query", help="fg-verify query report (JSON) with passages")
    ap.add_argument("--target", action="append", default=[], help="P:F, see above")
    ap.add_argument("--blocked", action="append", default=[], help="P:F:D, see above")
    ap.add_argument("--standoff", type=float, default=0.03, help="m outside the outer station (default 0.03)")
    ap.add_argument("--speed", type=float, default=0.04, help="m/s, mean speed of a move (default 0.04)")
    ap.add_argument("--dwell", type=float, default=2.0, help="s at each target (default 2)")
    ap.add_argument("--settle", type=float, default=0.5, help="s at rest before each dwell (default 0.5)")
    ap.add_argument("--rate", type=float, default=100.0, help="rows per second (default 100)")
    ap.add_argument("-o", "--output", required=True, help="reference CSV")
    a = ap.parse_args()
    for name in ("standoff", "speed", "dwell", "settle", "rate"):
        v = getattr(a, name)
        if not (math.isfinite(v) and v > 0):
            fail("--%s: must be a positive number, got %r" % (name, v))
    if not a.target and not a.blocked:
        fail("no --target or --blocked given")
    try:
        q = json.load(open(a.query))
    except (OSError, ValueError) as e:
        fail("%s: %s" % (a.query, e))
    passages = q.get("passages") or []
    goals = []  # (point, entry, passage, width, blocked)
    for spec in a.target:
        p, (f,) = parse(spec, 2, "--target")
        if not 0 <= p < len(passages):
            fail("--target %s: passage %d of %d" % (spec, p, len(passages)))
        if not 0 <= f <= 1:
            fail("--target %s: the fraction must be in [0, 1]" % spec)
        point, outer, w = centreline_point(passages[p], f)
        goals.append((point, outer, p, w, False))
    for spec in a.blocked:
        p, (f, d) = parse(spec, 3, "--blocked")
        if not 0 <= p < len(passages):
            fail("--blocked %s: passage %d of %d" % (spec, p, len(passages)))
        if not (0 <= f <= 1 and d >= 0):
            fail("--blocked %s: the fraction must be in [0, 1] and the distance >= 0" % spec)
        point, outer, w = centreline_point(passages[p], f)
        # the nearest station's point on the first blade
        st = min(passages[p]["centreline"], key=lambda c: norm(sub(c["point"], point)))
        on_a = st["on_blades"][0]
        to_a = sub(on_a, point)
        point = add(point, mul(unit(to_a), norm(to_a) - d))
        goals.append((point, outer, p, w, True))

    rows = []  # (t, p, axis, target)
    t = 0.0
    dt = 1.0 / a.rate

    def hold(p, ax, seconds, k):
        nonlocal t
        for _ in range(max(1, int(round(seconds * a.rate)))):
            rows.append((t, p, ax, k))
            t += dt

    def move(p0, p1, ax0, ax1):
        nonlocal t
        T = max(0.5, norm(sub(p1, p0)) / a.speed)  # mean speed a.speed (the peak is 1.875 x)
        n = max(2, int(round(T * a.rate)))
        for i in range(n):
            s = minjerk(i / n)
            ax = unit(add(mul(ax0, 1 - s), mul(ax1, s)))
            rows.append((t, add(p0, mul(sub(p1, p0), s)), ax, 0))
            t += dt

    prev_entry = prev_axis = None
    for k, (point, outer, p, w, blocked) in enumerate(goals, start=1):
        axis = unit(sub(point, outer))  # inwards, along the chord through the target
        entry = sub(outer, mul(axis, a.standoff))
        if prev_entry is None:
            hold(entry, axis, 0.5, 0)
        else:
            move(prev_entry, entry, prev_axis, axis)
        move(entry, point, axis, axis)
        hold(point, axis, a.settle, 0)
        hold(point, axis, a.dwell, k)
        move(point, entry, axis, axis)
        prev_entry, prev_axis = entry, axis
        print("inspect_reference: target %d: passage %d (blades %s)%s at [%.4f, %.4f, %.4f] m, passage %.1f mm wide"
              % (k, p, passages[p]["blades"], " (blocked)" if blocked else "", *point, w * 1e3), file=sys.stderr)
    hold(prev_entry, prev_axis, 0.5, 0)
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        f.write("t,x,y,z,ax,ay,az,target\n")
        for tt, p, ax, k in rows:
            f.write("%s,%s,%s,%s,%s,%s,%s,%d\n" % (repr(round(tt, 9)), *[repr(v) for v in p], *[repr(v) for v in ax], k))
    import os
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
