#!/usr/bin/python3
"""inspect_study.py: the inspection job on cases that are not in the repository.

    scripts/inspect_study.py [--cases N] [--seed S] [--bin build/bin] [--out DIR] [--keep] [--max-exponent N]

For each case (seeded: case i uses seed S * 1000 + i; the meshes alternate, rotor37_sector5
first, then hecc_impeller_sector3):
  placement  the sector as in pipelines/inspect.mk (engine axis along world y, the sector's middle
             radial direction up, its outer rim near (0.55, 0, 0.28) m), then turned about the
             approach axis by up to +-30 deg, the approach axis (the tool axis) tilted by up to
             15 deg, and moved by up to +-3 cm per axis: one 3 x 4 transform;
  envelope   fg-sample --transform | fg-cluster -k 6 --k-per-part | fg-fit, checked by
             fg-verify --transform with the same transform and --require-coverage 1.0 (accepted);
  targets    `fg-verify query` passages in the placed frame (centrelines along the approach axis):
             two reachable targets at random depths (20-55 % of a centreline from its outer end) and
             sideways offsets (up to 40 % of the free half-width) in two random passages, each
             checked here to keep the tip, the shaft along its straight approach, and the wrist
             more than the filter's clearances (+1 mm) outside the envelope; the wrist: the fitted
             capsules of links 6 and 7 the filter guards (libsafety/src/franka_bodies.cpp), which
             joint 7 turns about the tool axis, swept around that axis (every turn) and along the
             approach; and one blocked target, a centreline point moved to 2 mm from a blade
             (inside the grown envelope); a placement with no reachable target is drawn again;
  reference  from a start entry: per target a straight approach along the chord from the
             passage's outer station (tool axis along it), 1 s settle, its dwell, the way back,
             and across to the next entry; random dwells of 0.2-10 s (log-uniform) at the start,
             at each target, between the moves and at the end; the same reference without any
             dwell (one row where each was) for the dwell comparison;
  runs       fg-filter --method fg-hocbf and hocbf on the reference with dwells and on the one
             without (--tracking decoupled unless --tracking paper is given);
  checks     independently of the project's C++ (scripts/check_trajectory.py: own CSV/JSON/STL
             readers, own forward kinematics from the q columns, exact distances): every reachable
             target within 1 mm of the tip over its whole dwell for fg-hocbf; the blocked one
             reported missed with reason "inside the grown envelope" and fg-filter exit 1; the tip,
             the shaft and the link meshes never inside the envelope, the shaft's surface >= 1 mm
             outside it, no limit above 1; the tip's path with dwells within 1 mm of the path
             without (both ways: the largest distance from a point of either path to the other),
             and the same for hocbf, and fg-hocbf's difference within 1 mm of hocbf's (hocbf has
             no guidance: what is left of the difference there is the tip's tracking, which with
             --tracking paper lags by mm, so that without a dwell the tip does not reach the
             rests). A case passes when every check holds.
Prints a table per case and a summary line; exit 0 when every case passes, 1 otherwise, 2 on a
set-up error. Needs numpy (/usr/bin/python3 on Debian). Results: docs/inspection.md.
"""
import argparse
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ in scripts/
import check_trajectory as ct  # noqa: E402
import numpy as np  # noqa: E402

MESHES = ["rotor37_sector5", "hecc_impeller_sector3"]
TOOL_RADIUS, TOOL_LENGTH, BODY_CLEARANCE = 0.003, 0.10, 0.001
TOOL = ["--tool-radius", str(TOOL_RADIUS), "--tool-length", str(TOOL_LENGTH)]
RATE = 100.0
SPEED = 0.05       # m/s, mean speed of a move
STANDOFF = 0.03    # m outside the passage's outer station
SETTLE = 1.0       # s at rest before a target's dwell


def fail(msg):
    print("inspect_study: error: " + msg, file=sys.stderr)
    sys.exit(2)


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def approach(point, outer):
    """The approach to a target at `point` whose passage opens at `outer`: its axis (unit, the
    tool axis) and its entry, STANDOFF outside the outer station along it."""
    axis = unit(point - outer)
    return axis, outer - axis * STANDOFF


def rot(axis, ang):
    a = unit(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K


def placement(mesh_path, rng):
    """A random placement (3 x 4, row-major) of the sector and its approach axis (world)."""
    tris = ct.read_stl(mesh_path, 1.0, None)
    v = np.asarray(tris).reshape(-1, 3)
    r = np.hypot(v[:, 0], v[:, 1])
    outer = v[r > r.max() - 0.03]
    phi = math.atan2(outer[:, 1].mean(), outer[:, 0].mean())
    u = np.array([math.cos(phi), math.sin(phi), 0.0])        # the middle radial direction
    z = np.array([0.0, 0.0, 1.0])                            # the engine axis
    R0 = np.stack([np.cross(z, u), z, u])                    # rows: (z x u, z, u) -> (x, y, z)
    anchor = u * r.max() + z * outer[:, 2].mean()             # the outer rim, middle blade
    spin = rng.uniform(-30, 30)
    tilt, tilt_dir = rng.uniform(0, 15), rng.uniform(0, 360)
    R = rot([math.cos(math.radians(tilt_dir)), math.sin(math.radians(tilt_dir)), 0], math.radians(tilt)) \
        @ rot([0, 0, 1], math.radians(spin)) @ R0
    where = np.array([0.55, 0.0, 0.28]) + np.array([rng.uniform(-0.03, 0.03) for _ in range(3)])
    t = where - R @ anchor
    T = np.hstack([R, t[:, None]])
    return T, R @ u, {"spin_deg": spin, "tilt_deg": tilt, "tilt_azimuth_deg": tilt_dir, "rim": where.tolist()}


class OutOfReach(RuntimeError):
    """fg-filter refused the reference: a row out of the arm's reach (the placement is redrawn)."""


def run(cmd, log, ok=(0,), stdin=None, stdout=None):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        start = f.tell()
        p = subprocess.run(["nice"] + cmd, stdin=stdin, stdout=stdout or f, stderr=f)
    if p.returncode == 2 and os.path.basename(cmd[0]) == "fg-filter":
        with open(log) as f:
            f.seek(start)
            if "out of the arm's reach" in f.read():
                raise OutOfReach("a reference row out of the arm's reach")
    if p.returncode not in ok:
        raise RuntimeError("%s exited %d (log %s)" % (os.path.basename(cmd[0]), p.returncode, log))
    return p.returncode


def centreline(passage):
    """The centreline outer end first: points, widths and the first blade's surface points."""
    cl = passage["centreline"][::-1] if passage["centreline"] else []
    return ([np.array(c["point"]) for c in cl], [c["width"] for c in cl],
            [np.array(c["on_blades"][0]) for c in cl], [np.array(c["on_blades"][1]) for c in cl])


def along(pts, f):
    """The point at fraction f of a polyline's length, and its segment index."""
    seg = [np.linalg.norm(pts[i + 1] - pts[i]) for i in range(len(pts) - 1)]
    goal, acc = f * sum(seg), 0.0
    for i, L in enumerate(seg):
        if acc + L >= goal or i == len(seg) - 1:
            u = 0.0 if L == 0 else min(1.0, max(0.0, (goal - acc) / L))
            return pts[i] + (pts[i + 1] - pts[i]) * u, i, u
        acc += L
    return pts[-1], len(pts) - 2, 1.0


def clear_of(env, A, B):
    lo, _ = ct.distances_to_envelope(env, np.atleast_2d(A), np.atleast_2d(B))
    return lo.min(axis=1)


FRANKA_BODIES = os.path.join(ROOT, "libsafety", "src", "franka_bodies.cpp")
SWEPT_LINKS = ("link6", "link7")  # joint 7 turns about the tool axis: both are rigid about it


def link_capsules(path=FRANKA_BODIES):
    """The fitted link capsules the filter guards (the table in franka_bodies.cpp, one source):
    a list of (name, frame 1..7, a, b, radius), segment ends in the link's own frame, metres."""
    num = r"(-?[0-9.]+)"
    pat = re.compile(r'BodyCapsule\{"(link\d[ab])", (\d), V\(%s, %s, %s\), V\(%s, %s, %s\), %s\}' % ((num,) * 7))
    with open(path) as f:
        text = f.read()
    caps = [(m.group(1), int(m.group(2)), np.array([float(x) for x in m.group(3, 4, 5)]),
             np.array([float(x) for x in m.group(6, 7, 8)]), float(m.group(9))) for m in pat.finditer(text)]
    if len(caps) != 14:
        raise RuntimeError("%s: expected 14 link capsules, found %d" % (path, len(caps)))
    return caps


def axis_profiles(panda, capsules, names=SWEPT_LINKS):
    """The capsules of links `names` in the tool's meridian coordinates: per capsule the axial
    offsets w (m, from the tip along the tool axis, < 0 behind it) and radial distances rho of
    its segment's two ends, and its radius. Frame 7's z is the tool axis and joint 7 turns about
    it, so links 6 and 7 are fixed relative to the axis up to a turn about it, whatever q is."""
    F = ct.dh_frames(np.zeros((1, 7)), panda["dh"])
    to7 = np.linalg.inv(F[6][0])
    out = []
    for name, frame, a, b, r in capsules:
        if name[:-1] not in names:
            continue
        ends = [(to7 @ F[frame - 1][0] @ np.append(e, 1.0))[:3] for e in (a, b)]
        w = np.array([e[2] - ct.FLANGE_D - TOOL_LENGTH for e in ends])
        rho = np.array([math.hypot(e[0], e[1]) for e in ends])
        out.append({"name": name, "w": w, "rho": rho, "radius": r})
    return out


def swept_support_min(nu, p, axis, L, prof):
    """min of nu . x over the capsule axis of `prof` swept around the tool axis (every turn about
    it) and along the approach (the tip from p - L axis to p): the tip at p - tau axis puts an end
    at p + (w - tau) axis + rho e, e any unit vector orthogonal to the axis. rho(s) along the
    segment is convex and w(s) linear, so the minimum over the segment is at an end.
    nu: N x 3 unit; returns N."""
    al = nu @ axis
    be = np.sqrt(np.maximum(1.0 - al * al, 0.0))
    ends = np.minimum(prof["w"][0] * al - prof["rho"][0] * be, prof["w"][1] * al - prof["rho"][1] * be)
    return nu @ p + np.minimum(0.0, -L * al) + ends


def swept_bound(nu, se, p, axis, L, prof):
    """A lower bound of the distance between that swept set and the super-ellipsoid se (world),
    for every unit nu (a separating direction): min over the set of nu . x minus se's support."""
    h, _ = ct.support(np.tile(se["s"], (len(nu), 1)), np.full(len(nu), se["m"]), nu @ se["R"])
    return swept_support_min(nu, p, axis, L, prof) - (nu @ se["c"] + h)


def swept_clearance(se, p, axis, L, prof, enough=np.inf, iters=40):
    """The best bound of swept_bound: the best of the axes and of the directions from se's
    centre to the set's points nearest it, then a compass search on the sphere (step halved when
    nothing improves), stopped once the bound reaches `enough`. Any nu gives a true lower bound,
    so a poor search only makes the check stricter."""
    perp = (se["c"] - p) - ((se["c"] - p) @ axis) * axis
    e = perp / max(np.linalg.norm(perp), 1e-300)
    cands = [np.eye(3), -np.eye(3), se["R"].T, -se["R"].T]
    for k in range(2):
        for tau in (0.0, L):
            x = p + (prof["w"][k] - tau) * axis + prof["rho"][k] * e
            cands.append(ct.normalise(np.atleast_2d(x - se["c"])))
    cand = np.vstack(cands)
    v = swept_bound(cand, se, p, axis, L, prof)
    nu, best = cand[np.argmax(v)], v.max()
    step = 0.25
    for _ in range(iters):
        if best >= enough:
            break
        t1 = ct.normalise(np.cross(nu, [1.0, 0, 0] if abs(nu[0]) < 0.9 else [0, 1.0, 0]))
        t2 = np.cross(nu, t1)
        c = ct.normalise(np.stack([nu + step * t for t in (t1, -t1, t2, -t2)]))
        vc = swept_bound(c, se, p, axis, L, prof)
        if vc.max() > best:
            nu, best, step = c[np.argmax(vc)], vc.max(), min(step * 1.5, 0.5)
        else:
            step *= 0.5
    return best


def wrist_clear(env, p, axis, L, profiles, margin):
    """Whether every capsule of `profiles`, swept around the tool axis and along the approach,
    keeps its radius + `margin` (m) from every super-ellipsoid of env."""
    for prof in profiles:
        need = prof["radius"] + margin
        for se in env:
            if swept_clearance(se, p, axis, L, prof, need) < need:
                return False
    return True


class NoReachableTarget(RuntimeError):
    """No candidate in a placement's passages passed the reach checks (the placement is redrawn)."""


def choose_targets(env, passages, rng, profiles, n_reach=2):
    """Two reachable targets (distinct passages when there are two) and one blocked one; each:
    point, outer station (the approach's chord from it), passage index, blocked flag. Reachable:
    the tip, the shaft along its straight approach and the wrist (`profiles`, wrist_clear) keep
    their clearances + 1 mm from the envelope."""
    usable = [k for k, p in enumerate(passages) if len(p["centreline"]) >= 3]
    if not usable:
        raise RuntimeError("no passage with a centreline")
    need_tip = TOOL_RADIUS + BODY_CLEARANCE + 0.001
    need_shaft = TOOL_RADIUS + BODY_CLEARANCE + 0.001
    goals, tries = [], 0
    order = usable[:]
    rng.shuffle(order)
    while len(goals) < n_reach and tries < 400:
        k = order[len(goals) % len(order)] if tries < 200 else rng.choice(usable)
        tries += 1
        pts, widths, on_a, on_b = centreline(passages[k])
        f = rng.uniform(0.2, 0.55)
        c, i, u = along(pts, f)
        a = on_a[i] + (on_a[i + 1] - on_a[i]) * u
        b = on_b[i] + (on_b[i + 1] - on_b[i]) * u
        side = rng.uniform(-0.4, 0.4)  # towards blade a (< 0) or b (> 0), of the half-width
        p = c + (b - c) * side if side > 0 else c + (a - c) * (-side)
        axis, entry = approach(p, pts[0])
        if clear_of(env, p, p)[0] < need_tip:
            continue
        if clear_of(env, entry - axis * TOOL_LENGTH, p)[0] < need_shaft:  # the shaft along the whole approach
            continue
        if not wrist_clear(env, p, axis, np.linalg.norm(p - entry), profiles, BODY_CLEARANCE + 0.001):
            continue
        goals.append({"point": p, "outer": pts[0], "passage": k, "blocked": False, "depth": f, "side": side})
    if len(goals) < n_reach:
        raise NoReachableTarget("no reachable target found in %d tries" % tries)
    k = rng.choice(usable)
    pts, widths, on_a, on_b = centreline(passages[k])
    f = rng.uniform(0.3, 0.5)
    c, i, u = along(pts, f)
    a = on_a[i] + (on_a[i + 1] - on_a[i]) * u
    p = a + unit(c - a) * 0.002  # 2 mm from blade a's surface: inside the tip's grown set
    goals.append({"point": p, "outer": pts[0], "passage": k, "blocked": True, "depth": f, "side": None})
    return goals


def minjerk(u):
    return u ** 3 * (10 - 15 * u + 6 * u * u)


def reference(goals, rng, dwells=True, plan=None, longest=10.0):
    """Rows (t, p, axis, target). plan: the dwell lengths to use (drawn when None, log-uniform
    from 0.2 s to `longest`)."""
    draw = lambda: math.exp(rng.uniform(math.log(0.2), math.log(longest)))  # noqa: E731
    if plan is None:
        plan = {"start": draw(), "end": draw(), "target": [draw() for _ in goals],
                "between": [draw() for _ in range(len(goals) - 1)]}
    rows = []
    t = [0.0]

    def hold(p, ax, seconds, k):
        n = max(1, int(round(seconds * RATE))) if dwells else 1
        for _ in range(n):
            rows.append((t[0], p, ax, k))
            t[0] += 1.0 / RATE

    def move(p0, p1, ax0, ax1):
        T = max(0.5, np.linalg.norm(p1 - p0) / SPEED)
        n = max(2, int(round(T * RATE)))
        for i in range(n):
            s = minjerk(i / n)
            rows.append((t[0], p0 + (p1 - p0) * s, unit(ax0 * (1 - s) + ax1 * s), 0))
            t[0] += 1.0 / RATE

    prev = None
    for k, g in enumerate(goals, start=1):
        axis, entry = approach(g["point"], g["outer"])
        if prev is None:
            hold(entry, axis, plan["start"], 0)
        else:
            hold(prev[0], prev[1], plan["between"][k - 2], 0)
            move(prev[0], entry, prev[1], axis)
        move(entry, g["point"], axis, axis)
        if dwells:
            hold(g["point"], axis, SETTLE, 0)
        hold(g["point"], axis, plan["target"][k - 1], k)
        move(g["point"], entry, axis, axis)
        prev = (entry, axis)
    hold(prev[0], prev[1], plan["end"], 0)
    return rows, plan


def write_reference(rows, path):
    with open(path, "w") as f:
        f.write("t,x,y,z,ax,ay,az,target\n")
        for tt, p, ax, k in rows:
            f.write("%r,%r,%r,%r,%r,%r,%r,%d\n" % (round(tt, 9), *[float(x) for x in p], *[float(x) for x in ax], k))


def tip_path(csv_path, panda):
    """A filter output's times, the tip from its q columns (own kinematics) and its reference
    points (the xr,yr,zr columns)."""
    cols = ct.read_csv(csv_path, ["t"] + ["q%d" % i for i in range(1, 8)] + ["xr", "yr", "zr"])
    q = np.stack([cols["q%d" % i] for i in range(1, 8)], 1)
    F7 = ct.dh_frames(q, panda["dh"])[6]
    z7 = F7[:, :3, 2]
    return cols["t"], F7[:, :3, 3] + (ct.FLANGE_D + TOOL_LENGTH) * z7, np.stack([cols["xr"], cols["yr"], cols["zr"]], 1)


def excursion_mask(R, goals):
    """Per sample of a filter output, R its reference points: whether the point is on a blocked
    target's excursion, the straight approach from its entry (excluded) to the target, the rests
    there and the way back."""
    mask = np.zeros(len(R), bool)
    for g in goals:
        if not g["blocked"]:
            continue
        _, a = approach(g["point"], g["outer"])
        ab = g["point"] - a
        s = ((R - a) @ ab) / (ab @ ab)
        off = np.linalg.norm(a + np.clip(s, 0, 1)[:, None] * ab - R, axis=1)
        mask |= (s > 1e-3) & (off < 1e-6)
    return mask


def path_distance(P, Q, step=5):
    """The largest distance from a point of P (every step-th) to the polyline Q."""
    A, B = Q[:-1], Q[1:]
    AB = B - A
    L = np.maximum((AB * AB).sum(1), 1e-300)
    worst = 0.0
    for p in P[::step]:
        u = np.clip(((p - A) * AB).sum(1) / L, 0, 1)
        d = np.linalg.norm(A + AB * u[:, None] - p, axis=1).min()
        worst = max(worst, d)
    return worst


def one_case(i, seed, args, panda):
    """Case i; a placement whose reference the arm cannot reach, or with no reachable target, is
    drawn again (up to 6 times, the same random stream going on), the count in res["placements"]."""
    rng = random.Random(seed * 1000 + i)
    for attempt in range(1, 7):
        try:
            res = one_placement(i, seed, args, panda, rng)
        except (OutOfReach, NoReachableTarget) as e:
            print("case %d: placement %d redrawn: %s" % (i, attempt, e), file=sys.stderr)
            continue
        res["placements"] = attempt
        return res
    raise RuntimeError("6 placements out of the arm's reach or without a reachable target")


def one_placement(i, seed, args, panda, rng):
    mesh_name = MESHES[i % len(MESHES)]
    mesh = os.path.join(ROOT, "testdata", mesh_name + ".stl")
    d = os.path.join(args.out, "case%02d" % i)
    os.makedirs(d, exist_ok=True)
    log = os.path.join(d, "log.txt")
    open(log, "w").close()
    T, approach, pl = placement(mesh, rng)
    tr = ",".join(repr(float(x)) for x in T.reshape(-1))
    B = lambda tool: os.path.join(args.bin, tool)  # noqa: E731
    env_path = os.path.join(d, "envelope.json")
    envelope_args = ["--max-exponent", repr(args.max_exponent)] if args.max_exponent else []
    cloud = os.path.join(d, "cloud.xyz")
    sseed = str(rng.randrange(1, 10 ** 6))
    with open(cloud, "w") as f:
        run([B("fg-sample"), mesh, "--transform", tr, "--mesh-vertices", "--max-edge", "0.002", "--seed", sseed, "-q"],
            log, stdout=f)
    with open(cloud) as f:
        clustered = os.path.join(d, "clusters.txt")
        with open(clustered, "w") as g:
            run([B("fg-cluster"), "-k", "6", "--k-per-part", "--alpha", "search", "--seed", sseed, "-q"] +
                envelope_args, log, stdin=f, stdout=g)
    with open(clustered) as f:
        run([B("fg-fit"), "-q", "-o", env_path] + envelope_args, log, stdin=f)
    verify_rc = run([B("fg-verify"), "--mesh", mesh, "--transform", tr, "--envelope", env_path, "--seed", sseed,
                     "-q", "--require-coverage", "1.0", "-r", os.path.join(d, "verify.json")], log, ok=(0, 1))
    qpath = os.path.join(d, "passages.json")
    run([B("fg-verify"), "query", "--mesh", mesh, "--transform", tr, "--envelope", env_path,
         "--axis", ",".join(repr(float(x)) for x in approach), "--stations", "15", "-q", "-r", qpath], log)
    env = ct.read_envelope(env_path)
    passages = json.load(open(qpath))["passages"]
    goals = choose_targets(env, passages, rng, axis_profiles(panda, link_capsules()), 1 if args.quick else 2)
    rows, dplan = reference(goals, rng, True, None, 0.6 if args.quick else 10.0)
    rows0, _ = reference(goals, rng, False, dplan)
    ref, ref0 = os.path.join(d, "reference.csv"), os.path.join(d, "reference-nodwell.csv")
    write_reference(rows, ref)
    write_reference(rows0, ref0)
    runs = {}
    todo = [("fg-hocbf", "fg-hocbf", ref), ("hocbf", "hocbf", ref), ("fg-hocbf-nodwell", "fg-hocbf", ref0),
            ("hocbf-nodwell", "hocbf", ref0)]
    for name, method, r in todo:
        out = os.path.join(d, "safe-%s.csv" % name)
        rep = os.path.join(d, "report-%s.json" % name)
        t0 = time.time()
        extra = ["--allow-unfinished"] if name.endswith("nodwell") else []
        rc = run([B("fg-filter"), "--envelope", env_path, "--method", method, *TOOL, "-q", r, "-o", out,
                  "--report", rep, "--tracking", args.tracking, *extra], log, ok=(0, 1))
        runs[name] = {"rc": rc, "report": json.load(open(rep)), "csv": out, "seconds": time.time() - t0}
    checks = {}
    for name in ("fg-hocbf", "hocbf") if args.check_hocbf else ("fg-hocbf",):
        cj = os.path.join(d, "check-%s.json" % name)
        run([sys.executable, os.path.join(HERE, "check_trajectory.py"), runs[name]["csv"], "--envelope", env_path,
             *TOOL, "--stride", str(args.stride), "-o", cj], log, ok=(0, 1))
        checks[name] = json.load(open(cj))
    # The real blade triangles (check_trajectory.py's exact distances), at every --mesh-stride-th row:
    # the tip and the shaft's surface.
    tris = ct.read_stl(mesh, 1.0, ct.parse_transform([tr]))
    blocks = ct.TriangleBlocks(tris)
    cols = ct.read_csv(runs["fg-hocbf"]["csv"], ["t"] + ["q%d" % i for i in range(1, 8)])
    q = np.stack([cols["q%d" % i] for i in range(1, 8)], 1)[::args.mesh_stride]
    F7 = ct.dh_frames(q, panda["dh"])[6]
    flange = F7[:, :3, 3] + ct.FLANGE_D * F7[:, :3, 2]
    tipm = flange + TOOL_LENGTH * F7[:, :3, 2]
    mesh_tip, _ = blocks.min_distance(tipm, tipm)
    mesh_shaft, _ = blocks.min_distance(flange, tipm)
    # Targets, independently: the tip from q over each target's dwell rows (the reference's).
    t, tip, ref = tip_path(runs["fg-hocbf"]["csv"], panda)
    res = {"case": i, "seed": seed * 1000 + i, "mesh": mesh_name, "placement": pl, "transform": tr,
           "dwells": dplan, "verify_rc": verify_rc, "targets": [], "mesh_stride": args.mesh_stride}
    rep_targets = {tg["id"]: tg for tg in runs["fg-hocbf"]["report"]["task"]["targets"]}
    for k, g in enumerate(goals, start=1):
        times = [r[0] for r in rows if r[3] == k]
        sel = (t >= min(times) - 1e-9) & (t <= max(times) + 1e-9)
        dist = np.linalg.norm(tip[sel] - g["point"], axis=1)
        rt = rep_targets.get(k, {})
        res["targets"].append({"id": k, "blocked": g["blocked"], "passage": g["passage"], "depth": g["depth"],
                               "side": g["side"], "dwell": max(times) - min(times),
                               "worst_in_dwell_m": float(dist.max()) if len(dist) else float("inf"),
                               "reported_reached": rt.get("reached"), "reason": rt.get("reason")})
    _, tip0, ref0 = tip_path(runs["fg-hocbf-nodwell"]["csv"], panda)
    res["path_with_to_without_m"] = path_distance(tip, tip0)
    res["path_without_to_with_m"] = path_distance(tip0, tip)
    # The same outside the blocked target's excursion: there the tip rests against the grown
    # envelope while the reference pulls on, so a dwell lets it settle further along the barrier.
    m, m0 = excursion_mask(ref, goals), excursion_mask(ref0, goals)
    res["path_outside_blocked_m"] = max(path_distance(tip[~m], tip0), path_distance(tip0[~m0], tip))
    # The same for hocbf (no guidance): what the tip's tracking lag alone makes of the dwells.
    _, th, _ = tip_path(runs["hocbf"]["csv"], panda)
    _, th0, _ = tip_path(runs["hocbf-nodwell"]["csv"], panda)
    res["hocbf_path_difference_m"] = max(path_distance(th, th0), path_distance(th0, th))
    res["runs"] = {n: {"rc": r["rc"], "seconds": r["seconds"], "collision_free": r["report"]["collision_free"],
                       "within_limits": r["report"]["within_limits"],
                       "plan_notes": r["report"].get("plan_notes", []),
                       "reached": "%d/%d" % (sum(1 for x in r["report"]["task"]["targets"] if x["reached"]),
                                             len(r["report"]["task"]["targets"]))} for n, r in runs.items()}
    res["checks"] = {}
    for n, c in checks.items():
        cc = c["checks"]
        res["checks"][n] = {"pass": c["pass"], "tip_inside_rows": cc["tip"]["inside_rows"],
                            "tip_to_envelope_m": cc["tip"]["distance_m"],
                            "shaft_clearance_m": cc["shaft"]["clearance_m"],
                            "links_inside": cc["links"]["inside_samples"], "links_pass": cc["links"]["pass"],
                            "limits_worst": "%s %.3f" % (cc["limits"]["worst"], cc["limits"]["worst_ratio"]),
                            "limits_pass": cc["limits"]["pass"],
                            "shaft_to_mesh_m": (mesh_shaft - TOOL_RADIUS) if n == "fg-hocbf" else None,
                            "tip_to_mesh_m": mesh_tip if n == "fg-hocbf" else None}
    judge(res)
    return res


def judge(res):
    """The case's verdicts (what the inspection job must show), in res["verdicts"], and res["pass"]."""
    v = {}
    reach = [tg for tg in res["targets"] if not tg["blocked"]]
    blk = [tg for tg in res["targets"] if tg["blocked"]]
    v["reachable targets within 1 mm over the dwell (fg-hocbf, from q)"] = all(
        tg["worst_in_dwell_m"] <= 1e-3 and tg["reported_reached"] for tg in reach)
    v["blocked target missed, reason, exit 1"] = all(
        not tg["reported_reached"] and tg["reason"] == "inside the grown envelope" for tg in blk) and \
        res["runs"]["fg-hocbf"]["rc"] == 1
    c = res["checks"]["fg-hocbf"]
    v["tip, shaft, links outside; shaft >= 1 mm; limits (checker)"] = (
        c["tip_inside_rows"] == 0 and c["links_pass"] and c["shaft_clearance_m"] >= 1e-3 and c["limits_pass"])
    dwell = max(res["path_with_to_without_m"], res["path_without_to_with_m"])
    res["dwell_strict"] = bool(dwell <= 1e-3)
    v["dwells: fg-hocbf's path with dwells within 1 mm of its path without"] = res["dwell_strict"]
    v["dwells: fg-hocbf's path difference within 1 mm of hocbf's (guidance unchanged by dwells)"] = \
        dwell <= res["hocbf_path_difference_m"] + 1e-3
    v["fg-verify --transform accepted"] = res["verify_rc"] == 0
    res["verdicts"] = {k: bool(x) for k, x in v.items()}
    res["pass"] = all(res["verdicts"].values())


def table(res):
    mm = lambda x: "-" if x is None else "%.2f" % (1e3 * x)  # noqa: E731
    pl = res["placement"]
    out = ["### case %d (seed %d): %s, spin %.1f deg, tilt %.1f deg (azimuth %.0f), rim at [%.3f, %.3f, %.3f] m%s"
           % (res["case"], res["seed"], res["mesh"], pl["spin_deg"], pl["tilt_deg"], pl["tilt_azimuth_deg"],
              *pl["rim"], "" if res.get("placements", 1) == 1 else
              " (placement %d: the earlier ones out of the arm's reach)" % res["placements"]),
           "", "dwells (s): start %.2f, targets %s, between %s, end %.2f" % (
               res["dwells"]["start"], ", ".join("%.2f" % x for x in res["dwells"]["target"]),
               ", ".join("%.2f" % x for x in res["dwells"]["between"]), res["dwells"]["end"]), "",
           "| target | passage | depth | side | dwell (s) | worst tip distance in dwell (mm, from q) | reported | reason |",
           "|---|---|---|---|---|---|---|---|"]
    for tg in res["targets"]:
        out.append("| %d%s | %d | %.2f | %s | %.2f | %s | %s | %s |" % (
            tg["id"], " (blocked)" if tg["blocked"] else "", tg["passage"], tg["depth"],
            "-" if tg["side"] is None else "%+.2f" % tg["side"], tg["dwell"], mm(tg["worst_in_dwell_m"]),
            "reached" if tg["reported_reached"] else "missed", tg["reason"] or "-"))
    out += ["", "| run | exit | tip inside rows | tip to envelope (mm) | shaft surface to envelope (mm) | "
                "shaft surface to mesh (mm, every %d-th row) | link samples inside | worst limit | checker |" % res["mesh_stride"], "|---|---|---|---|---|---|---|---|---|"]
    for n, c in res["checks"].items():
        out.append("| %s | %d | %d | %s | %s | %s | %d | %s | %s |" % (
            n, res["runs"][n]["rc"], c["tip_inside_rows"], mm(c["tip_to_envelope_m"]), mm(c["shaft_clearance_m"]),
            mm(c["shaft_to_mesh_m"]), c["links_inside"], c["limits_worst"], "pass" if c["pass"] else "FAIL"))
    out += ["", "fg-hocbf's tip path with dwells vs without: %.3f mm (with -> without), %.3f mm (without -> with), "
                "within 1 mm: %s; outside the blocked target's excursion %.3f mm; hocbf's: %.3f mm; "
                "fg-verify --transform exit %d" % (
                    1e3 * res["path_with_to_without_m"], 1e3 * res["path_without_to_with_m"],
                    "yes" if res["dwell_strict"] else "no", 1e3 * res["path_outside_blocked_m"],
                    1e3 * res["hocbf_path_difference_m"], res["verify_rc"])]
    for n in ("hocbf", "fg-hocbf-nodwell", "hocbf-nodwell"):
        r = res["runs"][n]
        out.append("%s: exit %d, targets reached (its report) %s, collision free %s, within limits %s" % (
            n, r["rc"], r["reached"], r["collision_free"], r["within_limits"]))
    notes = res["runs"]["fg-hocbf"]["plan_notes"]
    if notes:
        out.append("plan notes (fg-hocbf): " + "; ".join(notes))
    out.append("")
    for k, ok in res["verdicts"].items():
        out.append("- %s: %s" % (k, "yes" if ok else "**NO**"))
    out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=2, help="number of cases (default 2, about 15 min on 2 loaded cores)")
    ap.add_argument("--seed", type=int, default=1, help="case i uses seed SEED * 1000 + i (default 1)")
    ap.add_argument("--first", type=int, default=0, help="first case index (default 0)")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"), help="folder of the fg-* tools")
    ap.add_argument("--out", help="work folder (default: a temporary one, removed unless --keep)")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--json", help="also write every case's figures here")
    ap.add_argument("--mesh-stride", type=int, default=10,
                    help="the distances to the mesh triangles at every N-th row (default 10)")
    ap.add_argument("--quick", action="store_true",
                    help="a small case for the tool test: one reachable target and the blocked one, dwells of "
                         "0.2-0.6 s")
    ap.add_argument("--tracking", default="decoupled", choices=("paper", "decoupled"),
                    help="fg-filter --tracking for every run (default decoupled)")
    ap.add_argument("--check-hocbf", action="store_true", help="also check hocbf's run with check_trajectory.py")
    ap.add_argument("--max-exponent", type=float, default=0,
                    help="fg-cluster and fg-fit --max-exponent for the envelopes (default: the tools' own)")
    ap.add_argument("--stride", type=int, default=20,
                    help="check_trajectory.py --stride: the link meshes at every N-th row, then every row near the "
                         "closest ones (default 20)")
    a = ap.parse_args()
    if a.cases < 1:
        fail("--cases: must be >= 1")
    for tool in ("fg-sample", "fg-cluster", "fg-fit", "fg-verify", "fg-filter"):
        if not os.access(os.path.join(a.bin, tool), os.X_OK):
            fail("%s: no %s there (--bin)" % (a.bin, tool))
    tmp = a.out is None
    a.out = a.out or tempfile.mkdtemp(prefix="inspect_study.")
    panda = ct.read_panda(ct.DEFAULT_PANDA)
    results, failed = [], []
    print("# inspect_study.py --cases %d --seed %d%s\n" % (a.cases, a.seed, " --first %d" % a.first if a.first else ""))
    for i in range(a.first, a.first + a.cases):
        t0 = time.time()
        try:
            res = one_case(i, a.seed, a, panda)
        except (RuntimeError, ct.InputError) as e:
            res = {"case": i, "seed": a.seed * 1000 + i, "pass": False, "error": str(e)}
            print("### case %d (seed %d): ERROR: %s\n" % (i, a.seed * 1000 + i, e))
        else:
            print(table(res))
        res["seconds"] = time.time() - t0
        sys.stdout.flush()
        results.append(res)
        if not res["pass"]:
            failed.append(i)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(ct.finite_json(results), f, indent=1)
    n = len(results)
    reach = sum(1 for r in results for tg in r.get("targets", []) if not tg["blocked"])
    reached = sum(1 for r in results for tg in r.get("targets", [])
                  if not tg["blocked"] and tg["worst_in_dwell_m"] <= 1e-3 and tg["reported_reached"])
    worst_path = max([max(r["path_with_to_without_m"], r["path_without_to_with_m"]) for r in results
                      if "path_with_to_without_m" in r] or [float("nan")])
    worst_shaft = min([r["checks"]["fg-hocbf"]["shaft_clearance_m"] for r in results if "checks" in r] or [float("nan")])
    worst_h = max([r["hocbf_path_difference_m"] for r in results if "hocbf_path_difference_m" in r] or [float("nan")])
    strict = sum(1 for r in results if r.get("dwell_strict"))
    outside = sum(1 for r in results if r.get("path_outside_blocked_m", 1.0) <= 1e-3)
    print("summary: %d/%d cases pass (seed %d); reachable targets reached by fg-hocbf %d/%d; blocked targets "
          "reported missed %d/%d; fg-hocbf shaft surface >= %.2f mm from the envelope; dwell path difference "
          "<= %.3f mm (within 1 mm in %d/%d cases, outside the blocked target's excursion in %d/%d; hocbf's "
          "<= %.3f mm); %.0f s%s" % (
              n - len(failed), n, a.seed, reached, reach,
              sum(1 for r in results if r.get("verdicts", {}).get("blocked target missed, reason, exit 1")),
              n, 1e3 * worst_shaft, 1e3 * worst_path, strict, n, outside, n, 1e3 * worst_h,
              sum(r["seconds"] for r in results),
              "" if not failed else "; failing cases: %s" % ", ".join(map(str, failed))))
    if tmp and not a.keep:
        shutil.rmtree(a.out, ignore_errors=True)
    elif tmp:
        print("work folder: %s" % a.out)
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())
