#!/usr/bin/env python3
"""out_index.py OUT "BLADES": the short index out/README.md linking every table and picture that
Makefile.examples made, with the headline figures read from the outputs themselves."""
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def main():
    out, blades = sys.argv[1], sys.argv[2].split()
    L = ['# fghocbf results', '',
         'Made by `make -f Makefile.examples`. Everything here is byte-identical across clean runs '
         'except the files whose names start with `timing`.', '',
         '## Envelopes of the bundled blades', '',
         '| blade | super-ellipsoids | alpha | total volume (m^3) | union volume (m^3) | coverage | picture |',
         '|---|---|---|---|---|---|---|']
    for b in blades:
        env = load(os.path.join(out, 'blades', b, 'envelope.json')) or {}
        ver = load(os.path.join(out, 'blades', b, 'verify.json')) or {}
        cov = (ver.get('coverage') or {}).get('area_fraction')
        uni = (ver.get('volume') or {}).get('union_volume')
        L.append('| %s | %d | %s | %.4g | %s | %s | [envelope.png](blades/%s/envelope.png) |' % (
            b, len(env.get('superellipsoids', [])), env.get('alpha'), env.get('total_volume', float('nan')),
            '%.4g' % uni if uni is not None else 'n/a', cov, b))
    L += ['', 'Per blade: `blades/NAME/` holds cloud.ply, clustered.ply, envelope.json, verify.json.', '',
          '## Tables and figures', '',
          '- [envelope-table.md](envelope-table.md) ([CSV](envelope-table.csv)): the paper\'s Fig. 6 '
          'comparison (sphere, mvse, paper, optimal; K = 2, 4, 6, 8); solve times in '
          '[timing-envelope-table.csv](timing-envelope-table.csv); [envelope-sweep.png](envelope-sweep.png).',
          '- [filter-table.md](filter-table.md) ([CSV](filter-table.csv)): the paper\'s simulation 2 '
          '(FG-HOCBF, HOCBF, APF on the simulated Franka); [fig7.png](fig7.png); '
          '[endoscope.png](endoscope.png).', '']
    sys.stdout.write('\n'.join(L))


if __name__ == '__main__':
    main()
