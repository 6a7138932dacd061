#!/usr/bin/env python3
"""Independent checks of an fg-fit envelope (pure Python, no project code).

fit_check.py ENV.json CLOUD.ply [MESH.stl]
 - union: every cloud point has sigma <= 0 in SOME super-ellipsoid of the envelope;
 - faces (a mesh cloud's PLY faces): every triangle has its three vertices at sigma <= 0 in one
   common super-ellipsoid (convex, so it holds the whole triangle);
 - labels: the records' labels are exactly the cloud's labels, one record each; and, when the
   envelope was not refined (no refine_moves, or 0: fg-fit --refine moves points and triangles
   to the super-ellipsoid that holds them deepest), every point is inside its own label's one;
 - every volume equals 8abc Gamma(1+1/2n)^3 / Gamma(1+3/2n), total_volume is their sum;
 - with MESH: vertices, edge midpoints and centroids of every triangle lie in the union.
Prints a summary line; exits 1 on any failure.
"""
import json, math, struct, sys

def read_ply(path):
    """Vertex rows (dicts) and faces (index triples) of a PLY in any of the three encodings."""
    data = open(path, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    head = data[:end].decode().splitlines()
    fmt = head[1].split()[1]
    props, n, nf, face_list, elem = [], 0, 0, None, None
    for line in head:
        w = line.split()
        if w[0] == 'element':
            elem = w[1]
            if elem == 'vertex': n = int(w[2])
            if elem == 'face': nf = int(w[2])
        if w[0] == 'property' and elem == 'vertex': props.append((w[1], w[2]))
        if w[0] == 'property' and elem == 'face' and w[1] == 'list': face_list = (w[2], w[3])
    rows, faces = [], []
    if fmt == 'ascii':
        body = data[end:].decode().split('\n')
        for i in range(n):
            rows.append({p[1]: float(v) for p, v in zip(props, body[i].split())})
        for i in range(nf):
            w = [int(x) for x in body[n + i].split()]
            faces.append(tuple(w[1:1 + w[0]]))
        return rows, faces
    codes = {'double': 'd', 'float': 'f', 'int': 'i', 'uchar': 'B', 'int32': 'i', 'uint8': 'B', 'float64': 'd',
             'float32': 'f', 'uint': 'I', 'uint32': 'I'}
    e = '<' if fmt == 'binary_little_endian' else '>'
    f = e + ''.join(codes[p[0]] for p in props)
    size = struct.calcsize(f)
    for i in range(n):
        rows.append({p[1]: v for p, v in zip(props, struct.unpack_from(f, data, end + i * size))})
    off = end + n * size
    if nf:
        cf, idx = e + codes[face_list[0]], codes[face_list[1]]
        for i in range(nf):
            k = struct.unpack_from(cf, data, off)[0]
            off += struct.calcsize(cf)
            faces.append(struct.unpack_from(e + idx * k, data, off))
            off += struct.calcsize(e + idx * k)
    return rows, faces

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

def check_volumes(env):
    bad, total = 0, 0.0
    for se in env['superellipsoids']:
        a, b, c = se['semi_axes']; n = se['exponent']
        v = 8 * a * b * c * math.gamma(1 + 1 / (2 * n)) ** 3 / math.gamma(1 + 3 / (2 * n))
        if abs(v - se['volume']) > 1e-12 * v: print('volume mismatch', v, se['volume']); bad += 1
        total += se['volume']
    if abs(total - env['total_volume']) > 1e-12 * total: print('total_volume mismatch'); bad += 1
    return bad

def main():
    env = json.load(open(sys.argv[1]))
    cloud, faces = read_ply(sys.argv[2])
    ses = env['superellipsoids']
    refined = env.get('refine_moves', 0) > 0
    by_label = {se.get('label', k): se for k, se in enumerate(ses)}
    labels = {int(r['label']) for r in cloud}
    bad = 0
    if len(by_label) != len(ses) or set(by_label) != labels:
        print('labels: records', sorted(by_label), 'cloud', sorted(labels)); bad += 1
    P = [(r['x'], r['y'], r['z']) for r in cloud]
    worst, own_out = 0.0, 0
    for r, p in zip(cloud, P):
        l = min(level(se, p) for se in ses)
        worst = max(worst, l)
        if l > 1.0: bad += 1
        if not refined and int(r['label']) in by_label and level(by_label[int(r['label'])], p) > 1.0: own_out += 1
    faces_out = sum(1 for f in faces if not any(all(level(se, P[v]) <= 1.0 for v in f) for se in ses))
    bad += check_volumes(env)
    mesh_out = 0
    if len(sys.argv) > 3:
        for t in read_stl(sys.argv[3]):
            pts = list(t) + [tuple((t[i][k] + t[(i + 1) % 3][k]) / 2 for k in range(3)) for i in range(3)]
            pts.append(tuple(sum(t[i][k] for i in range(3)) / 3 for k in range(3)))
            for p in pts:
                if min(level(se, p) for se in ses) > 1.0: mesh_out += 1
    print(f'points {len(cloud)} outside {bad} worst_level {worst:.12f} '
          f'own_label_outside {"-" if refined else own_out} faces {len(faces)} faces_outside {faces_out} '
          f'mesh_points_outside {mesh_out} total_volume {env["total_volume"]:.6e}')
    sys.exit(1 if bad or own_out or faces_out or mesh_out else 0)

main()
