#!/usr/bin/env python3
"""benchmarks.py: the envelope chain's time and volume, side by side in one run (a benchmark: it
prints and writes a table, it never fails on a figure).

  python3 scripts/benchmarks.py [--bin build/bin] [--old-bin DIR] [--repeat 3]
                                [--extra-meshes DIR] [--only GROUPS] [--ks 6,12,24,48]
                                [-o docs/benchmarks.md]
  python3 scripts/benchmarks.py --merge PART.md|PART.log ... -o docs/benchmarks.md
      (groups run as separate processes, e.g. side by side on a loaded machine, each with -o
      PART.md; --merge writes one file: every part's header lines, then every part's tables; a
      run stopped before its end contributes the rows it printed on stdout, saved as PART.log)

Groups (--only, comma-separated; default all):
  n        rotor37_blade, random cloud (fg-sample --points N --seed 1), N = 5k, 20k, 80k, 200k, K 6
  k        rotor37_blade, 20k points, K = 6, 12, 24, 48 (--ks: another list)
  sectors  the bundled sectors as fg-sample's default mesh cloud: rotor37_sector5 K 20,
           hecc_impeller_sector3 K 48
  tight    every bundled single blade at 20k points, K 6, and every *.stl in --extra-meshes
  effort   fg-fit --effort quick | default | thorough on rotor37 20k K 6 and hecc_impeller_sector3 K 48
           (after the alpha search), and --effort quick after fg-cluster --alpha 0
  exponent the default chain (n <= 4) against fg-cluster --max-exponent 16 | fg-fit
           --max-exponent 16 on every bundled single blade at 20k points, the sectors' mesh clouds
           (K 20, 48) and every *.stl in --extra-meshes
  cheaper  what the default chain's pieces buy: the default chain beside chains that leave pieces out
           (the restarts, the re-ranking's second alpha, fg-fit's shifts, the alpha search) on
           every bundled single blade at 20k points K 6, rotor37 at K 24, the sectors' mesh
           clouds (K 20, 48) and every *.stl in --extra-meshes; a summary table gives each chain's
           wall ratio to the mvse chain on rotor37 K 6 and K 24 and hecc_impeller_sector3 K 48,
           the largest over every case, and its volume against the default chain's
  stages   where the default chain's time goes, rotor37 20k K 6, per binary set: the alpha search
           without (--rerank 0) and with its re-ranking, fg-fit on its output with --refine 0
           (the re-ranking's fits reused), --shift 0 (Lloyd rounds only) and the default
Chains (each a two-process pipe, fg-cluster ... --seed 1 | fg-fit ...):
  default   fg-cluster -k K --alpha search | fg-fit                 (the default chain)
  mvse      fg-cluster -k K --alpha 0 | fg-fit --method mvse        (the MVSE baseline chain)
  anchor    fg-cluster -k K --alpha 0 | fg-fit --method mvee        (the outside anchor: a plain
                                                                    minimum-volume ellipsoid per
                                                                    Euclidean cluster, Khachiyan)
  old-default, old-mvse: the same with the binaries of --old-bin (when given).
Within a case every chain runs once per repeat, chains interleaved, so all see the same machine
load; wall and CPU (user + system of both processes and their threads) are medians over the
repeats. Ratios (chain / mvse chain of the same binaries) are of those medians. Tightness = blade
volume (closed mesh, divergence theorem) / total envelope volume; the blade volume of a mesh
that is not closed means nothing, so read tightness on the closed blades.
"""
import argparse
import datetime
import json
import os
import platform
import resource
import statistics
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BLADES = ('rotor37_blade', 'rotor67_blade', 'naca2410_blade', 'naca4412_twisted_blade')


def mesh_volume(path):
    """|signed volume| of a binary STL (sum of the triangles' tetrahedra to the origin), m^3."""
    d = open(path, 'rb').read()
    if d[:5] == b'solid' and b'facet' in d[:400]:
        return float('nan')
    n = struct.unpack('<I', d[80:84])[0]
    v = 0.0
    for i in range(n):
        f = struct.unpack('<12f', d[84 + 50 * i:84 + 50 * i + 48])
        a, b, c = f[3:6], f[6:9], f[9:12]
        v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
    return abs(v)


def timed(cmd):
    """(wall s, CPU s) of a shell command and every process it started."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    subprocess.run(cmd, shell=True, check=True, executable='/bin/bash', cwd=ROOT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t1 = time.monotonic()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return t1 - t0, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def extra_meshes(a):
    """The *.stl files of --extra-meshes, sorted (none without it)."""
    if not a.extra_meshes:
        return []
    return sorted(os.path.join(a.extra_meshes, f) for f in os.listdir(a.extra_meshes) if f.endswith('.stl'))


def every_blade_cases(a, k24=False):
    """(mesh, fg-sample args, cloud tag, case name, K) of groups exponent and cheaper: every bundled
    single blade at 20k points and K 6 (k24: then rotor37_blade at K 24), the sectors' default mesh
    clouds at K 20 and 48, and every *.stl of --extra-meshes at 20k points and K 6."""
    cases = [(os.path.join(ROOT, 'testdata', m + '.stl'), '--points 20000', 't_' + m, m + ' 20k points', 6)
             for m in BLADES + ('cascade3_naca2406',)]
    if k24:
        cases.append((os.path.join(ROOT, 'testdata', 'rotor37_blade.stl'), '--points 20000', 'n20000',
                      'rotor37_blade 20k points', 24))
    cases += [(os.path.join(ROOT, 'testdata', m + '.stl'), '', m, m + ' mesh cloud', k)
              for m, k in (('rotor37_sector5', 20), ('hecc_impeller_sector3', 48))]
    cases += [(m, '--points 20000', 't_' + os.path.basename(m)[:-4], os.path.basename(m)[:-4] + ' 20k points', 6)
              for m in extra_meshes(a)]
    return cases


def chains(binary, old, k, fit_extra=''):
    c = {
        'default': (binary, '--alpha search', fit_extra),
        'mvse': (binary, '--alpha 0', '--method mvse'),
        'anchor': (binary, '--alpha 0', '--method mvee'),
    }
    if old:
        c['old-default'] = (old, '--alpha search', '')
        c['old-mvse'] = (old, '--alpha 0', '--method mvse')
    return c


def run_case(name, cloud, k, chain_set, repeat, tmp, blade_volume):
    """Runs every chain of chain_set on cloud, interleaved; returns one row per chain."""
    times = {c: [] for c in chain_set}
    vols = {}
    for _ in range(repeat):
        for c, (b, cl, fi) in chain_set.items():
            env = os.path.join(tmp, 'env.json')
            cmd = ('set -o pipefail; {b}/fg-cluster {cloud} -k {k} {cl} --seed 1 -q | '
                   '{b}/fg-fit {fi} -q -o {env}').format(b=b, cloud=cloud, k=k, cl=cl, fi=fi, env=env)
            times[c].append(timed(cmd))
            vols[c] = json.load(open(env))['total_volume']
    rows = []
    for c in chain_set:
        wall = statistics.median(t[0] for t in times[c])
        cpu = statistics.median(t[1] for t in times[c])
        rows.append({'case': name, 'k': k, 'chain': c, 'volume': vols[c], 'wall': wall, 'cpu': cpu,
                     'tightness': blade_volume / vols[c] if blade_volume == blade_volume else float('nan')})
    for r in rows:  # ratios to the mvse chain of the same binaries
        base = 'old-mvse' if r['chain'].startswith('old-') else 'mvse'
        b = next((x for x in rows if x['chain'] == base), None)
        if b is None:
            base = next((x['chain'] for x in rows if x['chain'].endswith('default')), None)
            b = next(x for x in rows if x['chain'] == base)
        r['wall_ratio'], r['cpu_ratio'], r['base'] = r['wall'] / b['wall'], r['cpu'] / b['cpu'], base
        a = next((x for x in rows if x['chain'] == 'anchor'), None)
        r['vs_anchor'] = a['volume'] / r['volume'] if a else float('nan')
    for r in rows:
        print('%-34s K %-3d %-12s vol %.4e tight %.4f wall %7.3f cpu %7.3f  / %s wall %5.2f cpu %5.2f  anchor/vol %.3f'
              % (r['case'], k, r['chain'], r['volume'], r['tightness'], r['wall'], r['cpu'], r['base'],
                 r['wall_ratio'], r['cpu_ratio'], r['vs_anchor']), flush=True)
    return rows


def run_stages(binaries, cloud, repeat, tmp):
    """Per-stage wall and CPU medians of the default chain (rotor37 20k, K 6)."""
    steps = [('search, no re-ranking', 'fg-cluster {c} -k 6 --alpha search --rerank 0 --seed 1 -q -o {t}/s0.ply'),
             ('search with re-ranking', 'fg-cluster {c} -k 6 --alpha search --seed 1 -q -o {t}/s.ply'),
             ('fg-fit --refine 0 (re-ranked fit reused)', 'fg-fit {t}/s.ply --refine 0 -q -o {t}/e0.json'),
             ('fg-fit --shift 0 (Lloyd rounds)', 'fg-fit {t}/s.ply --shift 0 -q -o {t}/e1.json'),
             ('fg-fit (Lloyd rounds and shifts)', 'fg-fit {t}/s.ply -q -o {t}/e.json'),
             ('mvse: fg-cluster --alpha 0', 'fg-cluster {c} -k 6 --alpha 0 --seed 1 -q -o {t}/a0.ply'),
             ('mvse: fg-fit --method mvse', 'fg-fit {t}/a0.ply --method mvse -q -o {t}/m.json')]
    rows = []
    for tag, b in binaries:
        t = os.path.join(tmp, 'st_' + tag)
        os.makedirs(t, exist_ok=True)
        got = {n: [] for n, _ in steps}
        for _ in range(repeat):
            for n, cmd in steps:
                got[n].append(timed(b + '/' + cmd.format(c=cloud, t=t)))
        for n, _ in steps:
            rows.append((tag, n, statistics.median(x[0] for x in got[n]), statistics.median(x[1] for x in got[n])))
            print('%-4s %-44s wall %.3f cpu %.3f' % rows[-1], flush=True)
    return '\n'.join(['| binaries | stage | wall s | CPU s |', '|---|---|---|---|'] +
                     ['| %s | %s | %.3f | %.3f |' % r for r in rows])


CHEAPER = (('default', '--alpha search', ''),
           ('restarts 0', '--alpha search --restarts 0', ''),
           ('rerank 1, restarts 0', '--alpha search --rerank 1 --restarts 0', ''),
           ('shift 0', '--alpha search', '--shift 0'),
           ('rerank 1, restarts 0, shift 0', '--alpha search --rerank 1 --restarts 0', '--shift 0'),
           ('effort quick', '--alpha search', '--effort quick'),
           ('rerank 1, restarts 0, effort quick', '--alpha search --rerank 1 --restarts 0', '--effort quick'),
           ('alpha 0', '--alpha 0', ''),
           ('alpha 0, effort quick', '--alpha 0', '--effort quick'))


def cheaper_summary(rows):
    """Per chain of CHEAPER: its wall ratio to the mvse chain on three reference cases (rotor37
    20k at K 6 and K 24, hecc_impeller_sector3 at K 48), the largest over every case,
    and its volume over the default chain's on the same case (largest, smallest, and on how many
    cases it is larger)."""
    named = (('rotor37_blade 20k points', 6), ('rotor37_blade 20k points', 24), ('hecc_impeller_sector3 mesh cloud', 48))
    out = ['| chain | wall / mvse: rotor37 K 6 | rotor37 K 24 | hecc K 48 | largest, every case | '
           'volume / default: largest (case) | smallest | cases larger than default |',
           '|---|---|---|---|---|---|---|---|']
    for name, _, _ in CHEAPER:
        mine = [r for r in rows if r['chain'] == name]
        at = []
        for case, k in named:
            r = next((x for x in mine if x['case'] == case and x['k'] == k), None)
            at.append('%.2f' % r['wall_ratio'] if r else '-')
        ratio = []
        for r in mine:
            d = next(x for x in rows if x['case'] == r['case'] and x['k'] == r['k'] and x['chain'] == 'default')
            ratio.append((r['volume'] / d['volume'], '%s K %d' % (r['case'], r['k'])))
        worst = max(ratio)
        out.append('| %s | %s | %.2f | %.4f (%s) | %.4f | %d of %d |' % (
            name, ' | '.join(at), max(r['wall_ratio'] for r in mine), worst[0], worst[1], min(ratio)[0],
            sum(1 for v, _ in ratio if v > 1.0), len(ratio)))
    return '\n'.join(out)


def table(rows):
    out = ['| case | K | chain | volume m^3 | tightness | wall s | CPU s | wall / base | CPU / base | anchor vol / vol |',
           '|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        t = '%.4f' % r['tightness'] if r['tightness'] == r['tightness'] else '-'
        a = '%.3f' % r['vs_anchor'] if r['vs_anchor'] == r['vs_anchor'] else '-'
        out.append('| %s | %d | %s | %.4e | %s | %.3f | %.3f | %.2f (%s) | %.2f | %s |' % (
            r['case'], r['k'], r['chain'], r['volume'], t, r['wall'], r['cpu'], r['wall_ratio'], r['base'],
            r['cpu_ratio'], a))
    return '\n'.join(out)


def header(args):
    def sh(cmd):
        try:
            return subprocess.run(cmd, shell=True, cwd=ROOT, capture_output=True, text=True).stdout.strip()
        except OSError:
            return '?'
    cpu = sh("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2").strip()
    return '\n'.join([
        '# Benchmarks: the envelope chain against N, K and the sectors',
        '',
        'Generated by `python3 scripts/benchmarks.py %s` (do not edit by hand; re-run it).' % ' '.join(sys.argv[1:]),
        '',
        '- commit: %s%s' % (sh('git rev-parse --short HEAD'), ' (with uncommitted changes)' if sh('git status --porcelain -uno') else ''),
        '- machine: %s, %d cores, %s' % (cpu, os.cpu_count(), platform.platform()),
        '- written: %s UTC; load average then: %s' % (
            datetime.datetime.utcnow().strftime('%Y-%m-%d %H:%M'), ' '.join(open('/proc/loadavg').read().split()[:3])),
        '- repeats: %d per chain, interleaved; wall and CPU are medians; "base" is the mvse chain of the same binaries'
        % args.repeat,
        '',
        'Chains: `default` = `fg-cluster -k K --alpha search | fg-fit`; `mvse` = `fg-cluster --alpha 0 | fg-fit '
        '--method mvse`; `anchor` = `fg-cluster --alpha 0 | fg-fit --method mvee` (a plain minimum-volume '
        'ellipsoid per Euclidean cluster); `old-*`: the same chains with the binaries of `--old-bin`. '
        'Tightness = blade volume / envelope volume (closed meshes only). The machine may be shared: read '
        'the ratios (measured side by side), not the absolute times; CPU time is the steadier of the two.',
        ''])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--bin', default=os.path.join(ROOT, 'build', 'bin'))
    ap.add_argument('--old-bin', default='', help='binaries of another build, run beside (old-* chains)')
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--extra-meshes', default='', help='a folder of further *.stl blades (groups tight, exponent, cheaper)')
    ap.add_argument('--only', default='stages,n,k,sectors,tight,effort,exponent,cheaper')
    ap.add_argument('--ks', default='6,12,24,48', help='the K values of group k, comma-separated')
    ap.add_argument('-o', '--output', default='', help='write the markdown here (e.g. docs/benchmarks.md)')
    ap.add_argument('--merge', nargs='+', default=[], help='merge the markdown of separate runs')
    a = ap.parse_args()
    if a.merge:
        heads, bodies = [], []
        for f in a.merge:
            text = open(f).read()
            if f.endswith('.log'):
                rows, stages = [], []
                for line in text.splitlines():
                    w = line.split()
                    if ' K ' in line and ' vol ' in line:
                        i = w.index('K')
                        j = w.index('vol')
                        num = lambda key, off=1: float(w[w.index(key, j) + off])
                        rows.append({'case': ' '.join(w[:i]), 'k': int(w[i + 1]), 'chain': ' '.join(w[i + 2:j]),
                                     'volume': float(w[j + 1]), 'tightness': num('tight'), 'wall': num('wall'),
                                     'cpu': num('cpu'), 'base': w[w.index('/', j) + 1],
                                     'wall_ratio': float(w[w.index('/', j) + 3]), 'cpu_ratio': float(w[w.index('/', j) + 5]),
                                     'vs_anchor': float(w[-1])})
                    elif ' wall ' in line and ' cpu ' in line:
                        stages.append((w[0], ' '.join(w[1:w.index('wall')]), float(w[w.index('wall') + 1]),
                                       float(w[w.index('cpu') + 1])))
                body = '\n## %s (rows of a run stopped before its end: %s)\n\n' % (
                    os.path.basename(f)[:-4], os.path.basename(f))
                if rows:
                    body += table(rows) + '\n'
                if stages:
                    body += '\n'.join(['| binaries | stage | wall s | CPU s |', '|---|---|---|---|'] +
                                       ['| %s | %s | %.3f | %.3f |' % r for r in stages]) + '\n'
                bodies.append(body)
                continue
            cut = text.index('\n## ')
            heads.append('\n'.join(l for l in text[:cut].splitlines() if l.startswith(('Generated', '- '))))
            bodies.append(text[cut:])
        mds = [f for f in a.merge if f.endswith('.md')]
        first = open(mds[0]).read() if mds else header(a) + '\n## '
        if not mds:
            heads.append('\n'.join(l for l in first.splitlines() if l.startswith(('Generated', '- '))))
        md = (first[:first.index('\n')] + '\n\nMerged from %d runs (`python3 scripts/benchmarks.py --merge ...`), '
              'each table\'s ratios measured side by side within its own run:\n\n' % len(a.merge) + '\n\n'.join(heads) + '\n\n' +
              first[first.index('Chains:'):first.index('\n## ')] + ''.join(bodies))
        with open(a.output + '.tmp', 'w') as f:
            f.write(md)
        os.replace(a.output + '.tmp', a.output)
        return 0
    b, old = os.path.abspath(a.bin), os.path.abspath(a.old_bin) if a.old_bin else ''
    groups = a.only.split(',')
    sections = []
    with tempfile.TemporaryDirectory() as tmp:
        def cloud(mesh, args, tag):
            p = os.path.join(tmp, tag + '.ply')
            if not os.path.exists(p):
                subprocess.run('{b}/fg-sample {m} {a} --seed 1 -q -o {p}'.format(b=b, m=mesh, a=args, p=p),
                               shell=True, check=True, cwd=ROOT)
            return p
        r37 = os.path.join(ROOT, 'testdata', 'rotor37_blade.stl')
        if 'n' in groups:
            rows = []
            for n in (5000, 20000, 80000, 200000):
                rows += run_case('rotor37_blade %dk points' % (n // 1000), cloud(r37, '--points %d' % n, 'n%d' % n),
                                 6, chains(b, old, 6), a.repeat, tmp, mesh_volume(r37))
            sections.append(('Time and volume against N (rotor37_blade, K 6)', rows))
        if 'k' in groups:
            rows = []
            for k in (int(x) for x in a.ks.split(',')):
                rows += run_case('rotor37_blade 20k points', cloud(r37, '--points 20000', 'n20000'), k,
                                 chains(b, old, k), a.repeat, tmp, mesh_volume(r37))
            sections.append(('Time and volume against K (rotor37_blade, 20k points)', rows))
        if 'sectors' in groups:
            rows = []
            for m, k in (('rotor37_sector5', 20), ('hecc_impeller_sector3', 48)):
                mesh = os.path.join(ROOT, 'testdata', m + '.stl')
                rows += run_case(m + ' mesh cloud', cloud(mesh, '', m), k, chains(b, old, k), a.repeat, tmp,
                                 mesh_volume(mesh))
            sections.append(('The bundled sectors (fg-sample default mesh cloud)', rows))
        if 'tight' in groups:
            rows = []
            meshes = [os.path.join(ROOT, 'testdata', m + '.stl') for m in BLADES] + extra_meshes(a)
            for mesh in meshes:
                tag = os.path.basename(mesh)[:-4]
                rows += run_case(tag + ' 20k points', cloud(mesh, '--points 20000', 't_' + tag), 6,
                                 chains(b, old, 6), a.repeat, tmp, mesh_volume(mesh))
            sections.append(('Tightness at K 6 on 20k points (bundled blades%s)' % (
                ' and ' + ', '.join(os.path.basename(m)[:-4] for m in meshes[len(BLADES):]) if a.extra_meshes else ''),
                rows))
        if 'effort' in groups:
            rows = []
            hecc = os.path.join(ROOT, 'testdata', 'hecc_impeller_sector3.stl')
            for name, c, k, v in (('rotor37_blade 20k points', cloud(r37, '--points 20000', 'n20000'), 6, mesh_volume(r37)),
                                  ('hecc_impeller_sector3 mesh cloud', cloud(hecc, '', 'hecc_impeller_sector3'), 48,
                                   mesh_volume(hecc))):
                cs = {'mvse': (b, '--alpha 0', '--method mvse')}
                for e in ('quick', 'default', 'thorough'):
                    cs['effort ' + e] = (b, '--alpha search', '--effort ' + e)
                cs['alpha 0, effort quick'] = (b, '--alpha 0', '--effort quick')
                rows += run_case(name, c, k, cs, a.repeat, tmp, v)
            sections.append(('fg-fit --effort: volume against time', rows))
        if 'exponent' in groups:
            rows = []
            for mesh, args, tag, name, k in every_blade_cases(a):
                cs = {'mvse': (b, '--alpha 0', '--method mvse'), 'anchor': (b, '--alpha 0', '--method mvee'),
                      'default': (b, '--alpha search', ''),
                      'n <= 16': (b, '--alpha search --max-exponent 16', '--max-exponent 16')}
                rows += run_case(name, cloud(mesh, args, tag), k, cs, a.repeat, tmp, mesh_volume(mesh))
            sections.append(('The exponent\'s upper bound: --max-exponent 16 against the default 4', rows))
        if 'cheaper' in groups:
            rows = []
            for mesh, args, tag, name, k in every_blade_cases(a, k24=True):
                cs = {'mvse': (b, '--alpha 0', '--method mvse')}
                cs.update((n, (b, cl, fi)) for n, cl, fi in CHEAPER)
                rows += run_case(name, cloud(mesh, args, tag), k, cs, a.repeat, tmp, mesh_volume(mesh))
            sections.append(('What the default chain\'s pieces buy: chains that leave some out', rows))
            sections.append(('What the default chain\'s pieces buy: summary over those cases', cheaper_summary(rows)))
        stages = ''
        if 'stages' in groups:
            bins = [('new', b)] + ([('old', old)] if old else [])
            stages = run_stages(bins, cloud(r37, '--points 20000', 'n20000'), a.repeat, tmp)
    md = header(a) + '\n'.join('\n## %s\n\n%s\n' % (t, r if isinstance(r, str) else table(r)) for t, r in sections)
    if stages:
        md += '\n## Where the default chain\'s time goes (rotor37_blade, 20k points, K 6)\n\n' + stages + '\n'

    if a.output:
        tmpf = a.output + '.tmp'
        with open(tmpf, 'w') as f:
            f.write(md)
        os.replace(tmpf, a.output)
    else:
        print(md)
    return 0


if __name__ == '__main__':
    sys.exit(main())
