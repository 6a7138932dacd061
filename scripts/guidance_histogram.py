#!/usr/bin/env python3
"""The guidance comparison's picture and table from the per-scene CSV that the guidance comparison
writes (FG_GUIDANCE_CSV=... build/libsafety/whole_body_property_test
--gtest_also_run_disabled_tests --gtest_filter=GuidanceComparison.DISABLED_Scenes300; make -f
Makefile.examples guidance-comparison runs both).

Writes a PNG: one detour histogram per method (FG-HOCBF planned, FG-HOCBF paper, HOCBF, APF),
stacked, same bins (0.01 m, the last bin holds everything beyond 0.4 m), and a Markdown table:
per method mean, median and p90 detour, goal reached, body or limit violations (the test's own
FK and finite-difference checks), mean extra path and lateral reversals. Pure Python (zlib PNG,
a 5x7 bitmap font): no plotting library is needed."""
import argparse
import csv
import math
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fgpy  # noqa: E402

FONT = {  # 5x7 glyphs, rows top to bottom, bit 4 = leftmost column
    '0': [14, 17, 19, 21, 25, 17, 14], '1': [4, 12, 4, 4, 4, 4, 14], '2': [14, 17, 1, 2, 4, 8, 31],
    '3': [30, 1, 1, 14, 1, 1, 30], '4': [2, 6, 10, 18, 31, 2, 2], '5': [31, 16, 30, 1, 1, 17, 14],
    '6': [6, 8, 16, 30, 17, 17, 14], '7': [31, 1, 2, 4, 8, 8, 8], '8': [14, 17, 17, 14, 17, 17, 14],
    '9': [14, 17, 17, 15, 1, 2, 12], '.': [0, 0, 0, 0, 0, 12, 12], '-': [0, 0, 0, 31, 0, 0, 0],
    ' ': [0] * 7, 'm': [0, 0, 26, 21, 21, 21, 21], 'a': [0, 0, 14, 1, 15, 17, 15], 'n': [0, 0, 22, 25, 17, 17, 17],
    'e': [0, 0, 14, 17, 31, 16, 14], 'p': [0, 0, 30, 17, 30, 16, 16], 'f': [6, 9, 8, 28, 8, 8, 8],
    'g': [0, 15, 17, 17, 15, 1, 14], 'h': [16, 16, 22, 25, 17, 17, 17], 'o': [0, 0, 14, 17, 17, 17, 14],
    'c': [0, 0, 14, 16, 16, 17, 14], 'b': [16, 16, 22, 25, 17, 17, 30], 'r': [0, 0, 22, 25, 16, 16, 16],
    'd': [1, 1, 13, 19, 17, 17, 15], 't': [8, 8, 28, 8, 8, 9, 6], 'u': [0, 0, 17, 17, 17, 19, 13],
    'l': [12, 4, 4, 4, 4, 4, 14], 's': [0, 0, 15, 16, 14, 1, 30], 'i': [4, 0, 12, 4, 4, 4, 14],
    '(': [2, 4, 8, 8, 8, 4, 2], ')': [8, 4, 2, 2, 2, 4, 8], ',': [0, 0, 0, 0, 12, 4, 8], '=': [0, 0, 31, 0, 31, 0, 0],
    'x': [0, 0, 17, 10, 4, 10, 17], 'v': [0, 0, 17, 17, 17, 10, 4], 'k': [16, 16, 18, 20, 24, 20, 18],
}
COLORS = {'fg-hocbf': (200, 40, 40), 'fg-hocbf-paper': (230, 150, 40), 'hocbf': (40, 90, 200), 'apf': (60, 160, 60)}


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray(b'\xff' * (w * h * 3))

    def rect(self, x0, y0, x1, y1, c):
        for y in range(max(0, y0), min(self.h, y1)):
            for x in range(max(0, x0), min(self.w, x1)):
                i = (y * self.w + x) * 3
                self.px[i:i + 3] = bytes(c)

    def text(self, x, y, s, c=(0, 0, 0), scale=2):
        for ch in s:
            g = FONT.get(ch.lower(), FONT[' '])
            for r, bits in enumerate(g):
                for col in range(5):
                    if bits & (16 >> col):
                        self.rect(x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, c)
            x += 6 * scale

    def png(self):
        raw = b''.join(b'\x00' + bytes(self.px[y * self.w * 3:(y + 1) * self.w * 3]) for y in range(self.h))
        def chunk(t, d):
            return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
        return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', self.w, self.h, 8, 2, 0, 0, 0)) +
                chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))


def p90(v):
    v = sorted(v)
    return v[math.ceil(0.9 * len(v)) - 1] if v else float('nan')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('csv')
    ap.add_argument('--png', required=True)
    ap.add_argument('--md', required=True)
    a = ap.parse_args()
    rows = [r for r in csv.DictReader(open(a.csv)) if r.get('worst_ratio') not in (None, '')]
    methods = [m for m in COLORS if any(r['method'] == m for r in rows)]
    data = {m: [r for r in rows if r['method'] == m] for m in methods}
    bins, width = 41, 0.01
    W, panel = 900, 170
    cv = Canvas(W, 40 + panel * len(methods) + 40)
    cv.text(20, 10, 'detour (m) per scene, %d scenes' % len(data[methods[0]]))
    top = max(max(sum(1 for r in v if min(bins - 1, int(float(r['detour']) / width)) == b) for b in range(bins))
              for v in data.values())
    for k, m in enumerate(methods):
        y0 = 40 + k * panel
        counts = [0] * bins
        for r in data[m]:
            counts[min(bins - 1, int(float(r['detour']) / width))] += 1
        base = y0 + panel - 30
        bw = (W - 80) // bins
        for b, c in enumerate(counts):
            hgt = int((panel - 50) * c / top) if top else 0
            cv.rect(60 + b * bw, base - hgt, 60 + (b + 1) * bw - 2, base, COLORS[m])
        cv.rect(60, base, W - 20, base + 1, (0, 0, 0))
        d = [float(r['detour']) for r in data[m]]
        cv.text(70, y0 + 4, '%s  mean %.3f  p90 %.3f  goal %d' % (m, sum(d) / len(d), p90(d),
                                                                 sum(int(r['goal']) for r in data[m])), COLORS[m])
        for t in range(0, 5):
            cv.text(60 + int(t * 10 * bw) - 10, base + 6, '%.1f' % (t / 10), scale=1)
    tmp = a.png + '.tmp'
    with open(tmp, 'wb') as f:
        f.write(cv.png())
    os.replace(tmp, a.png)
    L = ['# Guidance comparison on %d seeded Franka scenes' % len(data[methods[0]]), '',
         'From `%s` (libsafety/tests/whole_body_property_test.cpp GuidanceComparison: the property generator\'s '
         'scenes and multi-plate cascades, gaps 0.04-0.1 m). Detour = max |p - p_ref| from the written columns; '
         'violations = a body part inside a plate (FK from q) or a Panda limit broken (finite differences), by the '
         'test\'s own checks; fg-hocbf = planned guidance (default), fg-hocbf-paper = eqs. 15-19.' % os.path.basename(a.csv), '',
         '| method | mean detour (m) | median | p90 | goal reached | violations | mean extra path (m) | mean reversals |',
         '|---|---|---|---|---|---|---|---|']
    for m in methods:
        v = data[m]
        d = sorted(float(r['detour']) for r in v)
        viol = sum(1 for r in v if float(r['body_min']) < 0 or float(r['worst_ratio']) > 1)
        L.append('| %s | %.4f | %.4f | %.4f | %d / %d | %d | %.4f | %.2f |' % (
            m, sum(d) / len(d), d[len(d) // 2], p90(d), sum(int(r['goal']) for r in v), len(v), viol,
            sum(float(r['extra_path']) for r in v) / len(v), sum(int(r['reversals']) for r in v) / len(v)))
    fgpy.write_text_atomic(a.md, '\n'.join(L) + '\n')


if __name__ == '__main__':
    main()
