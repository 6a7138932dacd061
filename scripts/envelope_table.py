#!/usr/bin/env python3
"""envelope_table.py: the Fig. 6 comparison table from the runs of pipelines/envelope-table.mk.

For each mesh, method and K it reads $OUT/table/MESH/METHOD-kK.json (the envelope), counts the
cloud points outside it with the independent evaluation of scripts/fgpy.py, and reads fg-fit's
solve time from timing-fit-METHOD-kK.json and the wall time of cluster + fit from
timing-METHOD-kK.json. Writes a CSV (mesh,method,k,total_volume,points_outside,
ratio_to_optimal) and a Markdown table that are byte-identical across runs, and the solve times
with their ratio to `optimal` (measured side by side in the same run) to a separate timing CSV. The ordering check (optimal <=
paper < mvse << sphere) is reported per mesh and K in the Markdown, not enforced here.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fgpy  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', required=True)
    ap.add_argument('--meshes', required=True)
    ap.add_argument('--methods', required=True)
    ap.add_argument('--k', required=True)
    ap.add_argument('--csv', required=True)
    ap.add_argument('--md', required=True)
    ap.add_argument('--timing-csv', required=True, help='solve times (not byte-identical across runs)')
    a = ap.parse_args()
    rows = []
    for mesh in a.meshes.split():
        cols, _ = fgpy.read_ply(os.path.join(a.out, 'blades', mesh, 'cloud.ply'))
        for k in a.k.split():
            vols = {}
            for meth in a.methods.split():
                base = os.path.join(a.out, 'table', mesh)
                env = fgpy.read_envelope(os.path.join(base, '%s-k%s.json' % (meth, k)))
                outside, _ = fgpy.points_outside(env, cols)
                with open(os.path.join(base, 'timing-fit-%s-k%s.json' % (meth, k))) as f:
                    t = json.load(f)['solve_time_s']
                with open(os.path.join(base, 'timing-%s-k%s.json' % (meth, k))) as f:
                    wall = json.load(f)['wall_s']
                vols[meth] = env['total_volume']
                rows.append([mesh, meth, int(k), env['total_volume'], outside, t, wall])
            for r in rows[-len(vols):]:
                r.insert(6, r[3] / vols['optimal'] if 'optimal' in vols else float('nan'))
    write = fgpy.write_text_atomic

    # Deterministic table (byte-identical across runs): no times in it.
    out = ['mesh,method,k,total_volume,points_outside,ratio_to_optimal']
    out += ['%s,%s,%d,%.17g,%d,%.4f' % (r[0], r[1], r[2], r[3], r[4], r[6]) for r in rows]
    write(a.csv, '\n'.join(out) + '\n')
    # Times measured side by side in the same run, with the ratio to `optimal` on the same input.
    times = {(r[0], r[2], r[1]): r[5] for r in rows}
    out = ['mesh,method,k,solve_time_s,time_ratio_to_optimal,cluster_and_fit_wall_s']
    for r in rows:
        ref = times.get((r[0], r[2], 'optimal'))
        out.append('%s,%s,%d,%.3f,%.2f,%.3f' % (r[0], r[1], r[2], r[5], r[5] / ref if ref else float('nan'), r[7]))
    write(a.timing_csv, '\n'.join(out) + '\n')

    lines = ['# Envelope comparison (paper Fig. 6)', '',
             'Total volume of the super-ellipsoids (m^3, overlaps counted twice), points of the cloud '
             'outside the envelope (independent check in scripts/fgpy.py), and volume relative to '
             '`optimal`. Paper: sphere 37x, MVSE 1.09x the proposed method. Solve times, measured '
             'in the same run: `timing-envelope-table.csv`.', '',
             '| mesh | K | method | total volume (m^3) | points outside | x optimal |',
             '|---|---|---|---|---|---|']
    for r in rows:
        lines.append('| %s | %d | %s | %.4g | %d | %.3f |' % (r[0], r[2], r[1], r[3], r[4], r[6]))
    lines += ['', '## Ordering', '',
              "The paper's claim (Fig. 6), read literally: optimal <= paper < mvse < sphere. "
              'Per mesh and K, whether it holds, and the measured order (volume / optimal):', '']
    by = {}
    for r in rows:
        by.setdefault((r[0], r[2]), {})[r[1]] = r[3]
    for (mesh, k), v in sorted(by.items()):
        if all(m in v for m in ('optimal', 'paper', 'mvse', 'sphere')):
            ok = v['optimal'] <= v['paper'] < v['mvse'] < v['sphere']
            order = ' < '.join('%s %.3g' % (m, v[m] / v['optimal']) for m in sorted(v, key=lambda m: (v[m], m)))
            lines.append('- %s K=%d: %s (%s)' % (mesh, k, 'holds' if ok else 'does not hold', order))
    write(a.md, '\n'.join(lines) + '\n')


if __name__ == '__main__':
    main()
