#!/usr/bin/env python3
"""batch_summary.py BATCH_DIR [--timing-csv FILE]: one CSV line per mesh job folder (as written by
pipelines/envelope_one.sh: envelope.json, verify.json, timing.json) on stdout: mesh, status, K,
alpha, total and union volume, coverage, minimum clearance between blades. This CSV holds no
times, so it is byte-identical across runs; the times (wall, fg-fit solve, fg-verify) go to the
--timing-csv file. Missing figures are left empty, and a job that failed is listed with status
'failed', never silently dropped; meshes not fully covered are listed 'uncovered' and named on
stderr."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fgpy  # noqa: E402


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def get(d, *keys):
    for k in keys:
        if d is None:
            return None
        d = d.get(k) if isinstance(d, dict) else None
    return d


def fmt(v):
    if v is None:
        return ''
    if isinstance(v, bool):
        return 'true' if v else 'false'
    return repr(v) if isinstance(v, float) else str(v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('dir')
    ap.add_argument('--timing-csv')
    a = ap.parse_args()
    rows = ['mesh,status,k,alpha,total_volume,union_volume,coverage,min_clearance']
    times = ['mesh,wall_s,fit_solve_s,verify_s']
    bad = []
    for name in sorted(os.listdir(a.dir)):
        d = os.path.join(a.dir, name)
        if not os.path.isdir(d):
            continue
        env = load(os.path.join(d, 'envelope.json'))
        ver = load(os.path.join(d, 'verify.json'))
        tim = load(os.path.join(d, 'timing.json'))
        cov = get(ver, 'coverage', 'covered_fraction')
        if env is None or ver is None:
            status = 'failed'
        else:
            status = 'ok' if get(ver, 'coverage', 'complete') is True else 'uncovered'
        if status != 'ok':
            bad.append('%s (%s)' % (name, status))
        k = len(env['superellipsoids']) if env else None
        row = [name, status, k, get(env, 'alpha'), get(env, 'total_volume'),
               get(ver, 'volume', 'union_volume'), cov, get(ver, 'free_space', 'min_clearance')]
        rows.append(','.join(fmt(v) for v in row))
        times.append(','.join(fmt(v) for v in [name, get(tim, 'wall_s'), get(tim, 'fit_solve_s'), get(tim, 'verify_s')]))
    sys.stdout.write('\n'.join(rows) + '\n')
    if a.timing_csv:
        fgpy.write_text_atomic(a.timing_csv, '\n'.join(times) + '\n')
    if bad:
        sys.stderr.write('warning: %s: not every mesh is covered: %s\n' % (a.dir, ', '.join(bad)))


if __name__ == '__main__':
    main()
