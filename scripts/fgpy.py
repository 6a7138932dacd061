"""Independent readers and math for checks outside the C++ code (python3 standard library only).

Used by tests and table scripts as a second implementation: if the C++ sigma or PLY writer is
wrong, these disagree. Nothing here is shared with the C++ code.
"""
import json
import math
import os
import struct

_PLY_TYPES = {
    'char': 'b', 'int8': 'b', 'uchar': 'B', 'uint8': 'B', 'short': 'h', 'int16': 'h',
    'ushort': 'H', 'uint16': 'H', 'int': 'i', 'int32': 'i', 'uint': 'I', 'uint32': 'I',
    'float': 'f', 'float32': 'f', 'double': 'd', 'float64': 'd',
}


def read_ply(path):
    """Returns (columns dict name -> list, comments list) of the vertex element."""
    cols, comments, _ = read_ply_with_faces(path)
    return cols, comments


def read_ply_with_faces(path):
    """Returns (vertex columns, comments, faces): faces is a list of index lists read from an
    `element face` with a `vertex_indices` (or `vertex_index`) list, [] when there is none.
    Every element is parsed (in file order), so the body length is checked exactly."""
    with open(path, 'rb') as f:
        data = f.read()
    end = data.find(b'end_header')
    if not data.startswith(b'ply') or end < 0:
        raise ValueError(path + ': not a PLY file')
    nl = data.find(b'\n', end)
    header = data[:nl].decode('ascii').splitlines()
    body = data[nl + 1:]
    fmt, comments, elements = None, [], []
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == 'format':
            fmt = w[1]
        elif w[0] == 'comment':
            comments.append(line[len('comment '):])
        elif w[0] == 'element':
            elements.append([w[1], int(w[2]), []])
        elif w[0] == 'property':
            if w[1] == 'list':
                elements[-1][2].append((w[4], 'list', w[2], w[3]))
            else:
                elements[-1][2].append((w[2], w[1]))
    cols, faces = {}, []

    def keep(ename, pname):
        if ename == 'vertex':
            return 'vertex'
        if ename == 'face' and pname in ('vertex_indices', 'vertex_index'):
            return 'face'
        return None

    if fmt == 'ascii':
        toks = body.split()
        pos = 0
        for name, count, props in elements:
            if name == 'vertex':
                for p in props:
                    cols[p[0]] = []
            for _ in range(count):
                for p in props:
                    if p[1] == 'list':
                        n = int(toks[pos])
                        vals = [float(t) for t in toks[pos + 1:pos + 1 + n]]
                        pos += 1 + n
                    else:
                        vals = float(toks[pos])
                        pos += 1
                    k = keep(name, p[0])
                    if k == 'vertex':
                        cols[p[0]].append(vals)
                    elif k == 'face':
                        faces.append([int(v) for v in vals])
        if pos != len(toks):
            raise ValueError(path + ': %d values, expected %d' % (len(toks), pos))
        return cols, comments, faces
    order = '<' if fmt == 'binary_little_endian' else '>'
    off = 0
    for name, count, props in elements:
        if name == 'vertex':
            for p in props:
                cols[p[0]] = []
        if all(p[1] != 'list' for p in props):
            rec = order + ''.join(_PLY_TYPES[p[1]] for p in props)
            size = struct.calcsize(rec)
            if off + count * size > len(body):
                raise ValueError(path + ': element %s truncated' % name)
            if name == 'vertex':
                for i in range(count):
                    for p, v in zip(props, struct.unpack_from(rec, body, off + i * size)):
                        cols[p[0]].append(v)
            off += count * size
            continue
        for _ in range(count):
            for p in props:
                if p[1] == 'list':
                    ct, vt = order + _PLY_TYPES[p[2]], _PLY_TYPES[p[3]]
                    (n,) = struct.unpack_from(ct, body, off)
                    off += struct.calcsize(ct)
                    rec = order + vt * n
                    vals = list(struct.unpack_from(rec, body, off))
                    off += struct.calcsize(rec)
                else:
                    rec = order + _PLY_TYPES[p[1]]
                    (vals,) = struct.unpack_from(rec, body, off)
                    off += struct.calcsize(rec)
                k = keep(name, p[0])
                if k == 'vertex':
                    cols[p[0]].append(vals)
                elif k == 'face':
                    faces.append(vals)
    if off != len(body):
        raise ValueError(path + ': body length %d, expected %d' % (len(body), off))
    return cols, comments, faces


def write_text_atomic(path, text):
    """Writes text to path through a temporary file beside it and a rename (no partial file)."""
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, path)


def read_envelope(path):
    with open(path) as f:
        env = json.load(f)
    if env.get('format') != 'fghocbf.envelope':
        raise ValueError(path + ': not an envelope')
    return env


def sigma(se, p):
    """sigma(p) = sum_i |q_i / s_i|^(2n) - 1 with q = R^T (p - c); R's columns are the axes."""
    c, R, s, n = se['center'], se['rotation'], se['semi_axes'], se['exponent']
    d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]]
    total = 0.0
    for i in range(3):
        qi = R[0][i] * d[0] + R[1][i] * d[1] + R[2][i] * d[2]
        total += abs(qi / s[i]) ** (2 * n)
    return total - 1.0


def volume(se):
    a, b, c = se['semi_axes']
    e = 1.0 / (2.0 * se['exponent'])
    return 8 * a * b * c * math.gamma(1 + e) ** 3 / math.gamma(1 + 3 * e)


def points_outside(env, cols):
    """Number of points with sigma > 0 for every super-ellipsoid, and the worst min-sigma."""
    outside, worst = 0, -math.inf
    ses = env['superellipsoids']
    for p in zip(cols['x'], cols['y'], cols['z']):
        m = min(sigma(se, p) for se in ses)
        worst = max(worst, m)
        if m > 0:
            outside += 1
    return outside, worst


def read_csv(path):
    rows, header = [], None
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            if header is None:
                header = line.split(',')
                continue
            rows.append([float(v) for v in line.split(',')])
    return {h: [r[i] for r in rows] for i, h in enumerate(header)}
