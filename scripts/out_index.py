#!/usr/bin/env python3
"""out_index.py OUT "BLADES": the short index out/README.md linking every table and picture that
Makefile.examples made, with the headline figures read from the outputs themselves (envelope and
verification JSON, the two table CSVs). Byte-identical across runs: it reads no timing file."""
import csv
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def table(path):
    try:
        with open(path, newline='') as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def main():
    out, blades = sys.argv[1], sys.argv[2].split()
    L = ['# fghocbf results', '',
         'Made by `make -f Makefile.examples`. Everything here is byte-identical across clean runs '
         'except the files whose names start with `timing`.', '',
         '## Envelopes of the bundled blades', '',
         '| blade | super-ellipsoids | alpha | total volume (m^3) | union volume (m^3) | coverage | '
         'min clearance between blades (m) | passages open (min free gap > 0) | picture |',
         '|---|---|---|---|---|---|---|---|---|']
    for b in blades:
        env = load(os.path.join(out, 'blades', b, 'envelope.json')) or {}
        ver = load(os.path.join(out, 'blades', b, 'verify.json')) or {}
        cov = (ver.get('coverage') or {}).get('covered_fraction')
        uni = (ver.get('volume') or {}).get('union_volume')
        fs = ver.get('free_space') or {}
        passages = fs.get('passages') or []
        clear = fs.get('min_clearance')
        alpha = env.get('alpha', 'per blade: ' + str(env.get('part_alphas')))
        L.append('| %s | %d | %s | %.4g | %s | %s | %s | %s | [envelope.png](blades/%s/envelope.png) |' % (
            b, len(env.get('superellipsoids', [])), alpha, env.get('total_volume', float('nan')),
            '%.4g' % uni if isinstance(uni, float) else 'n/a', cov,
            '%.4g' % clear if isinstance(clear, (int, float)) else 'single blade',
            '%d of %d' % (sum(1 for q in passages if q['free_gap']['min'] > 0), len(passages)) if passages else '-',
            b))
    L += ['', 'Per blade: `blades/NAME/` holds cloud.ply, clustered.ply, envelope.json, verify.json '
          '(fg-verify report: coverage, union volume, clearance).', '',
          '## Tables and figures', '']
    rows = table(os.path.join(out, 'envelope-table.csv'))
    if rows:
        meshes = sorted({r['mesh'] for r in rows})
        ks = sorted({int(r['k']) for r in rows})
        methods = list(dict.fromkeys(r['method'] for r in rows))
        outside = sum(int(r['points_outside']) for r in rows)
        L.append('- [envelope-table.md](envelope-table.md) ([CSV](envelope-table.csv)): the paper\'s Fig. 6 '
                 'comparison (%s; K = %s; %s); %d of %d envelopes leave cloud points outside; solve times in '
                 '[timing-envelope-table.csv](timing-envelope-table.csv); '
                 '[envelope-sweep.png](envelope-sweep.png).' % (
                     ', '.join(methods), ', '.join(map(str, ks)), ', '.join(meshes),
                     sum(1 for r in rows if int(r['points_outside']) > 0) if outside else 0, len(rows)))
    rows = table(os.path.join(out, 'filter-table.csv'))
    if rows:
        L.append('- [filter-table.md](filter-table.md) ([CSV](filter-table.csv)): the paper\'s simulation 2 '
                 '(detour: %s); [fig7.png](fig7.png); [endoscope.png](endoscope.png); the arm clearing the '
                 'plates, links 1-7 and the endoscope as capsules: [arm.png](arm.png); QP times in '
                 '[timing-filter-table.csv](timing-filter-table.csv).' % ', '.join(
                     '%s %.4f m%s' % (r['method'], float(r['detour_m']), '' if r['safe'] == 'yes' else ' (UNSAFE)')
                     for r in rows))
    L.append('')
    sys.stdout.write('\n'.join(L))


if __name__ == '__main__':
    main()
