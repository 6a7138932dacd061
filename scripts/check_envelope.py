#!/usr/bin/env python3
"""check_envelope.py CLOUD.ply ENVELOPE.json: independent check that every cloud point is inside
the envelope (sigma <= 0 for some super-ellipsoid) and that every volume is the closed form.
Prints 'points N outside K worst_sigma S volume_error E'; exit 1 if K > 0 or E > 1e-12."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fgpy  # noqa: E402

cols, _ = fgpy.read_ply(sys.argv[1])
env = fgpy.read_envelope(sys.argv[2])
outside, worst = fgpy.points_outside(env, cols)
err = 0.0
total = 0.0
for se in env['superellipsoids']:
    v = fgpy.volume(se)
    total += v
    err = max(err, abs(v - se['volume']) / v)
err = max(err, abs(total - env['total_volume']) / total)
print('points %d outside %d worst_sigma %.3g volume_error %.3g' % (len(cols['x']), outside, worst, err))
sys.exit(1 if outside > 0 or err > 1e-12 else 0)
