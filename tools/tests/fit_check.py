#!/usr/bin/env python3
"""Independent checks of an fg-fit envelope (pure Python, no project code).

fit_check.py ENV.json CLOUD.ply [MESH.stl]
 - every cloud point has sigma <= 0 in the super-ellipsoid of its label (and in the union);
 - every volume equals 8abc Gamma(1+1/2n)^3 / Gamma(1+3/2n), total_volume is their sum;
 - with MESH: vertices, edge midpoints and centroids of every triangle lie in the union.
Prints a summary line; exits 1 on any failure.
"""
import json, math, struct, sys

def read_ply(path):
    data = open(path, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    head = data[:end].decode().splitlines()
    fmt = head[1].split()[1]
    props, n = [], 0
    for line in head:
        w = line.split()
        if w[0] == 'element' and w[1] == 'vertex': n = int(w[2])
        if w[0] == 'property': props.append((w[1], w[2]))
    rows = []
    if fmt == 'ascii':
        body = data[end:].decode().split('\n')
        for i in range(n):
            vals = body[i].split()
            rows.append({p[1]: float(v) for p, v in zip(props, vals)})
    else:
        codes = {'double': 'd', 'float': 'f', 'int': 'i', 'uchar': 'B', 'int32': 'i', 'float64': 'd', 'float32': 'f'}
        f = ('<' if fmt == 'binary_little_endian' else '>') + ''.join(codes[p[0]] for p in props)
        size = struct.calcsize(f)
        for i in range(n):
            vals = struct.unpack_from(f, data, end + i * size)
            rows.append({p[1]: v for p, v in zip(props, vals)})
    return rows

def read_stl(path):
    data = open(path, 'rb').read()
    n = struct.unpack_from('<I', data, 80)[0]
    tris = []
    for i in range(n):
        v = struct.unpack_from('<12f', data, 84 + 50 * i)
        tris.append((v[3:6], v[6:9], v[9:12]))
    return tris

def level(se, p):
    c, R, s, n = se['center'], se['rotation'], se['semi_axes'], se['exponent']
    d = [p[k] - c[k] for k in range(3)]
    tot = 0.0
    for j in range(3):  # q_j = column j of R (rows as written) . d
        q = R[0][j] * d[0] + R[1][j] * d[1] + R[2][j] * d[2]
        tot += abs(q / s[j]) ** (2 * n)
    return tot

def main():
    env = json.load(open(sys.argv[1]))
    cloud = read_ply(sys.argv[2])
    ses = env['superellipsoids']
    bad = 0
    by_label = {se.get('label', k): se for k, se in enumerate(ses)}
    worst = 0.0
    for r in cloud:
        p = (r['x'], r['y'], r['z'])
        se = by_label[int(r['label'])]
        l = level(se, p)
        worst = max(worst, l)
        if l > 1.0: bad += 1
    total = 0.0
    for se in ses:
        a, b, c = se['semi_axes']; n = se['exponent']
        v = 8 * a * b * c * math.gamma(1 + 1 / (2 * n)) ** 3 / math.gamma(1 + 3 / (2 * n))
        if abs(v - se['volume']) > 1e-12 * v: print('volume mismatch', v, se['volume']); bad += 1
        total += se['volume']
    if abs(total - env['total_volume']) > 1e-12 * total: print('total_volume mismatch'); bad += 1
    mesh_out = 0
    if len(sys.argv) > 3:
        for t in read_stl(sys.argv[3]):
            pts = list(t) + [tuple((t[i][k] + t[(i + 1) % 3][k]) / 2 for k in range(3)) for i in range(3)]
            pts.append(tuple(sum(t[i][k] for i in range(3)) / 3 for k in range(3)))
            for p in pts:
                if min(level(se, p) for se in ses) > 1.0: mesh_out += 1
    print(f'points {len(cloud)} outside {bad} worst_level {worst:.12f} mesh_points_outside {mesh_out} '
          f'total_volume {env["total_volume"]:.6e}')
    sys.exit(1 if bad or mesh_out else 0)

main()
