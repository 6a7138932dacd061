#!/usr/bin/env python3
"""regress.py: the CI gate on envelope volume, coverage and time.

  regress.py check  [--baseline F] [--bin DIR]   run the gate; exit 1 on a regression
  regress.py update [--baseline F] [--bin DIR]   measure and rewrite the baseline (when a change
                                                 is meant to move it; commit the new file)

For every (mesh, method) in the baseline, the default chain runs (fg-sample | fg-cluster -k K
--alpha search --method M (or the case's fixed alpha) | fg-fit --method M, seed 1) and fg-verify
measures union volume and coverage.
It fails when coverage < 1.0, or total volume grows more than 0.5% over the baseline, or the
chain's CPU time (user + system, every process of the pipe and their threads), as a ratio to a
reference computation's CPU time in the same run on the same machine, grows above 2x the
baseline's ratio. Absolute times are never compared. Each chain is timed against the next
simpler one (the case's "reference"), so that reference and chain share most of their work
and machine kinds move the ratio little:
  mvse-chain    (the optimal and paper fits) the MVSE baseline chain on the same cloud and K
                (fg-sample ... | fg-cluster -k K --alpha 0 | fg-fit --method mvse); the ratio is
                also what a user weighs, the fit's cost in multiples of the plain one;
  sphere-chain  (the mvse baseline) the same chain with --method sphere: k-means, reading and
                writing are shared, the ratio is the MVSE fit's;
  sample-5M     (the sphere baseline) fg-sample of 5,000,000 random points from the same mesh
                (a 300,000-point one takes about 0.03 s, mostly process start-up).
Each reference is timed once per mesh (and K) and repetition, interleaved with the chains;
minima of --repeat runs. CPU time, not wall time: the gate runs beside other tests (ctest -j2),
which take the chain's second core and would double its wall time without any change of ours.
`--inflate S` scales every semi-axis of the fitted envelope by S before measuring, and `--burden
S` multiplies every chain's measured CPU time by S (used by the tests that show a looser or a
slower chain fails).
"""
import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_BASELINE = os.path.join(ROOT, 'testdata', 'regression', 'baseline.json')
# The gate runs the default chain on the mesh cloud (fg-sample --mesh-vertices; every triangle
# enclosed exactly) with triangles split to 4 mm instead of the main job's 2 mm so that CI stays
# fast: every bundled mesh with the optimal fit, and both real blades with every method (the
# baselines sphere and mvse on Euclidean k-means, alpha = 0, as in the Fig. 6 table).
_MESH = '--mesh-vertices --max-edge 0.004'
DEFAULT_CASES = (
    [{'mesh': 'testdata/%s.stl' % m, 'method': meth, 'k': 6, 'sample_args': _MESH}
     for m in ('rotor37_blade', 'rotor67_blade') for meth in ('optimal', 'paper')] +
    [{'mesh': 'testdata/%s.stl' % m, 'method': meth, 'k': 6, 'sample_args': _MESH, 'alpha': 0}
     for m in ('rotor37_blade', 'rotor67_blade') for meth in ('mvse', 'sphere')] +
    [{'mesh': 'testdata/%s.stl' % m, 'method': 'optimal', 'k': k, 'sample_args': _MESH}
     for m, k in (('naca2410_blade', 6), ('naca4412_twisted_blade', 6), ('cascade3_naca2406', 6),
                  ('rotor37_sector5', 20), ('hecc_impeller_sector3', 48))])
VOLUME_TOLERANCE = 1.005
TIME_TOLERANCE = 2.0


def run(cmd, **kw):
    return subprocess.run(cmd, shell=True, check=True, cwd=ROOT, executable='/bin/bash', **kw)


def timed(cmd):
    """CPU seconds (user + system) of cmd and every process it started (waited-for children)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    run(cmd, stdout=subprocess.DEVNULL)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def chain_command(case, bindir, env):
    alpha = '--alpha %r' % case['alpha'] if 'alpha' in case else '--alpha search --method %s' % case['method']
    return ('set -o pipefail; {b}/fg-sample {m} {sa} --seed 1 -q | {b}/fg-cluster -k {k} {al} '
            '--seed 1 -q | {b}/fg-fit --method {meth} -q -o {e}').format(
                b=bindir, m=case['mesh'], sa=case.get('sample_args', ''), k=case['k'], al=alpha,
                meth=case['method'], e=env)


REFERENCES = {'optimal': 'mvse-chain', 'paper': 'mvse-chain', 'mvse': 'sphere-chain', 'sphere': 'sample-5M'}


def reference_kind(case):
    return case.get('reference', REFERENCES[case['method']])


def reference_command(case, bindir):
    kind = reference_kind(case)
    if kind in ('mvse-chain', 'sphere-chain'):
        return ('set -o pipefail; {b}/fg-sample {m} {sa} --seed 1 -q | {b}/fg-cluster -k {k} --alpha 0 '
                '--seed 1 -q | {b}/fg-fit --method {f} -q -o /dev/null').format(
                    b=bindir, m=case['mesh'], sa=case.get('sample_args', ''), k=case['k'], f=kind.split('-')[0])
    if kind != 'sample-5M':
        raise SystemExit('regress: unknown reference %r' % kind)
    return '{b}/fg-sample {m} --points 5000000 --seed 1 -q'.format(b=bindir, m=case['mesh'])


def time_mesh(cases, envs, bindir, repeat, time_gate):
    """CPU times of each case's reference and chain (cases of one mesh), interleaved: each
    repetition times every distinct reference once, then every chain, so all see the same
    machine load. The chains write their envelopes to envs. Returns [(reference times, chain
    times)] per case."""
    refs = [reference_command(c, bindir) for c in cases]
    ref_t = {r: [] for r in refs}  # each distinct reference once
    chain_t = [[] for _ in cases]
    for _ in range(repeat if time_gate else 0):
        for r in ref_t:
            ref_t[r].append(timed(r))
        for i, c in enumerate(cases):
            chain_t[i].append(timed(chain_command(c, bindir, envs[i])))
    return [(ref_t[r], t) for r, t in zip(refs, chain_t)]


def measure(case, bindir, inflate, burden, tmp, env, ref_t, chain_t):
    """Volume and coverage of the case's envelope (env; the chain runs here when it was not
    timed) and its time ratio."""
    mesh, method, k = case['mesh'], case['method'], case['k']
    sample_args = case.get('sample_args', '')
    report = os.path.join(tmp, 'verify.json')
    if not chain_t:
        run(chain_command(case, bindir, env), stdout=subprocess.DEVNULL)
    if inflate != 1.0:
        with open(env) as f:
            e = json.load(f)
        for se in e['superellipsoids']:
            se['semi_axes'] = [s * inflate for s in se['semi_axes']]
        sys.path.insert(0, os.path.join(ROOT, 'scripts'))
        import fgpy
        for se in e['superellipsoids']:
            se['volume'] = fgpy.volume(se)
        e['total_volume'] = sum(se['volume'] for se in e['superellipsoids'])
        with open(env, 'w') as f:
            json.dump(e, f)
    rc = subprocess.run('{b}/fg-verify --mesh {m} --envelope {e} -q -r {r}'.format(
        b=bindir, m=mesh, e=env, r=report), shell=True, cwd=ROOT).returncode
    if rc not in (0, 1):
        raise SystemExit('regress: fg-verify failed on %s (exit %d)' % (mesh, rc))
    with open(env) as f:
        e = json.load(f)
    with open(report) as f:
        v = json.load(f)
    r = {
        'mesh': mesh, 'method': method, 'k': k, 'sample_args': sample_args,
        'total_volume': e['total_volume'],
        'union_volume': v['volume']['union_volume'],
        'coverage': v['coverage']['covered_fraction'],
        # Minima: interference from other processes only ever adds time, so the fastest of the
        # interleaved runs is the least disturbed estimate of each.
        'time_ratio': burden * min(chain_t) / min(ref_t) if ref_t else float('nan'),
        'reference': reference_kind(case),
    }
    if 'alpha' in case:
        r['alpha'] = case['alpha']
    return r


def compare(base, cur):
    """Returns the list of failures of cur against base (both dicts of one case)."""
    fails = []
    name = '%s %s K=%d' % (cur['mesh'], cur['method'], cur['k'])
    if cur['coverage'] < 1.0:
        fails.append('%s: coverage %.6f < 1.0' % (name, cur['coverage']))
    if cur['total_volume'] > base['total_volume'] * VOLUME_TOLERANCE:
        fails.append('%s: total volume %.6g m^3 is %.2f%% over the baseline %.6g (limit 0.5%%)' % (
            name, cur['total_volume'], 100 * (cur['total_volume'] / base['total_volume'] - 1),
            base['total_volume']))
    if not math.isnan(cur['time_ratio']) and cur['time_ratio'] > base['time_ratio'] * TIME_TOLERANCE:
        fails.append('%s: time ratio to the reference (%s) %.3f is over 2x the baseline %.3f' % (
            name, cur['reference'], cur['time_ratio'], base['time_ratio']))
    return fails


def main():
    ap = argparse.ArgumentParser(description='envelope volume/coverage/time regression gate')
    ap.add_argument('action', choices=['check', 'update'])
    ap.add_argument('--baseline', default=DEFAULT_BASELINE)
    ap.add_argument('--bin', default=os.path.join(ROOT, 'build', 'bin'))
    ap.add_argument('--inflate', type=float, default=1.0, help=argparse.SUPPRESS)
    ap.add_argument('--burden', type=float, default=1.0, help=argparse.SUPPRESS)
    ap.add_argument('--repeat', type=int, default=3, help='timed repetitions (minimum), default 3')
    ap.add_argument('--cases', type=int, default=0, help='check only the first CASES cases (0: all)')
    ap.add_argument('--no-time', action='store_true',
                    help='check: volumes and coverage only, no time ratio (sanitizer builds)')
    a = ap.parse_args()
    if a.no_time and a.action == 'update':
        ap.error('--no-time: the baseline needs the time ratios')
    if a.action == 'update' and (a.inflate != 1.0 or a.burden != 1.0):
        ap.error('update: --inflate and --burden are for showing that check can fail')
    cases = DEFAULT_CASES
    if a.action == 'check':
        with open(a.baseline) as f:
            cases = json.load(f)['cases']
        for c in cases:  # a baseline written before the mvse-chain reference has only fg-sample's
            c.setdefault('reference', 'sample-5M')
        if a.cases > 0:
            cases = cases[:a.cases]
    with tempfile.TemporaryDirectory() as tmp:
        envs = [os.path.join(tmp, 'env%d.json' % i) for i in range(len(cases))]
        times = [None] * len(cases)
        for mesh in dict.fromkeys(c['mesh'] for c in cases):  # references and chains per mesh
            idx = [i for i, c in enumerate(cases) if c['mesh'] == mesh]
            per_case = time_mesh([cases[i] for i in idx], [envs[i] for i in idx], a.bin, a.repeat, not a.no_time)
            for i, t in zip(idx, per_case):
                times[i] = t
        results = [measure(c, a.bin, a.inflate, a.burden, tmp, e, *t) for c, e, t in zip(cases, envs, times)]
    if a.action == 'update':
        tmpf = a.baseline + '.tmp'
        with open(tmpf, 'w') as f:
            json.dump({'note': 'refresh with: python3 scripts/regress.py update', 'cases': results}, f, indent=2)
            f.write('\n')
        os.replace(tmpf, a.baseline)
        print('regress: baseline written: %s (%d cases)' % (a.baseline, len(results)))
        return 0
    fails = []
    for base, cur in zip(cases, results):
        fails += compare(base, cur)
        print('regress: %s %s K=%d volume %.6g (baseline %.6g) coverage %.6f time ratio to %s %.3f (baseline %.3f)' % (
            cur['mesh'], cur['method'], cur['k'], cur['total_volume'], base['total_volume'],
            cur['coverage'], cur['reference'], cur['time_ratio'], base['time_ratio']))
    for f in fails:
        print('regress: FAIL ' + f)
    print('regress: %d passed, %d failed' % (len(cases) - len({f.split(':')[0] for f in fails}),
                                             len({f.split(':')[0] for f in fails})))
    return 1 if fails else 0


if __name__ == '__main__':
    sys.exit(main())
