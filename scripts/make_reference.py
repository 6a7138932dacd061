#!/usr/bin/env python3
"""make_reference.py: a reference end-effector trajectory spliced smoothly from straight segments.

The corners of the polyline through --waypoints are rounded with quadratic Bezier arcs (tangent
continuous), the path is parameterised by arc length, and a rest-to-rest minimum-jerk time law
s(t) = L (10 u^3 - 15 u^4 + 6 u^5), u = t / T, moves along it. Writes CSV t,x,y,z,vx,vy,vz
(formats/README.md) with 17 significant digits, so it is byte-identical on every run.
"""
import argparse
import math
import sys


def lerp(a, b, u):
    return [a[i] + (b[i] - a[i]) * u for i in range(3)]


def dist(a, b):
    return math.sqrt(sum((a[i] - b[i]) ** 2 for i in range(3)))


def build(wp, radius, n=2000):
    """Dense polyline of the rounded path."""
    out = [wp[0]]
    start = wp[0]
    for k in range(1, len(wp) - 1):
        a, c, b = wp[k - 1], wp[k], wp[k + 1]
        d = min(radius, 0.5 * dist(a, c), 0.5 * dist(c, b))
        p_in = lerp(c, a, d / dist(a, c))
        p_out = lerp(c, b, d / dist(c, b))
        for i in range(1, n + 1):
            out.append(lerp(start, p_in, i / n))
        for i in range(1, n + 1):
            u = i / n
            out.append([(1 - u) ** 2 * p_in[j] + 2 * u * (1 - u) * c[j] + u * u * p_out[j] for j in range(3)])
        start = p_out
    for i in range(1, n + 1):
        out.append(lerp(start, wp[-1], i / n))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--waypoints', required=True, help='x,y,z;x,y,z;... metres, base frame')
    ap.add_argument('--duration', type=float, default=10.0, help='seconds (default 10)')
    ap.add_argument('--rate', type=float, default=1000.0, help='samples per second (default 1000)')
    ap.add_argument('--radius', type=float, default=0.03, help='corner rounding, metres (default 0.03)')
    ap.add_argument('-o', '--output', default='-')
    a = ap.parse_args()
    wp = [[float(v) for v in w.split(',')] for w in a.waypoints.split(';')]
    if len(wp) < 2 or any(len(w) != 3 for w in wp):
        sys.exit('error: --waypoints: need at least two x,y,z points')
    path = build(wp, a.radius)
    cum = [0.0]
    for i in range(1, len(path)):
        cum.append(cum[-1] + dist(path[i - 1], path[i]))
    L, T = cum[-1], a.duration
    steps = int(round(T * a.rate))
    lines = ['# reference: %d segments through %s, corner radius %g m, min-jerk over %g s'
             % (len(wp) - 1, a.waypoints, a.radius, T), 't,x,y,z,vx,vy,vz']
    j = 0
    for k in range(steps + 1):
        t = k / a.rate
        u = t / T
        s = L * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5)
        sd = L * (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / T
        while j < len(cum) - 2 and cum[j + 1] < s:
            j += 1
        seg = cum[j + 1] - cum[j]
        w = 0.0 if seg == 0 else min(1.0, max(0.0, (s - cum[j]) / seg))
        p = lerp(path[j], path[j + 1], w)
        tan = [(path[j + 1][i] - path[j][i]) / seg if seg > 0 else 0.0 for i in range(3)]
        v = [tan[i] * sd for i in range(3)]
        lines.append(','.join('%.17g' % (x + 0.0) for x in [t] + p + v))
    text = '\n'.join(lines) + '\n'
    if a.output == '-':
        sys.stdout.write(text)
    else:
        import os
        import tempfile
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(a.output)) or '.')
        with os.fdopen(fd, 'w') as f:
            f.write(text)
        os.replace(tmp, a.output)


if __name__ == '__main__':
    main()
