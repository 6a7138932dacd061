#!/usr/bin/env python3
"""filter_table.py: the simulation-2 table (paper Fig. 7) from the runs of pipelines/filter-table.mk.

Everything in the main table is recomputed here from the safe trajectories as written, with the
independent sigma of scripts/fgpy.py: detour length (max over t of |p_safe(t) - p_ref(t)|, how
the paper's Fig. 7(c) reports it), RMS error, extra path length, the minimum sigma over all
super-ellipsoids of the envelope, and whether it agrees with the h_min column fg-filter wrote.
QP solve times (from fg-filter's --timing files timing-METHOD.json) go to a separate timing CSV. Paper: detour
0.057 m (FG-HOCBF), 0.094 m (APF), 0.134 m (HOCBF).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fgpy  # noqa: E402


def path_length(xs, ys, zs):
    return sum(math.dist((xs[i - 1], ys[i - 1], zs[i - 1]), (xs[i], ys[i], zs[i])) for i in range(1, len(xs)))


PANDA = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'testdata', 'franka', 'panda.json')


LIMITS = ['q', 'dq', 'ddq', 'jerk', 'tau', 'dtau']


def limit_ratios(c):
    """Worst ratio to each Panda limit (panda.md section 3) by finite differences of the written
    q, dq, tau columns, independent of fg-filter's own figures: q as |q - mid| / half range,
    dq (column and dq from q), ddq and jerk from dq, tau, dtau/dt (the last row repeats the one
    before it, so it is not a new command). None when the run has no joint columns."""
    if 'q1' not in c:
        return None
    lim = json.load(open(PANDA))['limits']
    t = c['t']
    n = len(t)
    r = {'q': 0.0, 'dq': 0.0, 'ddq': 0.0, 'jerk': 0.0, 'tau': 0.0, 'dtau': 0.0}
    for j in range(7):
        q, dq, tau = c['q%d' % (j + 1)], c['dq%d' % (j + 1)], c['tau%d' % (j + 1)]
        mid = 0.5 * (lim['q_max'][j] + lim['q_min'][j])
        half = 0.5 * (lim['q_max'][j] - lim['q_min'][j])
        r['q'] = max(r['q'], max(abs(v - mid) / half for v in q))
        r['dq'] = max(r['dq'], max(abs(v) for v in dq) / lim['qdot_max'][j])
        r['tau'] = max(r['tau'], max(abs(v) for v in tau) / lim['tau_max'][j])
        ddq_prev = 0.0
        for k in range(n - 1):
            h = t[k + 1] - t[k]
            r['dq'] = max(r['dq'], abs(q[k + 1] - q[k]) / h / lim['qdot_max'][j])
            ddq = (dq[k + 1] - dq[k]) / h
            r['ddq'] = max(r['ddq'], abs(ddq) / lim['qddot_max'][j])
            r['jerk'] = max(r['jerk'], abs(ddq - ddq_prev) / h / lim['qdddot_max'][j])
            ddq_prev = ddq
            if k + 2 < n:
                r['dtau'] = max(r['dtau'], abs(tau[k + 1] - tau[k]) / h / lim['taudot_max'][j])
    return r


def lateral(c):
    """Peak lateral deviation and its reversals (the report's smoothness), recomputed: e = p - p_ref
    less its part along the reference velocity (central differences of the xr, yr, zr columns);
    a reversal = its direction turning by more than 90 degrees from the last counted one, over
    the samples with at least 5 mm of it (safety/metrics.hpp's rule)."""
    x, y, z, xr, yr, zr = c['x'], c['y'], c['z'], c['xr'], c['yr'], c['zr']
    n = len(x)
    peak, rev, side = 0.0, 0, None
    for i in range(n):
        a, b = max(0, i - 1), min(n - 1, i + 1)
        v = (xr[b] - xr[a], yr[b] - yr[a], zr[b] - zr[a])
        e = [x[i] - xr[i], y[i] - yr[i], z[i] - zr[i]]
        vn = math.sqrt(sum(t * t for t in v))
        if vn > 1e-12:
            u = [t / vn for t in v]
            d = sum(e[k] * u[k] for k in range(3))
            e = [e[k] - d * u[k] for k in range(3)]
        l = math.sqrt(sum(t * t for t in e))
        peak = max(peak, l)
        if l >= 0.005:
            u = [t / l for t in e]
            if side is None:
                side = u
            elif sum(u[k] * side[k] for k in range(3)) < 0:
                rev, side = rev + 1, u
    return peak, rev


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--dir', required=True)
    ap.add_argument('--methods', required=True)
    ap.add_argument('--csv', required=True)
    ap.add_argument('--md', required=True)
    ap.add_argument('--timing-csv', required=True)
    ap.add_argument('--robot', default='franka', help='robot model the runs used (for the title)')
    a = ap.parse_args()
    env = fgpy.read_envelope(os.path.join(a.dir, 'envelope.json'))
    ses = env['superellipsoids']
    rows, trows = [], []
    for m in a.methods.split():
        c = fgpy.read_csv(os.path.join(a.dir, 'safe-%s.csv' % m))
        x, y, z, xr, yr, zr = c['x'], c['y'], c['z'], c['xr'], c['yr'], c['zr']
        err = [math.dist((x[i], y[i], z[i]), (xr[i], yr[i], zr[i])) for i in range(len(x))]
        sig = [min(fgpy.sigma(se, (x[i], y[i], z[i])) for se in ses) for i in range(len(x))]
        smin = min(sig)
        agree = max(abs(s - h) for s, h in zip(sig, c['h_min']))
        extra = path_length(x, y, z) - path_length(xr, yr, zr)
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        # fg-filter's own verdict (report-METHOD.json) also covers joint limits and the sigma
        # between samples; the column before it is sigma at the samples only, recomputed here.
        with open(os.path.join(a.dir, 'report-%s.json' % m)) as f:
            rep_safe = json.load(f).get('safe')
        body_min = min(c['h_body_min']) if 'h_body_min' in c else float('nan')
        lr = limit_ratios(c)
        ratios = [lr[k] for k in LIMITS] if lr else [float('nan')] * len(LIMITS)
        lat, rev = lateral(c)
        goal = math.dist((x[-1], y[-1], z[-1]), (xr[-1], yr[-1], zr[-1])) <= 0.01
        rows.append([m, max(err), rms, extra, smin, body_min] + ratios +
                    [agree, 'yes' if smin >= 0 else 'NO', 'yes' if rep_safe is True else 'NO',
                     lat, rev, 'yes' if goal else 'NO'])
        with open(os.path.join(a.dir, 'timing-%s.json' % m)) as f:
            tm = json.load(f)
        trows.append([m, tm['qp_median_us'], tm['qp_p99_us'], tm['qp_max_us'], tm['step_median_us'], tm['realtime_factor'],
                      tm.get('realtime_factor_cpu', float('nan'))])

    write = fgpy.write_text_atomic

    out = ['method,detour_m,rms_error_m,extra_path_m,min_sigma,min_sigma_bodies,' +
           ','.join('max_%s_ratio' % k for k in LIMITS) + ',h_min_max_abs_diff,safe,fg_filter_safe,' +
           'peak_lateral_m,lateral_reversals,goal_reached']
    out += ['%s,%.6f,%.6f,%.6f,%.6g,%.6g,' % tuple(r[:6]) + ','.join('%.4f' % v for v in r[6:12]) +
            ',%.3g,%s,%s,%.6f,%d,%s' % tuple(r[12:]) for r in rows]
    write(a.csv, '\n'.join(out) + '\n')
    out = ['method,qp_median_us,qp_p99_us,qp_max_us,step_median_us,realtime_factor,realtime_factor_cpu']
    out += ['%s,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f' % tuple(r) for r in trows]
    write(a.timing_csv, '\n'.join(out) + '\n')
    robot = 'the simulated Franka' if a.robot == 'franka' else 'the %s robot' % a.robot
    L = ['# Simulation 2: %s on %s (paper Fig. 7)' % (', '.join(m.upper() for m in a.methods.split()), robot), '',
         'Recomputed from the written trajectories (scripts/fgpy.py): detour = max |p_safe - p_ref| '
         '(the paper\'s Fig. 7(c) measure; paper: FG-HOCBF 0.057 m, APF 0.094 m, HOCBF 0.134 m), RMS '
         'tracking error, extra path length, minimum sigma over the envelope (negative = inside), '
         'the smallest sigma over every body part (the h_body_min column: shaft, links 1-7), the worst '
         'ratio to each Panda joint limit by finite differences of the written q, dq, tau columns '
         '(q: |q - mid| / half range; <= 1 is within), '
         'the largest difference to the h_min column fg-filter wrote, safe = min sigma >= 0 at the samples, '
         'and fg-filter\'s own verdict (also sigma between samples and the joint limits); smoothness: '
         'the peak lateral deviation (the part of p - p_ref across the reference velocity) and its '
         'reversals (its direction turning by more than 90 degrees, samples with >= 5 mm of it); goal = '
         'the last tip position within 0.01 m of the last reference point. fg-hocbf = the planned guidance '
         '(the default), fg-hocbf-paper = eqs. 15-19 as the paper gives them. QP times: '
         '`timing-filter-table.csv`.', '',
         '| method | detour (m) | RMS error (m) | extra path (m) | min sigma | min sigma, bodies | ' +
         ' | '.join('%s / limit' % k for k in LIMITS) + ' | h_min agrees to | safe | fg-filter: safe | '
         'peak lateral (m) | reversals | goal |',
         '|' + '---|' * (12 + len(LIMITS))]
    L += ['| %s | %.4f | %.4f | %.4f | %.4g | %.4g | ' % tuple(r[:6]) + ' | '.join('%.3f' % v for v in r[6:12]) +
          ' | %.2g | %s | %s | %.4f | %d | %s |' % tuple(r[12:]) for r in rows]
    write(a.md, '\n'.join(L) + '\n')


if __name__ == '__main__':
    main()
