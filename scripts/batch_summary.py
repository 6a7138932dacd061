#!/usr/bin/env python3
"""batch_summary.py BATCH_DIR: one CSV line per mesh job folder (envelope.json, verify.json,
timing.json as written by pipelines/envelope_one.sh): mesh, K, alpha, total and union volume,
coverage, minimum clearance between blades, wall time. Missing figures are left empty, and a
job that failed is listed with status 'failed', never silently dropped."""
import json
import os
import sys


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
    return '' if v is None else ('%.17g' % v if isinstance(v, float) else str(v))


def main():
    root = sys.argv[1]
    print('mesh,status,k,alpha,total_volume,union_volume,coverage,min_clearance,wall_s')
    for name in sorted(os.listdir(root)):
        d = os.path.join(root, name)
        if not os.path.isdir(d):
            continue
        env = load(os.path.join(d, 'envelope.json'))
        ver = load(os.path.join(d, 'verify.json'))
        tim = load(os.path.join(d, 'timing.json'))
        cov = get(ver, 'coverage', 'area_fraction')
        status = 'failed' if env is None or ver is None else ('ok' if cov == 1.0 else 'uncovered')
        row = [name, status, get(tim, 'k'), get(env, 'alpha'), get(env, 'total_volume'),
               get(ver, 'volume', 'union_volume'), cov, get(ver, 'clearance', 'min_clearance'),
               get(tim, 'wall_s')]
        print(','.join(fmt(v) for v in row))


if __name__ == '__main__':
    main()
