#!/usr/bin/env python3
"""check_trajectory.py: an independent check of a Franka safe trajectory against the real geometry.

    check_trajectory.py SAFE.csv --envelope ENV.json [--mesh BLADE.stl [--scale S] [--transform ...]]
                        [-o REPORT.json] [options]

Shares no code with the project: its own CSV, JSON and STL readers, its own forward kinematics
from the Craig DH table (testdata/franka/panda.json), its own distances. Checks, on every row:
  fk      the tip by own FK from q1..q7 against the written x, y, z;
  h_min   the written h_min column against sigma at the written x, y, z;
  tip     sigma of the tip (own FK) over the envelope: never inside (sigma >= 0);
  shaft   the endoscope (flange -> tip, a cylinder of --tool-radius about it): its surface's
          Euclidean clearance to every super-ellipsoid >= --min-shaft-clearance;
  links   every vertex of the link 1-7 meshes (testdata/franka/link_meshes) and a grid on their
          triangles (edges <= --link-spacing), moved by own FK, outside every super-ellipsoid;
  mesh    (with --mesh) exact distances from the tip and the shaft axis to the mesh triangles:
          the tip off the mesh, the shaft's surface off the mesh (axis distance >= radius);
          and, reported in links.mesh, the link samples' distance to the mesh and how many lie
          inside it (ray parity; a closed mesh) at the 10 rows where they come closest to the
          envelope;
  limits  q, dq, ddq, jerk, tau, dtau from the written columns by finite differences against
          panda.json's limits: every ratio <= 1.
Writes a JSON report (metres and SI; per check the worst value, its row and time) to -o or
stdout and a one-line summary on stderr. Exit 0: every check holds; 1: a check fails; 2: bad
usage or input (one `error:` line). docs/filter.md, "Independent check", has the method.
Needs numpy (Debian: python3-numpy).
"""
import argparse
import json
import math
import os
import struct
import sys
import tempfile

PROG = "check_trajectory"
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_PANDA = os.path.join(HERE, "..", "testdata", "franka", "panda.json")
DEFAULT_LINKS = os.path.join(HERE, "..", "testdata", "franka", "link_meshes")
FLANGE_D = 0.107  # frame 7 -> flange along z (panda.md, section 1)


class InputError(Exception):
    pass


try:
    import numpy as np
except ImportError:  # reported as bad set-up, exit 2
    np = None


# ---------------------------------------------------------------------------------------------
# Readers


def finite(v, what):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise InputError("%s: not a number: %r" % (what, v))
    if not math.isfinite(x):
        raise InputError("%s: not finite: %r" % (what, v))
    return x


def read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError("%s: cannot read: %s" % (path, e.strerror or e))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError("%s: byte %d: not UTF-8 text" % (path, e.start))


def read_csv(path, need):
    """Rows of a trajectory CSV as {column: numpy array}; '#' and blank lines before the header."""
    lines = read_text(path).splitlines()
    k = 0
    while k < len(lines) and (not lines[k].strip() or lines[k].lstrip().startswith("#")):
        k += 1
    if k == len(lines):
        raise InputError("%s: no header row" % path)
    header = [h.strip() for h in lines[k].split(",")]
    if len(set(header)) != len(header):
        raise InputError("%s: line %d: duplicate column name" % (path, k + 1))
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError("%s: line %d: missing column %s" % (path, k + 1, missing[0]))
    idx = [header.index(c) for c in need]
    rows = []
    for i in range(k + 1, len(lines)):
        line = lines[i]
        if not line.strip():
            continue
        f = line.split(",")
        if len(f) != len(header):
            raise InputError("%s: line %d: %d fields, the header has %d" % (path, i + 1, len(f), len(header)))
        rows.append([finite(f[j].strip(), "%s: line %d: column %s" % (path, i + 1, header[j])) for j in idx])
    if len(rows) < 2:
        raise InputError("%s: expected at least 2 rows, got %d" % (path, len(rows)))
    a = np.array(rows, dtype=float)
    t = a[:, 0]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        raise InputError("%s: row %d: t not strictly increasing" % (path, int(bad[0]) + 1))
    return {c: a[:, j] for j, c in enumerate(need)}


def read_json(path):
    try:
        return json.loads(read_text(path))
    except json.JSONDecodeError as e:
        raise InputError("%s: line %d: invalid JSON: %s" % (path, e.lineno, e.msg))


def vec(v, n, what):
    if not isinstance(v, list) or len(v) != n:
        raise InputError("%s: expected %d numbers" % (what, n))
    return [finite(x, what) for x in v]


def read_envelope(path):
    j = read_json(path)
    if not isinstance(j, dict) or j.get("format") != "fghocbf.envelope":
        raise InputError("%s: not an fghocbf.envelope" % path)
    ver = j.get("version")
    if not isinstance(ver, int) or isinstance(ver, bool) or ver < 1 or ver > 1:
        raise InputError("%s: version %r not supported (1)" % (path, ver))
    ses = j.get("superellipsoids")
    if not isinstance(ses, list) or not ses:
        raise InputError("%s: superellipsoids: expected a non-empty list" % path)
    out = []
    for i, se in enumerate(ses):
        w = "%s: superellipsoids[%d]" % (path, i)
        if not isinstance(se, dict):
            raise InputError(w + ": expected an object")
        c = vec(se.get("center"), 3, w + ": center")
        rot = se.get("rotation")
        if not isinstance(rot, list) or len(rot) != 3:
            raise InputError(w + ": rotation: expected 3 rows")
        R = np.array([vec(r, 3, w + ": rotation") for r in rot])
        if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
            raise InputError(w + ": rotation: not a rotation (orthonormal to 1e-6, determinant +1)")
        s = vec(se.get("semi_axes"), 3, w + ": semi_axes")
        if min(s) <= 0:
            raise InputError(w + ": semi_axes: must be positive")
        n = finite(se.get("exponent"), w + ": exponent")
        if n < 1:
            raise InputError(w + ": exponent: must be >= 1, got %r" % n)
        out.append({"c": np.array(c), "R": R, "s": np.array(s), "m": 2.0 * n})
    return out


def read_stl(path, scale, transform):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError("%s: cannot read: %s" % (path, e.strerror or e))
    tris = None
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if len(data) == 84 + 50 * n:
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                                count=n, offset=84)
            tris = rec["v"].astype(float)
    if tris is None:
        head = data[:5].lower()
        if head != b"solid":
            raise InputError("%s: neither binary STL (size does not match the count) nor ASCII STL" % path)
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError as e:
            raise InputError("%s: byte %d: not ASCII STL" % (path, e.start))
        v = []
        for ln, line in enumerate(text.splitlines(), 1):
            w = line.split()
            if w and w[0] == "vertex":
                if len(w) != 4:
                    raise InputError("%s: line %d: vertex needs 3 numbers" % (path, ln))
                v.append([finite(x, "%s: line %d" % (path, ln)) for x in w[1:]])
        if len(v) % 3:
            raise InputError("%s: %d vertices, not a multiple of 3" % (path, len(v)))
        tris = np.array(v, dtype=float).reshape(-1, 3, 3)
    if not np.isfinite(tris).all():
        raise InputError("%s: a vertex is not finite" % path)
    tris = tris * scale
    if transform is not None:
        tris = tris @ transform[:3, :3].T + transform[:3, 3]
    e1 = tris[:, 1] - tris[:, 0]
    e2 = tris[:, 2] - tris[:, 0]
    keep = np.linalg.norm(np.cross(e1, e2), axis=1) > 0
    tris = tris[keep]
    if len(tris) == 0:
        raise InputError("%s: no triangle" % path)
    return tris


def parse_transform(tokens):
    vals = []
    for t in tokens:
        vals += [x for x in t.replace(",", " ").split() if x]
    if len(vals) not in (12, 16):
        raise InputError("--transform: expected 12 or 16 numbers, got %d" % len(vals))
    v = [finite(x, "--transform") for x in vals] + ([0.0, 0.0, 0.0, 1.0] if len(vals) == 12 else [])
    T = np.array(v).reshape(4, 4)
    R = T[:3, :3]
    if (np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0
            or np.abs(T[3] - [0, 0, 0, 1]).max() > 0):
        raise InputError("--transform: not rigid (rotation orthonormal to 1e-6, determinant +1, last row 0 0 0 1)")
    return T


def read_panda(path):
    j = read_json(path)
    try:
        dh = [(finite(r["a"], "dh"), finite(r["d"], "dh"), finite(r["alpha"], "dh")) for r in j["dh"]]
        L = j["limits"]
        lim = {k: np.array(vec(L[k], 7, path + ": limits." + k)) for k in
               ("q_min", "q_max", "qdot_max", "qddot_max", "qdddot_max", "tau_max", "taudot_max")}
        q_ready = np.array(vec(j["q_ready"], 7, path + ": q_ready"))
        flange = j["test_vectors"]["flange_position_at_q_ready"]
    except (KeyError, TypeError) as e:
        raise InputError("%s: missing %s" % (path, e))
    if len(dh) != 7:
        raise InputError("%s: dh: expected 7 rows" % path)
    return {"dh": dh, "lim": lim, "q_ready": q_ready, "flange_ready": np.array(flange, dtype=float)}


def read_link_meshes(folder):
    links = []
    for i in range(1, 8):
        path = os.path.join(folder, "link%d.fgm" % i)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InputError("%s: cannot read: %s" % (path, e.strerror or e))
        if len(data) < 16 or data[:8] != b"FGMESH01":
            raise InputError("%s: not an FGMESH01 file" % path)
        nv, nt = struct.unpack_from("<II", data, 8)
        if len(data) != 16 + 12 * nv + 12 * nt:
            raise InputError("%s: size does not match %d vertices, %d triangles" % (path, nv, nt))
        v = np.frombuffer(data, dtype="<f4", count=3 * nv, offset=16).reshape(-1, 3).astype(float)
        t = np.frombuffer(data, dtype="<u4", count=3 * nt, offset=16 + 12 * nv).reshape(-1, 3)
        centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
        links.append({"v": v, "t": t, "centre": centre, "radius": float(np.linalg.norm(v - centre, axis=1).max())})
    return links


def surface_samples(v, t, spacing):
    """The vertices and the midpoints of longest-edge bisection, repeated until every edge of
    every sub-triangle is <= spacing: every surface point then lies within spacing / sqrt(3) of
    a sample. Returns P x 3 (no duplicates)."""
    T = v[t]
    out = [v]
    while len(T):
        E = np.stack([np.linalg.norm(T[:, (a + 1) % 3] - T[:, a], axis=1) for a in range(3)], 1)
        e = np.argmax(E, axis=1)
        T = T[E[np.arange(len(T)), e] > spacing]
        e = e[E[np.arange(len(E)), e] > spacing]
        if not len(T):
            break
        r = np.arange(len(T))
        p0, p1, p2 = T[r, e], T[r, (e + 1) % 3], T[r, (e + 2) % 3]
        mid = 0.5 * (p0 + p1)
        out.append(mid)
        T = np.concatenate([np.stack([p0, mid, p2], 1), np.stack([mid, p1, p2], 1)])
    return np.unique(np.concatenate(out), axis=0)


def point_blocks(P, size=256):
    """P in blocks of <= size points by median splits; per block (indices, centre, radius)."""
    blocks, stack = [], [np.arange(len(P))]
    while stack:
        idx = stack.pop()
        if len(idx) <= size:
            c = 0.5 * (P[idx].min(0) + P[idx].max(0))
            blocks.append((idx, c, float(np.linalg.norm(P[idx] - c, axis=1).max())))
            continue
        ax = int(np.argmax(P[idx].max(0) - P[idx].min(0)))
        srt = idx[np.argsort(P[idx, ax], kind="stable")]
        stack += [srt[len(srt) // 2:], srt[:len(srt) // 2]]
    return blocks


# ---------------------------------------------------------------------------------------------
# Kinematics: Craig (modified) DH, T(i-1, i) = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)


def dh_frames(q, dh):
    """q: N x 7 -> list of 7 arrays N x 4 x 4, the base -> frame i transforms (i = 1..7)."""
    N = q.shape[0]
    T = np.tile(np.eye(4), (N, 1, 1))
    out = []
    for i, (a, d, al) in enumerate(dh):
        ct, st = np.cos(q[:, i]), np.sin(q[:, i])
        ca, sa = math.cos(al), math.sin(al)
        A = np.zeros((N, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 3] = ct, -st, a
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st * ca, ct * ca, -sa, -sa * d
        A[:, 2, 0], A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = st * sa, ct * sa, ca, ca * d
        A[:, 3, 3] = 1.0
        T = T @ A
        out.append(T)
    return out


# ---------------------------------------------------------------------------------------------
# Super-ellipsoid geometry


def sigma(se, P):
    """sigma(p) = sum |q_i / s_i|^(2n) - 1, q = R^T (p - c); P: ... x 3 world."""
    u = (P - se["c"]) @ se["R"]
    return (np.abs(u / se["s"]) ** se["m"]).sum(axis=-1) - 1.0


def support(se_s, m, nu):
    """Support function h(nu) of {sum |x_i/s_i|^m <= 1} (centred, local) and its support point.
    h = || s * nu ||_p with p = m/(m-1) (Hoelder dual); x = grad h, on the surface."""
    p = np.broadcast_to(np.asarray(m, dtype=float) / (np.asarray(m, dtype=float) - 1.0), nu.shape[:-1])
    w = np.abs(nu * se_s)
    h = (w ** p[..., None]).sum(axis=-1) ** (1.0 / p)
    hs = np.maximum(h, 1e-300)
    x = se_s * np.sign(nu) * (w / hs[..., None]) ** (p - 1.0)[..., None]
    return h, x


def dual_value(s, m, A, B, nu):
    """min(nu.A, nu.B) - h(nu): a lower bound of the signed distance from segment AB (local
    coordinates) to the super-ellipsoid for every unit nu (supporting half-space)."""
    h, x = support(s, m, nu)
    return np.minimum((nu * A).sum(-1), (nu * B).sum(-1)) - h, x


def normalise(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, 1e-300)


def tangent_basis(nu, d):
    """t2 along the part of d orthogonal to nu (the kink of min(nu.A, nu.B) is nu.d = 0), t1 = nu x t2."""
    t2 = d - (d * nu).sum(-1, keepdims=True) * nu
    small = np.linalg.norm(t2, axis=-1) < 1e-12
    if small.any():  # a point, or d along nu: any orthogonal direction
        alt = np.where(np.abs(nu[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        alt = alt - (alt * nu).sum(-1, keepdims=True) * nu
        t2 = np.where(small[:, None], alt, t2)
    t2 = normalise(t2)
    return np.cross(nu, t2), t2


def closest_on_segment(A, B, X):
    d = B - A
    dd = (d * d).sum(-1)
    t = np.where(dd > 0, ((X - A) * d).sum(-1) / np.maximum(dd, 1e-300), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return A + t[:, None] * d, t


def dual_search(s, m, A, B, iters):
    """The best supporting half-space bound for segments A_k B_k (local frame; s: K x 3, m: K):
    the best of 14 starting normals, then a compass search on the sphere (gnomonic chart, second
    axis across the kink nu.(B-A) = 0, step halved when nothing improves). Returns (bound, nu)."""
    K = A.shape[0]
    m_ = m[:, None]
    mid = 0.5 * (A + B)
    near, _ = closest_on_segment(A, B, np.zeros_like(A))
    cands = [np.tile(e, (K, 1)) for e in np.vstack([np.eye(3), -np.eye(3)])]
    for P in (A, B, mid, near):  # the normals at the radial projections, the directions
        g = (np.abs(P / s) ** m_).sum(-1) ** (1.0 / m)
        X = P / np.maximum(g, 1e-300)[:, None]
        grad = np.sign(X) * np.abs(X / s) ** (m_ - 1.0) / s
        cands.append(normalise(grad + 1e-300))
        cands.append(normalise(P + 1e-300))
    best_v = np.full(K, -np.inf)
    nu = np.zeros((K, 3))
    for c in cands:
        v, _ = dual_value(s, m, A, B, c)
        better = v > best_v
        best_v = np.where(better, v, best_v)
        nu = np.where(better[:, None], c, nu)
    D = B - A
    step = np.full(K, 0.25)
    for _ in range(iters):
        t1, t2 = tangent_basis(nu, D)
        improved = np.zeros(K, dtype=bool)
        for t in (t1, -t1, t2, -t2):
            c = normalise(nu + step[:, None] * t)
            v, _ = dual_value(s, m, A, B, c)
            better = v > best_v
            best_v = np.where(better, v, best_v)
            nu = np.where(better[:, None], c, nu)
            improved |= better
        step = np.where(improved, np.minimum(step * 1.5, 0.5), step * 0.5)
    return best_v, nu


def project_outside(s, m, P):
    """Nearest surface point of the centred super-ellipsoid (local frame; s: K x 3, m: K) to
    points P (K x 3) outside it: the KKT point x + lambda grad F(x) = P, F = sum |x_i/s_i|^m.
    With y_i = x_i/s_i, y_i + mu_i y_i^(m-1) = |P_i|/s_i (mu_i = lambda m / s_i^2), a convex
    increasing function of y_i solved by Newton from above (from min(alpha, (alpha/mu)^(1/(m-1))),
    within a factor 2 of the root); sum y_i^m decreases in lambda, solved by Newton kept inside a
    bisection bracket [0, 3 max_i alpha_i s_i^2 / m] (at its top sum y_i^m < 1)."""
    mm = m[:, None]
    al = np.abs(P) / s

    def solve(lam):
        mu = lam[:, None] * mm / (s * s)
        y = np.minimum(al, (al / np.maximum(mu, 1e-300)) ** (1.0 / (mm - 1.0)))
        for _ in range(14):
            f = y + mu * y ** (mm - 1.0) - al
            df = 1.0 + mu * (mm - 1.0) * y ** (mm - 2.0)
            y = np.maximum(y - f / df, 0.0)
        return y, mu

    lo = np.zeros(len(P))
    hi = 3.0 * (al * s * s / mm).max(axis=1) + 1e-300
    lam = 0.5 * hi
    for _ in range(40):
        y, mu = solve(lam)
        G = (y ** mm).sum(axis=1) - 1.0
        lo = np.where(G > 0, lam, lo)
        hi = np.where(G > 0, hi, lam)
        dy = -(mm / (s * s)) * y ** (mm - 1.0) / (1.0 + mu * (mm - 1.0) * y ** (mm - 2.0))
        dG = (mm * y ** (mm - 1.0) * dy).sum(axis=1)
        nxt = np.where(dG < 0, lam - G / np.where(dG < 0, dG, -1.0), 0.5 * (lo + hi))
        lam = np.where((nxt > lo) & (nxt < hi), nxt, 0.5 * (lo + hi))
    y, _ = solve(lam)
    x = np.sign(P) * y * s
    g = (np.abs(x / s) ** mm).sum(axis=1) ** (1.0 / m)  # onto the surface exactly
    return x / np.maximum(g, 1e-300)[:, None]


def segment_distance(s, m, A, B, iters=60):
    """Signed Euclidean distance from segments A_k B_k to the centred super-ellipsoid (local
    frame; s: K x 3 semi-axes, m: K exponents 2n). Returns (lower, upper):
    lower is a supporting half-space bound, min(nu.A, nu.B) - h(nu) for a unit normal nu (h the
    support function): a true lower bound of the signed distance whatever nu is, negative when
    the segment enters. nu is the best of dual_search and, for segments outside (sigma > 0 along
    them), of the normal at the converged nearest pair: the distance d(t) from the segment point
    e(t) to the set is convex, its derivative's sign bisected over t (36 steps), each d(t) by
    project_outside. upper = |e - x| of that pair (>= the distance): upper - lower is the
    convergence gap (inf for a segment that enters)."""
    lower, nu = dual_search(s, m, A, B, iters)
    K = len(A)
    upper = np.full(K, np.inf)
    F = lambda P: (np.abs(P / s) ** m[:, None]).sum(-1)
    D = B - A
    lo_t, hi_t = np.zeros(K), np.ones(K)
    out = (F(A) > 1) & (F(B) > 1) & (lower > -np.inf)
    for _ in range(40):  # min of F along the segment (convex): enters iff it is <= 1
        m1, m2 = (2 * lo_t + hi_t) / 3, (lo_t + 2 * hi_t) / 3
        f1, f2 = F(A + m1[:, None] * D), F(A + m2[:, None] * D)
        hi_t = np.where(f1 < f2, m2, hi_t)
        lo_t = np.where(f1 < f2, lo_t, m1)
    out &= F(A + (0.5 * (lo_t + hi_t))[:, None] * D) > 1
    idx = np.nonzero(out)[0]
    if len(idx) == 0:
        return lower, upper
    s_, m_, A_, D_ = s[idx], m[idx], A[idx], D[idx]

    def slope(t):
        e = A_ + t[:, None] * D_
        x = project_outside(s_, m_, e)
        return ((e - x) * D_).sum(-1), e, x

    lo, hi = np.zeros(len(idx)), np.ones(len(idx))
    d0, _, _ = slope(lo)
    d1, _, _ = slope(hi)
    for _ in range(36):
        mid = 0.5 * (lo + hi)
        d, _, _ = slope(mid)
        lo, hi = np.where(d < 0, mid, lo), np.where(d < 0, hi, mid)
    t = np.where(d0 >= 0, 0.0, np.where(d1 <= 0, 1.0, 0.5 * (lo + hi)))
    _, e, x = slope(t)
    n2 = normalise(e - x)
    v, _ = dual_value(s_, m_, A_, A_ + D_, n2)
    lower[idx] = np.maximum(lower[idx], v)
    upper[idx] = np.linalg.norm(e - x, axis=-1)
    return lower, upper


def segment_min_sigma(se, A, B, iters=80):
    """min over the segment of sigma (convex along a line): golden section. A, B: N x 3 world."""
    lo, hi = np.zeros(len(A)), np.ones(len(A))
    g = (math.sqrt(5) - 1) / 2
    f = lambda t: sigma(se, A + t[:, None] * (B - A))
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iters):
        left = f1 < f2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x2n = np.where(left, x1, lo + g * (hi - lo))
        x1n = np.where(left, hi - g * (hi - lo), x2)
        x1, x2 = x1n, x2n
        fn = f(np.where(left, x1, x2))
        f1, f2 = np.where(left, fn, f2), np.where(left, f1, fn)
    tt = 0.5 * (lo + hi)
    vals = np.stack([f(np.zeros(len(A))), f(np.ones(len(A))), f(tt)])
    return vals.min(axis=0)


def distances_to_envelope(env, A, B, need=-np.inf):
    """Signed distance lower bounds and upper bounds (inf where not refined) from N segments
    (A = B: points) to each super-ellipsoid: N x K arrays, world frame. Every pair gets the
    half-space bound of dual_search; the pairs whose bound is at most max(need, the smallest
    upper bound of any pair) are refined to convergence (segment_distance), so the minimum over
    the pairs and every pair below `need` are converged."""
    N, K = len(A), len(env)
    lower, upper = np.zeros((N, K)), np.full((N, K), np.inf)
    local = []
    for k, se in enumerate(env):
        a, b = (A - se["c"]) @ se["R"], (B - se["c"]) @ se["R"]
        s, m = np.tile(se["s"], (N, 1)), np.full(N, se["m"])
        lo, nu = dual_search(s, m, a, b, 30)
        _, x = support(s, m, nu)
        e, _ = closest_on_segment(a, b, x)
        lower[:, k], upper[:, k] = lo, np.linalg.norm(e - x, axis=-1)
        local.append((s, m, a, b))
    thr = max(need, float(upper.min()))
    upper[:] = np.inf
    for k in range(K):
        sel = np.nonzero(lower[:, k] <= thr)[0]
        if len(sel):
            s, m, a, b = local[k]
            lo, up = segment_distance(s[sel], m[sel], a[sel], b[sel])
            lower[sel, k], upper[sel, k] = lo, up
    return lower, upper


def min_point_distance(env, P, sig, best, row, chunk=2000):
    """The smallest signed distance (lower bound, converged) from the points P (N x 3) to the
    envelope over all rows, and its row, starting from `best` at `row`. sig: N x K sigma. A row
    whose certified bound (g - 1) s_min (g = (sigma + 1)^(1/2n), the gauge; >= 0 outside) exceeds
    the best so far cannot hold the minimum and is skipped; the others are measured in chunks."""
    g = np.stack([np.maximum(sig[:, k] + 1.0, 0.0) ** (1.0 / se["m"]) for k, se in enumerate(env)], 1)
    bound = ((g - 1.0) * np.array([se["s"].min() for se in env])).min(axis=1)
    idx = np.nonzero(bound <= best)[0]
    for i in range(0, len(idx), chunk):
        rows = idx[i:i + chunk]
        lo, _ = distances_to_envelope(env, P[rows], P[rows])
        d = lo.min(axis=1)
        j = int(np.argmin(d))
        if d[j] < best:
            best, row = float(d[j]), int(rows[j])
    return best, row


# ---------------------------------------------------------------------------------------------
# Exact distances to triangles (Ericson, Real-Time Collision Detection, 5.1.5 and 5.1.9)


def point_segment_dist2(P, A, B):
    d = B - A
    dd = (d * d).sum(-1)
    t = np.clip(((P - A) * d).sum(-1) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    t = np.where(dd > 0, t, 0.0)
    r = A + t[..., None] * d - P
    return (r * r).sum(-1)


def point_triangle_dist2(P, T0, T1, T2):
    """P: 3 or M x 3; T*: M x 3. Squared distance, exact (plane if the projection is inside,
    else the nearest edge)."""
    e0, e1 = T1 - T0, T2 - T0
    n = np.cross(e0, e1)
    nn = (n * n).sum(-1)
    w = P - T0
    # barycentric of the projection
    d00, d01, d11 = (e0 * e0).sum(-1), (e0 * e1).sum(-1), (e1 * e1).sum(-1)
    d20, d21 = (w * e0).sum(-1), (w * e1).sum(-1)
    den = d00 * d11 - d01 * d01
    ok = den > 0
    den = np.where(ok, den, 1.0)
    v = (d11 * d20 - d01 * d21) / den
    u = (d00 * d21 - d01 * d20) / den
    inside = ok & (v >= 0) & (u >= 0) & (u + v <= 1)
    plane2 = (w * n).sum(-1) ** 2 / np.where(nn > 0, nn, 1.0)
    edge2 = np.minimum(np.minimum(point_segment_dist2(P, T0, T1), point_segment_dist2(P, T1, T2)),
                       point_segment_dist2(P, T2, T0))
    return np.where(inside, np.minimum(plane2, edge2), edge2)


def segment_segment_dist2(P1, Q1, P2, Q2):
    d1, d2, r = Q1 - P1, Q2 - P2, P1 - P2
    a, e, f = (d1 * d1).sum(-1), (d2 * d2).sum(-1), (d2 * r).sum(-1)
    c, b = (d1 * r).sum(-1), (d1 * d2).sum(-1)
    den = a * e - b * b
    s = np.where(den > 1e-300 * np.maximum(a * e, 1e-300), np.clip((b * f - c * e) / np.where(den > 0, den, 1.0), 0, 1), 0.0)
    s = np.where(a > 0, s, 0.0)
    t = np.where(e > 0, (b * s + f) / np.where(e > 0, e, 1.0), 0.0)
    # t outside [0, 1]: clamp and recompute s
    tc = np.clip(t, 0.0, 1.0)
    s = np.where((t != tc) & (a > 0), np.clip((tc * b - c) / np.where(a > 0, a, 1.0), 0, 1), s)
    t = tc
    dv = P1 + s[..., None] * d1 - (P2 + t[..., None] * d2)
    return (dv * dv).sum(-1)


def segment_triangle_dist(A, B, T0, T1, T2):
    """Exact distance from segment AB (3,) to M triangles: 0 when the segment crosses one, else the
    least of the end points to the triangle and the segment to the three edges."""
    A2, B2 = np.broadcast_to(A, T0.shape), np.broadcast_to(B, T0.shape)
    d2 = np.minimum(point_triangle_dist2(A, T0, T1, T2), point_triangle_dist2(B, T0, T1, T2))
    for U, V in ((T0, T1), (T1, T2), (T2, T0)):
        d2 = np.minimum(d2, segment_segment_dist2(A2, B2, U, V))
    # crossing (Moeller-Trumbore on the segment)
    D = B - A
    e1, e2 = T1 - T0, T2 - T0
    p = np.cross(np.broadcast_to(D, e2.shape), e2)
    det = (e1 * p).sum(-1)
    ok = np.abs(det) > 0
    inv = 1.0 / np.where(ok, det, 1.0)
    s = A - T0
    u = (s * p).sum(-1) * inv
    qv = np.cross(s, e1)
    v = (qv * D).sum(-1) * inv
    t = (qv * e2).sum(-1) * inv
    cross = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)
    return np.where(cross, 0.0, np.sqrt(d2))


class TriangleBlocks:
    """The mesh's triangles in blocks of <= 64 by median splits of the centroids; each block has
    a bounding sphere, so a lower bound of the distance to a block is the distance to its
    centre less its radius."""

    def __init__(self, tris):
        self.tris = tris
        cen = tris.mean(axis=1)
        order = []
        stack = [np.arange(len(tris))]
        while stack:
            idx = stack.pop()
            if len(idx) <= 64:
                order.append(idx)
                continue
            ext = cen[idx].max(axis=0) - cen[idx].min(axis=0)
            ax = int(np.argmax(ext))
            srt = idx[np.argsort(cen[idx, ax], kind="stable")]
            h = len(srt) // 2
            stack += [srt[h:], srt[:h]]
        self.blocks = order
        self.centre = np.array([0.5 * (tris[b].reshape(-1, 3).min(0) + tris[b].reshape(-1, 3).max(0)) for b in order])
        self.radius = np.array([np.linalg.norm(tris[b].reshape(-1, 3) - c, axis=1).max()
                                for b, c in zip(order, self.centre)])

    def inside(self, P):
        """Points inside the mesh by the parity of the crossings of a ray (a fixed direction off
        the axes; meaningful for a closed mesh). P: M x 3 -> M booleans."""
        tri = self.tris.reshape(-1, 3)
        keep = ((P >= tri.min(0)) & (P <= tri.max(0))).all(axis=1)
        out = np.zeros(len(P), dtype=bool)
        W = P[keep]
        if not len(W):
            return out
        d = np.array([0.0012345, 0.0021, 1.0])
        d /= np.linalg.norm(d)
        T0 = self.tris[:, 0]
        e1, e2 = self.tris[:, 1] - T0, self.tris[:, 2] - T0
        pv = np.cross(d, e2)
        det = (e1 * pv).sum(-1)
        ok = np.abs(det) > 0
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        cnt = np.zeros(len(W), dtype=int)
        for j0 in range(0, len(T0), max(1, 2000000 // max(1, len(W)))):
            sl = slice(j0, j0 + max(1, 2000000 // max(1, len(W))))
            sv = W[:, None, :] - T0[None, sl]
            u = (sv * pv[None, sl]).sum(-1) * inv[None, sl]
            qv = np.cross(sv, e1[None, sl])
            v = (qv @ d) * inv[None, sl]
            tt = (qv * e2[None, sl]).sum(-1) * inv[None, sl]
            cnt += (ok[None, sl] & (u >= 0) & (v >= 0) & (u + v <= 1) & (tt > 0)).sum(axis=1)
        out[keep] = cnt % 2 == 1
        return out

    def min_distance(self, A, B):
        """min over the rows of the exact distance from segment A_k B_k to the mesh (A = B: a
        point); returns (distance, row)."""
        lb = np.zeros((len(A), len(self.blocks)))
        for j0 in range(0, len(self.blocks), 256):
            c = self.centre[j0:j0 + 256]
            lb[:, j0:j0 + 256] = np.sqrt(point_segment_dist2(c[None, :, :], A[:, None, :], B[:, None, :])) \
                - self.radius[j0:j0 + 256]
        row_lb = lb.min(axis=1)
        best, best_row = math.inf, -1
        for r in np.argsort(row_lb, kind="stable"):
            if row_lb[r] >= best:
                break
            sel = np.nonzero(lb[r] < best)[0]
            tri = self.tris[np.concatenate([self.blocks[j] for j in sel])]
            d = segment_triangle_dist(A[r], B[r], tri[:, 0], tri[:, 1], tri[:, 2]).min()
            if d < best:
                best, best_row = float(d), int(r)
        return best, best_row


# ---------------------------------------------------------------------------------------------
# The checks


def fnum(x):
    return None if x is None or not math.isfinite(x) else float(x)


def at(t, row):
    return {"row": int(row), "t": float(t[row])}


def check_limits(cols, lim, t):
    N = len(t)
    q = np.stack([cols["q%d" % i] for i in range(1, 8)], 1)
    dq = np.stack([cols["dq%d" % i] for i in range(1, 8)], 1)
    tau = np.stack([cols["tau%d" % i] for i in range(1, 8)], 1)
    h = np.diff(t)[:, None]
    mid, half = 0.5 * (lim["q_max"] + lim["q_min"]), 0.5 * (lim["q_max"] - lim["q_min"])
    out = {}

    def worst(name, ratio, rows):
        k = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        r = int(rows[k[0]])
        out[name] = {"ratio": float(ratio[k]), "joint": int(k[1]) + 1, "row": r, "t": float(t[r])}

    rows_all = np.arange(N)
    worst("q", np.abs(q - mid) / half, rows_all)
    dq_ratio = np.abs(dq) / lim["qdot_max"]
    dq_fd = np.abs(np.diff(q, axis=0)) / h / lim["qdot_max"]
    dq_ratio[:-1] = np.maximum(dq_ratio[:-1], dq_fd)
    worst("dq", dq_ratio, rows_all)
    ddq = np.diff(dq, axis=0) / h                       # row k: (dq[k+1] - dq[k]) / h_k
    worst("ddq", np.abs(ddq) / lim["qddot_max"], rows_all[:-1])
    jerk = np.diff(np.vstack([np.zeros((1, 7)), ddq]), axis=0) / h  # from rest: ddq[-1] = 0
    worst("jerk", np.abs(jerk) / lim["qdddot_max"], rows_all[:-1])
    worst("tau", np.abs(tau) / lim["tau_max"], rows_all)
    if N >= 3:  # rows 1 .. N-2: the last row repeats its predecessor's torque, row 0 needs g(q0)
        dtau = np.abs(np.diff(tau[:-1], axis=0)) / h[:-1] / lim["taudot_max"]
        worst("dtau", dtau, rows_all[1:-1])
    else:
        out["dtau"] = {"ratio": 0.0, "joint": 1, "row": 0, "t": float(t[0])}
    in_range = bool(((q >= lim["q_min"]) & (q <= lim["q_max"])).all())
    worst_name = max(out, key=lambda k: out[k]["ratio"])
    res = {"ratios": out, "q_in_range": in_range, "worst": worst_name,
           "worst_ratio": out[worst_name]["ratio"],
           "pass": in_range and all(v["ratio"] <= 1.0 for v in out.values())}
    return res, q


def check_links(env, links, frames, t, stride, spacing, mesh=None):
    """The link surfaces (vertices and a grid of at most `spacing`, surface_samples) against
    every super-ellipsoid at the rows k*stride (and the last row), then at every row within one
    stride of the rows that came closest or had a point inside. Blocks of points are culled by
    bounding spheres (a super-ellipsoid lies in the sphere of radius |semi_axes| about its centre)."""
    N = len(t)
    se_r = np.array([float(np.linalg.norm(se["s"])) for se in env])
    se_c = np.array([se["c"] for se in env])
    per_link = []
    for L in links:
        P = surface_samples(L["v"], L["t"], spacing)
        B = point_blocks(P)
        per_link.append((P, B, np.array([b[1] for b in B]), np.array([b[2] for b in B])))

    def rows_min(rows):
        res = np.full(len(rows), np.inf)
        arg = np.zeros((len(rows), 3), dtype=int)  # link, sample, super-ellipsoid
        inside = np.zeros(len(rows), dtype=int)
        for li, (P, B, bc, br) in enumerate(per_link):
            T = frames[li][rows]
            cw = np.einsum("nij,bj->nbi", T[:, :3, :3], bc) + T[:, None, :3, 3]  # rows x blocks x 3
            for k, se in enumerate(env):
                near = np.linalg.norm(cw - se_c[k], axis=2) <= br[None, :] + se_r[k]
                for j in np.nonzero(near.any(axis=1))[0]:
                    idx = np.concatenate([B[b][0] for b in np.nonzero(near[j])[0]])
                    W = P[idx] @ T[j, :3, :3].T + T[j, :3, 3]
                    sg = sigma(se, W)
                    v = int(np.argmin(sg))
                    inside[j] += int((sg < 0).sum())
                    if sg[v] < res[j]:
                        res[j] = sg[v]
                        arg[j] = (li, idx[v], k)
        return res, arg, inside

    rows = np.unique(np.concatenate([np.arange(0, N, stride), [N - 1]]))
    res, arg, inside = rows_min(rows)
    if stride > 1:
        worst = rows[np.argsort(res, kind="stable")[:5]]
        extra = set()
        for r in list(worst) + list(rows[inside > 0]):
            extra.update(range(max(0, r - stride + 1), min(N, r + stride)))
        extra = np.array(sorted(extra - set(rows.tolist())), dtype=int)
        if len(extra):
            r2, a2, i2 = rows_min(extra)
            rows = np.concatenate([rows, extra])
            res, arg, inside = np.concatenate([res, r2]), np.concatenate([arg, a2]), np.concatenate([inside, i2])
            o = np.argsort(rows, kind="stable")
            rows, res, arg, inside = rows[o], res[o], arg[o], inside[o]
    j = int(np.argmin(res))
    out = {"vertices": int(sum(len(L["v"]) for L in links)), "samples": int(sum(len(x[0]) for x in per_link)),
           "spacing_m": spacing, "covering_radius_m": spacing / math.sqrt(3.0), "stride": stride,
           "rows_checked": int(len(rows)), "inside_samples": int(inside.sum()), "inside_rows": int((inside > 0).sum()),
           "min_sigma": fnum(res[j]) if math.isfinite(res[j]) else None}
    out["pass"] = out["inside_samples"] == 0
    if math.isfinite(res[j]):
        li, v, k = (int(x) for x in arg[j])
        r = int(rows[j])
        T = frames[li][r]
        P = T[:3, :3] @ per_link[li][0][v] + T[:3, 3]
        se = env[k]
        a = ((P - se["c"]) @ se["R"])[None]
        lo, up = segment_distance(se["s"][None], np.array([se["m"]]), a, a)
        out.update({"link": li + 1, "sample": v, "point_m": P.tolist(), "superellipsoid": k,
                    "distance_m": float(lo[0]), **at(t, r)})
        if inside[j] > 0 or (inside > 0).any():
            first = int(np.nonzero(inside > 0)[0][0])
            out["first_inside"] = at(t, int(rows[first]))
    if mesh is not None:  # exact distance of the link samples to the mesh at the 10 rows closest to the envelope
        tri = mesh.tris.reshape(-1, 3)
        mc = 0.5 * (tri.min(0) + tri.max(0))
        mr = float(np.linalg.norm(tri - mc, axis=1).max())
        best = (math.inf, -1, -1)
        inside_rows, inside_pts = [], 0
        for j in np.argsort(res, kind="stable")[:10]:
            r = int(rows[j])
            pts, lab = [], []
            for li, (P, B, bc, br) in enumerate(per_link):
                T = frames[li][r]
                near = np.linalg.norm(bc @ T[:3, :3].T + T[:3, 3] - mc, axis=1) <= br + mr
                if near.any():
                    idx = np.concatenate([B[b][0] for b in np.nonzero(near)[0]])
                    pts.append(P[idx] @ T[:3, :3].T + T[:3, 3])
                    lab += [li + 1] * len(idx)
            if pts:
                W = np.concatenate(pts)
                d, k = mesh.min_distance(W, W)
                if d < best[0]:
                    best = (d, r, lab[k])
                n_in = int(mesh.inside(W).sum())
                if n_in:
                    inside_rows.append(r)
                    inside_pts += n_in
        if best[1] >= 0:
            out["mesh"] = {"rows": "the 10 rows closest to the envelope", "distance_m": best[0], "link": best[2],
                           **at(t, best[1]), "inside_mesh_samples": inside_pts, "inside_mesh_rows": len(inside_rows)}
    return out


def run(args):
    if np is None:
        raise InputError("numpy is missing (Debian: apt-get install python3-numpy; run with /usr/bin/python3)")
    np.seterr(all="ignore")  # far points overflow sigma to inf, which compares correctly
    if not (args.tool_length > 0 and math.isfinite(args.tool_length)):
        raise InputError("--tool-length: must be positive, got %r" % args.tool_length)
    if not (args.tool_radius >= 0 and math.isfinite(args.tool_radius)):
        raise InputError("--tool-radius: must be >= 0, got %r" % args.tool_radius)
    if not (args.scale > 0 and math.isfinite(args.scale)):
        raise InputError("--scale: must be positive, got %r" % args.scale)
    if not (args.link_spacing > 0 and math.isfinite(args.link_spacing)):
        raise InputError("--link-spacing: must be positive, got %r" % args.link_spacing)
    if args.stride < 1:
        raise InputError("--stride: must be >= 1, got %d" % args.stride)
    for name in ("min_shaft_clearance", "fk_tolerance"):
        if not math.isfinite(getattr(args, name)):
            raise InputError("--%s: not finite" % name.replace("_", "-"))
    transform = parse_transform(args.transform) if args.transform else None
    panda = read_panda(args.panda)
    env = read_envelope(args.envelope)
    links = read_link_meshes(args.links)
    need = (["t", "x", "y", "z", "h_min"] + ["q%d" % i for i in range(1, 8)] + ["dq%d" % i for i in range(1, 8)]
            + ["tau%d" % i for i in range(1, 8)])
    cols = read_csv(args.csv, need)
    tris = read_stl(args.mesh, args.scale, transform) if args.mesh else None
    t = cols["t"]
    N = len(t)
    lim = panda["lim"]
    checks = {}

    limits, q = check_limits(cols, lim, t)
    frames = dh_frames(q, panda["dh"])
    F7 = frames[6]
    z7 = F7[:, :3, 2]
    flange = F7[:, :3, 3] + FLANGE_D * z7
    tip = flange + args.tool_length * z7
    xyz = np.stack([cols["x"], cols["y"], cols["z"]], 1)

    err = np.abs(tip - xyz).max(axis=1)
    r = int(np.argmax(err))
    checks["fk"] = {"max_error_m": float(err[r]), "tolerance_m": args.fk_tolerance, **at(t, r),
                    "pass": bool(err[r] <= args.fk_tolerance)}

    sig_xyz = np.min(np.stack([sigma(se, xyz) for se in env]), axis=0)
    dh_ = np.abs(sig_xyz - cols["h_min"]) / np.maximum(1.0, np.abs(sig_xyz))
    r = int(np.argmax(dh_))
    checks["h_min"] = {"max_relative_difference": float(dh_[r]), "tolerance": 1e-9, **at(t, r),
                       "pass": bool(dh_[r] <= 1e-9)}

    sig_tip = np.stack([sigma(se, tip) for se in env], 1)
    r = int(np.argmin(sig_tip.min(axis=1)))
    k = int(np.argmin(sig_tip[r]))
    lo, _ = distances_to_envelope([env[k]], tip[r:r + 1], tip[r:r + 1])
    dmin, rd = min_point_distance(env, tip, sig_tip, float(lo[0, 0]), r)
    checks["tip"] = {"min_sigma": float(sig_tip[r, k]), "distance_m": dmin, "distance_row": rd,
                     "distance_t": float(t[rd]), "superellipsoid": k,
                     **at(t, r), "inside_rows": int((sig_tip.min(axis=1) < 0).sum()),
                     "pass": bool(sig_tip[r, k] >= 0)}

    need_clear = args.tool_radius + args.min_shaft_clearance
    lower, upper = distances_to_envelope(env, flange, tip, need_clear)
    row_lower = lower.min(axis=1)
    r = int(np.argmin(row_lower))
    k = int(np.argmin(lower[r]))
    min_sig_axis = min(float(segment_min_sigma(se, flange, tip).min()) for se in env)
    checks["shaft"] = {"clearance_m": float(row_lower[r] - args.tool_radius), "axis_distance_m": float(row_lower[r]),
                       "axis_distance_upper_m": float(upper[r, k]), "superellipsoid": k, **at(t, r),
                       "radius_m": args.tool_radius, "length_m": args.tool_length,
                       "required_clearance_m": args.min_shaft_clearance,
                       "rows_below_required": int((row_lower < need_clear).sum()),
                       "axis_min_sigma": min_sig_axis,
                       "pass": bool(row_lower[r] >= need_clear)}

    blocks = TriangleBlocks(tris) if tris is not None else None
    checks["links"] = check_links(env, links, frames, t, args.stride, args.link_spacing, blocks)

    if tris is not None:
        dt_, rt = blocks.min_distance(tip, tip)
        ds, rs = blocks.min_distance(flange, tip)
        checks["mesh"] = {"triangles": int(len(tris)), "tip_distance_m": dt_, "tip_row": rt, "tip_t": float(t[rt]),
                          "shaft_axis_distance_m": ds, "shaft_surface_distance_m": ds - args.tool_radius,
                          **at(t, rs), "pass": bool(dt_ > 0 and ds >= args.tool_radius)}

    checks["limits"] = limits
    ok = all(c["pass"] for c in checks.values())
    report = {"format": "fghocbf.trajectory_check", "version": 1, "rows": N,
              "inputs": {"csv": args.csv, "envelope": args.envelope, "mesh": args.mesh, "scale": args.scale,
                         "transform": transform.reshape(-1).tolist() if transform is not None else None,
                         "superellipsoids": len(env)},
              "checks": checks, "pass": ok}
    return report


def finite_json(v):
    """The report with every non-finite number as null (JSON has no inf or nan)."""
    if isinstance(v, dict):
        return {k: finite_json(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [finite_json(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def summary(rep):
    c = rep["checks"]
    parts = ["fk %.1e m" % c["fk"]["max_error_m"], "tip sigma %.4g" % c["tip"]["min_sigma"],
             "shaft clearance %.2f mm" % (1e3 * c["shaft"]["clearance_m"]),
             "links inside %d" % c["links"]["inside_samples"]]
    if "mesh" in c:
        parts.append("mesh tip %.2f mm shaft %.2f mm" % (1e3 * c["mesh"]["tip_distance_m"],
                                                         1e3 * c["mesh"]["shaft_surface_distance_m"]))
    L = c["limits"]
    parts.append("worst limit %s %.4g" % (L["worst"], L["worst_ratio"]))
    failed = [k for k, v in c.items() if not v["pass"]]
    return "%s: %s: %s%s" % (PROG, "pass" if rep["pass"] else "FAIL", ", ".join(parts),
                             "" if not failed else " (failed: %s)" % " ".join(failed))


def write_atomic(path, text):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".check_trajectory.", dir=d)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


# ---------------------------------------------------------------------------------------------
# Self-test: the geometry against brute force on seeded random cases, FK against panda.json


def self_test(args):
    if np is None:
        raise InputError("numpy is missing (Debian: apt-get install python3-numpy)")
    rng = np.random.default_rng(7)
    panda = read_panda(args.panda)
    fails = []
    F = dh_frames(panda["q_ready"][None], panda["dh"])[6][0]
    p = F[:3, 3] + FLANGE_D * F[:3, 2]
    e = float(np.abs(p - panda["flange_ready"]).max())
    (fails.append if e > 1e-6 else lambda x: None)("fk: flange at q_ready off by %g m" % e)
    print("fk: flange at q_ready %s, panda.json %s" % (np.round(p, 6).tolist(), panda["flange_ready"].tolist()))
    # super-ellipsoid distance: lower <= the nearest of dense surface samples, converged gap
    S, M, AA, BB = [], [], [], []
    for case in range(120):
        S.append(rng.uniform(0.002, 0.05, 3))
        M.append(2.0 * rng.choice([1.0, 1.5, 2.0, 3.0, 4.0]))
        AA.append(rng.normal(0, 0.06, 3))
        BB.append(AA[-1] + rng.normal(0, 0.05, 3) * (case % 3 != 0))
    S, M, AA, BB = map(np.array, (S, M, AA, BB))
    lo, up = segment_distance(S, M, AA, BB)
    worst_gap, worst_below, outside = 0.0, -math.inf, 0
    for k in range(len(S)):
        E = AA[k] + np.linspace(0, 1, 200)[:, None] * (BB[k] - AA[k])
        if ((np.abs(E / S[k]) ** M[k]).sum(-1) <= 1).any():
            if lo[k] > 0:
                fails.append("segment distance: case %d enters but lower %g > 0" % (k, lo[k]))
            continue
        outside += 1
        _, X = support(S[k], M[k], normalise(rng.normal(size=(4000, 3))))
        d = math.inf
        for j in range(0, len(X), 2000):
            d = min(d, np.sqrt(((E[:, None, :] - X[None, j:j + 2000, :]) ** 2).sum(-1)).min())
        worst_below = max(worst_below, float(lo[k] - d))
        worst_gap = max(worst_gap, float(up[k] - lo[k]))
        if lo[k] > d + 1e-12 or not up[k] - lo[k] <= 1e-9:
            fails.append("segment distance: case %d lower %.9g upper %.9g sampled %.9g" % (k, lo[k], up[k], d))
    print("super-ellipsoid distance: %d cases apart, max(lower - sampled) %.3g m, max gap %.3g m"
          % (outside, worst_below, worst_gap))
    # triangle distances against dense sampling
    worst = 0.0
    for case in range(60):
        T = rng.normal(0, 0.05, (1, 3, 3))
        A = rng.normal(0, 0.05, 3)
        B = A + rng.normal(0, 0.05, 3) * (case % 4 != 0)
        d = float(segment_triangle_dist(A, B, T[:, 0], T[:, 1], T[:, 2])[0])
        g = np.linspace(0, 1, 121)
        u, v = np.meshgrid(g, g)
        keep = (u + v) <= 1
        S = T[0, 0] + u[keep][:, None] * (T[0, 1] - T[0, 0]) + v[keep][:, None] * (T[0, 2] - T[0, 0])
        E = A + np.linspace(0, 1, 301)[:, None] * (B - A)
        ds = math.inf
        for j in range(0, len(S), 1000):
            ds = min(ds, np.sqrt(((E[:, None, :] - S[None, j:j + 1000, :]) ** 2).sum(-1)).min())
        h = (np.linalg.norm(T[0, 1] - T[0, 0]) + np.linalg.norm(T[0, 2] - T[0, 0])) / 120 + np.linalg.norm(B - A) / 300
        worst = max(worst, d - ds)
        if d > ds + 1e-12 or d < ds - h:
            fails.append("segment-triangle: case %d exact %.9g sampled %.9g (resolution %.3g)" % (case, d, ds, h))
    print("segment-triangle distance: 60 cases, max(exact - sampled) %.3g m" % worst)
    # inside a closed mesh by ray parity: the octahedron |x| + |y| + |z| <= 1
    V = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=float)
    oct_tris = []
    for sx in (0, 3):
        for sy in (1, 4):
            for sz in (2, 5):
                tri = [V[sx], V[sy], V[sz]]
                if np.dot(np.cross(tri[1] - tri[0], tri[2] - tri[0]), sum(tri)) < 0:
                    tri = [tri[0], tri[2], tri[1]]
                oct_tris.append(tri)
    P = rng.uniform(-1.2, 1.2, (4000, 3))
    g = np.abs(P).sum(1)
    P, g = P[np.abs(g - 1) > 1e-6], g[np.abs(g - 1) > 1e-6]
    wrong = int((TriangleBlocks(np.array(oct_tris)).inside(P) != (g < 1)).sum())
    if wrong:
        fails.append("inside: %d of %d points wrong on the octahedron" % (wrong, len(P)))
    print("inside a closed mesh: %d points against the octahedron, %d wrong" % (len(P), wrong))
    links = read_link_meshes(args.links)
    for i, L in enumerate(links, 1):  # the vertex check's resolution: a surface point is within
        v, t = L["v"], L["t"]         # half the longest edge of a vertex
        e = np.concatenate([np.linalg.norm(v[t[:, a]] - v[t[:, b]], axis=1) for a, b in ((0, 1), (1, 2), (2, 0))])
        print("link%d: %d vertices, %d triangles, edge median %.2f mm, 99th percentile %.2f mm, longest %.2f mm"
              % (i, len(v), len(t), 1e3 * np.median(e), 1e3 * np.percentile(e, 99), 1e3 * e.max()))
    for f in fails:
        print("FAIL: " + f)
    print("self-test: %s" % ("pass" if not fails else "%d failures" % len(fails)))
    return 0 if not fails else 1


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(message)


def main():
    ap = Parser(prog=PROG, description=__doc__.split("\n\n")[0],
                formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="?", help="safe trajectory CSV written by fg-filter (Franka)")
    ap.add_argument("--envelope", help="envelope JSON (super-ellipsoids)")
    ap.add_argument("--mesh", help="blade mesh (binary or ASCII STL) for the exact distances")
    ap.add_argument("--scale", type=float, default=1.0, help="multiply mesh coordinates (default 1)")
    ap.add_argument("--transform", nargs="+", help="rigid transform after scaling: 12 or 16 numbers, row-major")
    ap.add_argument("--tool-length", type=float, default=0.10, help="flange to tip along z7 (m, default 0.10)")
    ap.add_argument("--tool-radius", type=float, default=0.004, help="endoscope radius (m, default 0.004)")
    ap.add_argument("--min-shaft-clearance", type=float, default=0.001,
                    help="required clearance of the shaft's surface to the envelope (m, default 0.001)")
    ap.add_argument("--fk-tolerance", type=float, default=1e-6,
                    help="own FK tip against the written x,y,z (m, default 1e-6)")
    ap.add_argument("--stride", type=int, default=1,
                    help="link vertices at every STRIDE-th row, then every row near the worst (default 1: all)")
    ap.add_argument("--link-spacing", type=float, default=0.002,
                    help="link surfaces sampled at the vertices and a grid of at most this edge (m, default 0.002)")
    ap.add_argument("--panda", default=DEFAULT_PANDA, help="panda.json (DH table, limits)")
    ap.add_argument("--links", default=DEFAULT_LINKS, help="folder of link1..7.fgm")
    ap.add_argument("-o", "--output", default="-", help="JSON report (default stdout)")
    ap.add_argument("--self-test", action="store_true", help="check the geometry and FK against brute force; exit 0/1")
    try:
        args = ap.parse_args()
        if args.self_test:
            return self_test(args)
        if not args.csv or not args.envelope:
            raise InputError("expected SAFE.csv and --envelope ENV.json")
        rep = run(args)
        text = json.dumps(finite_json(rep), indent=1, sort_keys=False, allow_nan=False) + "\n"
        if args.output == "-":
            sys.stdout.write(text)
        else:
            write_atomic(args.output, text)
        print(summary(rep), file=sys.stderr)
        return 0 if rep["pass"] else 1
    except InputError as e:
        print("%s: error: %s" % (PROG, e), file=sys.stderr)
        return 2
    except (MemoryError, RecursionError, OSError, ValueError, OverflowError) as e:
        print("%s: error: %s" % (PROG, str(e).splitlines()[0] if str(e) else type(e).__name__), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
