#!/usr/bin/env python3
"""Robustness audit of the tools (docs/robustness.md "Audit"): fresh cases of every class the
contract covers, generated here from --seed (none of them is in testdata/malformed or in a fuzz
corpus), each run with a wall-clock limit, its peak RSS taken from wait4 (what /usr/bin/time -v
reports as "Maximum resident set size") and watched while it runs (killed past 1.5 GB).

  python3 scripts/audit.py --bin build/bin            # table, then every broken case
  python3 scripts/audit.py --bin /other/bin --seed 7  # the same classes, other cases
  python3 scripts/audit.py --bin build/bin --set new --seed 101  # the second set (scripts/audit_more.py)

A case keeps the promise when: it ends within its time limit, under 1 GiB peak RSS, by one of
its expected exit codes (or by the signal the case sends), with exactly one `error:` line on
exit 2 (never "internal error"), no temporary or partial output left in its output folder, and
its own check (same bytes as a reference run, an output that exists) holds. Exit code: 0 when
every case keeps it, 1 otherwise."""
import argparse, collections, json, os, random, re, resource, shutil, signal, struct, subprocess, sys, tempfile, time

GIB = 1 << 30
WATCH = 1536 << 20  # kill past this RSS (bytes): the machine is shared
Case = collections.namedtuple("Case", "cls name argv want stdin outdir check pre send timeout")


def case(cls, name, argv, want=(2,), stdin=None, outdir=None, check=None, pre=None, send=None, timeout=None):
    return Case(cls, name, [str(a) for a in argv], set(want), stdin, outdir, check, pre, send, timeout)


def rss_of(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def run(c, default_timeout):
    """(verdict, detail, exit or -signal, seconds, peak KB)."""
    if c.outdir:
        shutil.rmtree(c.outdir, ignore_errors=True)
        os.makedirs(c.outdir)
    limit = c.timeout or default_timeout
    stdin = subprocess.DEVNULL
    if c.stdin == "closed":
        stdin = None
    elif c.stdin:
        stdin = open(c.stdin, "rb")
    err = tempfile.TemporaryFile()
    out = tempfile.TemporaryFile()

    def pre():
        os.setsid()
        if c.stdin == "closed":
            os.close(0)
        if c.pre:
            c.pre()
    t0 = time.monotonic()
    p = subprocess.Popen(c.argv, stdin=stdin, stdout=out, stderr=err, preexec_fn=pre, close_fds=True)
    killed, sent = None, None
    while True:
        pid, status, ru = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        el = time.monotonic() - t0
        if c.send and sent is None and el >= c.send[1]:
            os.kill(p.pid, c.send[0])
            sent = c.send[0]
        if el > limit and not killed:
            killed = "hang"
            os.killpg(p.pid, signal.SIGKILL)
        elif rss_of(p.pid) > WATCH and not killed:
            killed = ">1GB"
            os.killpg(p.pid, signal.SIGKILL)
        time.sleep(0.01)
    secs = time.monotonic() - t0
    peak = ru.ru_maxrss
    code = os.WEXITSTATUS(status) if os.WIFEXITED(status) else -os.WTERMSIG(status)
    err.seek(0)
    text = err.read().decode("utf-8", "replace")
    lines = [l for l in text.splitlines() if l.strip()]
    left = []
    if c.outdir:
        left = [n for n in os.listdir(c.outdir) if n.startswith(".") or ".tmp" in n]
        if code not in (0, 1) and not sent:
            left += [n for n in os.listdir(c.outdir) if n not in left]  # nothing written on exit 2 or a crash
    if killed:
        return killed, f"killed after {secs:.1f} s", code, secs, peak
    if peak * 1024 > GIB:
        return ">1GB", f"peak {peak // 1024} MB", code, secs, peak
    if sent and code == -sent:
        pass
    elif code < 0 or code >= 128:
        return "crash", f"signal {-code}" if code < 0 else f"exit {code}", code, secs, peak
    elif code not in c.want:
        return "wrong exit", f"exit {code} (want {sorted(c.want)}): {lines[:1]}", code, secs, peak
    if left:
        return "left-over", " ".join(repr(n) for n in left[:3]), code, secs, peak
    errors = [l for l in lines if "error: " in l]
    if code == 2 and (len(errors) != 1 or lines[-1] != errors[0]):  # one error line, the last (info lines may precede it)
        return "other", f"{len(lines)} stderr lines: {lines[:2]}", code, secs, peak
    if "internal error" in text or "terminate called" in text:
        return "other", lines[0] if lines else "", code, secs, peak
    if c.check:
        why = c.check(code, text)
        if why:
            return "other", why, code, secs, peak
    return "kept", "", code, secs, peak


# ---- Inputs -------------------------------------------------------------------------------------

def box(rng):
    lo = [rng.uniform(0.45, 0.5), rng.uniform(-0.05, 0), rng.uniform(0.25, 0.3)]
    hi = [lo[0] + rng.uniform(0.02, 0.06), lo[1] + rng.uniform(0.02, 0.06), lo[2] + rng.uniform(0.005, 0.02)]
    v = [[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]] for i in range(8)]
    q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    t = [tri for f in q for tri in ((f[0], f[1], f[2]), (f[0], f[2], f[3]))]
    return v, t, lo, hi


def grid_box(lo, hi, n):
    """The box's surface as an n x n grid of quads per face (2 n^2 triangles each), closed, shared vertices."""
    index, v, t = {}, [], []

    def vid(p):
        key = tuple(p)
        if key not in index:
            index[key] = len(v)
            v.append([lo[k] + (hi[k] - lo[k]) * p[k] / n for k in range(3)])
        return index[key]
    for ax in range(3):
        u, w = (ax + 1) % 3, (ax + 2) % 3
        for side in (0, n):
            for i in range(n):
                for j in range(n):
                    def at(a, b):
                        p = [0, 0, 0]
                        p[ax], p[u], p[w] = side, a, b
                        return vid(p)
                    q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]
                    if side == 0:
                        q.reverse()
                    t += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
    return v, t


def stl(v, t):
    out = b"\0" * 80 + struct.pack("<I", len(t))
    for tri in t:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[k]) for k in tri) + b"\0\0"
    return out


def obj(v, t, gap=" ", indent=""):
    """OBJ text; `gap` between a face's indices, every other face line starts with `indent`."""
    return "".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in v) + \
        "".join(f"{indent if i % 2 else ''}f{gap}{a + 1}{gap}{b + 1}{gap}{c + 1}\n" for i, (a, b, c) in enumerate(t))


def gltf_doc(v, t):
    """(glTF JSON dict, binary chunk): positions and uint32 indices in one buffer (no uri)."""
    pos = b"".join(struct.pack("<3f", *p) for p in v)
    idx = b"".join(struct.pack("<3I", *tri) for tri in t)
    binc = pos + idx
    j = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(v), "type": "VEC3",
                        "min": [min(p[k] for p in v) for k in range(3)], "max": [max(p[k] for p in v) for k in range(3)]},
                       {"bufferView": 1, "componentType": 5125, "count": 3 * len(t), "type": "SCALAR"}],
         "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos)},
                         {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)}],
         "buffers": [{"byteLength": len(binc)}]}
    return j, binc


def glb(v, t, lie=0, json_len=None):
    j, binc = gltf_doc(v, t)
    js = json.dumps(j).encode()
    js += b" " * (-len(js) % 4)
    total = 12 + 8 + len(js) + 8 + len(binc)
    return (b"glTF" + struct.pack("<II", 2, total + lie) + struct.pack("<I", json_len or len(js)) + b"JSON" + js +
            struct.pack("<I", len(binc)) + b"BIN\0" + binc)


def cloud(rng, lo, hi, n=300, comment="", scale=1.0, label_max=1):
    rows = []
    for i in range(n):
        ax = rng.randrange(3)
        side = rng.randrange(2)
        p = [rng.uniform(lo[k], hi[k]) for k in range(3)]
        p[ax] = hi[ax] if side else lo[ax]
        nrm = [0.0, 0.0, 0.0]
        nrm[ax] = 1.0 if side else -1.0
        lab = 0 if p[0] < (lo[0] + hi[0]) / 2 else label_max
        rows.append(f"{p[0] * scale!r} {p[1] * scale!r} {p[2] * scale!r} {nrm[0]} {nrm[1]} {nrm[2]} {lab}\n")
    head = (f"ply\nformat ascii 1.0\n{comment}element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
            "property double nx\nproperty double ny\nproperty double nz\nproperty int label\nend_header\n")
    return (head + "".join(rows)).encode("utf-8", "surrogateescape")


def envelope(lo, hi, copies=1):
    c = [(lo[k] + hi[k]) / 2 for k in range(3)]
    a = [(hi[k] - lo[k]) / 2 * 1.8 for k in range(3)]
    se = {"center": c, "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": a, "exponent": 2}
    return json.dumps({"format": "fghocbf.envelope", "version": 1, "units": "m", "method": "audit",
                       "superellipsoids": [se] * copies})


def reference(t0=0.0, n=500, z=0.6):
    rows = "".join(f"{t0 + i / 1000.0!r},{0.3 + 0.2 * i / n!r},0.05,{z}\n" for i in range(n))
    return "t,x,y,z\n" + rows


def write(path, data):
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return path


def cases(B, W, rng):
    v, t, lo, hi = box(rng)
    mesh = write(f"{W}/box.stl", stl(v, t))
    env = write(f"{W}/env.json", envelope(lo, hi))
    lab = write(f"{W}/lab.ply", cloud(rng, lo, hi))
    ref = write(f"{W}/ref.csv", reference())
    O = f"{W}/out"
    S, V, F, C, T, P, N = (f"{B}/fg-{x}" for x in ("sample", "verify", "fit", "cluster", "filter", "plot", "scene"))
    L = []

    def mesh_case(cls, name, data, want=(2,), ext=None, check=None):
        path = write(f"{W}/{name}", data)
        L.append(case(cls, f"fg-sample {name}", [S, path, "-o", f"{O}/s.ply"], want, outdir=O, check=check))
        L.append(case(cls, f"fg-verify --mesh {name}", [V, "--mesh", path, "--envelope", env, "--volume-resolution", 16,
                                                       "-r", f"{O}/r.json"], (1, 0) if want == (0,) else want, outdir=O))
        L.append(case(cls, f"fg-sample - < {name}", [S, "-", "-o", f"{O}/s.ply"], want, stdin=path, outdir=O))

    # Bad input: formats assimp has and this project does not read, nesting, lying lengths and counts.
    d = rng.randrange(150000, 250000)
    mesh_case("bad input", "tiny.bvh", "HIERARCHY\nROOT j%d\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
              " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n" % rng.randrange(1000))
    mesh_case("bad input", "tiny.ogex", 'Metric {key {"distance"} {float {1}}}\nGeometryNode $n%d {}\n' % rng.randrange(99))
    mesh_case("bad input", "tiny.fbx", "; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n FBXHeaderVersion: 1003\n}\n")
    mesh_case("bad input", "bin.fbx", b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400) + os.urandom(64))
    mesh_case("bad input", "tiny.ac", "AC3Db\nOBJECT world\nkids 1\nOBJECT poly\nnumvert 3\n0 0 0\n1 0 0\n0 1 0\nnumsurf 1\n"
              "SURF 0x10\nmat 0\nrefs 3\n0 0 0\n1 0 0\n2 0 0\nkids 0\n")
    mesh_case("bad input", "deep.dae", '<?xml version="1.0"?>\n<COLLADA version="1.4.1"><library_visual_scenes>'
              '<visual_scene id="s">' + "<node>" * d + "</node>" * d + "</visual_scene></library_visual_scenes></COLLADA>\n")
    mesh_case("bad input", "deep.x", "xof 0303txt 0032\n" + "Frame f {\n" * d + "}\n" * d)
    dj = rng.randrange(250000, 350000)
    mesh_case("bad input", "deep.gltf", '{"asset":{"version":"2.0"},"extras":' + "[" * dj + "]" * dj + "}")
    big = rng.randrange(10 ** 9, 10 ** 10)
    mesh_case("bad input", "huge.off", f"OFF\n{big} {big} 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    mesh_case("bad input", "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 %d\n" % rng.randrange(3, 99))
    mesh_case("bad input", "range.obj", obj(v, t) + "f 1 2 %d\n" % rng.randrange(9, 99))
    mesh_case("bad input", "negative.obj", obj(v, t) + "f 1 2 -%d\n" % rng.randrange(9, 99))
    mesh_case("bad input", "lying.glb", glb(v, t, lie=rng.randrange(1, 1000) * 4))
    mesh_case("bad input", "huge_json.glb", glb(v, t, json_len=0xF0000000 + rng.randrange(1000)))
    mesh_case("bad input", "tiny.3ds", b"MM" + struct.pack("<I", 64) + os.urandom(58))
    mesh_case("bad input", "part.step", "ISO-10303-21;\nHEADER;\nENDSEC;\n")
    mesh_case("bad input", "blob.mesh", os.urandom(rng.randrange(100, 5000)))
    # Silently wrong geometry: the same mesh whatever the separators; a well-formed GLB reads.
    gv, gt = grid_box(lo, hi, rng.randrange(30, 50))
    write(f"{W}/spaces.obj", obj(gv, gt))
    want_bytes = {}

    def same_as_spaces(code, text):
        if code != 0:
            return None
        ref_out = f"{W}/spaces.ply"
        if "x" not in want_bytes:
            subprocess.run([S, f"{W}/spaces.obj", "--mesh-vertices", "-o", ref_out], stderr=subprocess.DEVNULL)
            want_bytes["x"] = open(ref_out, "rb").read() if os.path.exists(ref_out) else b""
        got = open(f"{O}/s.ply", "rb").read()
        strip = lambda b: re.sub(rb"comment fghocbf source [^\n]*\n", b"", b)  # the input's name and hash
        return None if strip(got) == strip(want_bytes["x"]) else "a different mesh than the same OBJ with spaces"
    tabs = write(f"{W}/tabs.obj", obj(gv, gt, gap="\t", indent="\t"))
    L.append(case("bad input", "fg-sample tabs.obj (same mesh as with spaces)", [S, tabs, "--mesh-vertices", "-o", f"{O}/s.ply"],
                  (0,), outdir=O, check=same_as_spaces))
    good = write(f"{W}/good.glb", glb(v, t))
    L.append(case("bad input", "fg-sample good.glb", [S, good, "-o", f"{O}/s.ply"], (0,), outdir=O))
    # Clouds for fg-fit: far coordinates, a huge cover radius, a huge label, a comment not UTF-8.
    far = write(f"{W}/far.ply", cloud(rng, lo, hi, scale=10 ** rng.uniform(150, 160)))
    L.append(case("bad input", "fg-fit cloud at 1e155", [F, far, "-o", f"{O}/e.json"], outdir=O))
    cr = write(f"{W}/cover.ply", cloud(rng, lo, hi, comment="comment fghocbf cover_radius 1e308\n"))
    L.append(case("bad input", "fg-fit cover_radius 1e308", [F, cr, "-o", f"{O}/e.json"], outdir=O))
    lab30 = write(f"{W}/lab30.ply", cloud(rng, lo, hi, label_max=30000000))
    L.append(case("bad input", "fg-fit label 30000000", [F, lab30, "-o", f"{O}/e.json"], (0, 2), outdir=O))
    bad8 = write(f"{W}/utf8.ply", cloud(rng, lo, hi, comment="comment fghocbf cluster k 2 method \udcff\udcfe\n"))
    L.append(case("bad input", "fg-fit comment not UTF-8", [F, bad8, "-o", f"{O}/e.json"], (0, 2), outdir=O))
    L.append(case("bad input", "fg-cluster comment not UTF-8", [C, "-k", 2, bad8, "-o", f"{O}/c.ply"], (0, 2), outdir=O))
    epoch = write(f"{W}/epoch.csv", reference(t0=1.7e9 + rng.randrange(10 ** 7)))
    L.append(case("bad input", "fg-filter epoch-time reference", [T, "--robot", "point", "--envelope", env, epoch,
                                                                   "-o", f"{O}/safe.csv"], (0, 1), outdir=O))

    # Bad usage: every value of an option that multiplies work or is meaningless.
    for val in ("nan", "inf", "-inf", "1e400"):
        L.append(case("bad usage", f"fg-filter --clearance {val}", [T, "--robot", "point", "--envelope", env, ref,
                                                                    "--clearance", val, "-o", f"{O}/safe.csv"], outdir=O))
    for opt in ("--tool-length", "--tool-radius", "--cull-distance", "--goal-tolerance"):
        L.append(case("bad usage", f"fg-filter {opt} nan", [T, "--robot", "point", "--envelope", env, ref, opt, "nan",
                                                            "-o", f"{O}/safe.csv"], outdir=O))
    L.append(case("bad usage", "fg-sample --seed 2^64", [S, mesh, "--seed", 2 ** 64, "-o", f"{O}/s.ply"], outdir=O))
    L.append(case("bad usage", "fg-sample --seed 2^64-1", [S, mesh, "--seed", 2 ** 64 - 1, "-o", f"{O}/s.ply"], (0,), outdir=O))
    L.append(case("bad usage", "fg-sample --spacing 1e-4 (small mesh)", [S, mesh, "--spacing", "1e-4", "-o", f"{O}/s.ply"],
                  (0, 2), outdir=O))
    L.append(case("bad usage", "fg-sample --spacing 2e-5", [S, mesh, "--spacing", "2e-5", "-o", f"{O}/s.ply"], (0, 2), outdir=O))

    def no_inf(code, text):
        return "message says inf for an underflow" if "inf" in text else None
    L.append(case("bad usage", "fg-sample --spacing 1e-400", [S, mesh, "--spacing", "1e-400", "-o", f"{O}/s.ply"], outdir=O,
                  check=no_inf))
    for val in ("1e300", "nan", "-0.1"):
        L.append(case("bad usage", f"fg-scene --chord {val}", [N, "--chord", val, "-o", f"{O}/s.stl"], outdir=O))
    L.append(case("bad usage", "fg-scene --span 1e300", [N, "--span", "1e300", "-o", f"{O}/s.stl"], outdir=O))
    L.append(case("bad usage", "fg-scene --pitch nan --cascade 2", [N, "--pitch", "nan", "--cascade", 2, "-o", f"{O}/s.stl"], outdir=O))
    L.append(case("bad usage", "fg-verify --export-envelope x.gltf", [V, "--mesh", mesh, "--envelope", env, "--volume-resolution", 16,
                                                                     "--export-envelope", f"{O}/x.gltf", "-r", f"{O}/r.json"], (0, 1),
                  outdir=O, check=lambda code, text: None if os.path.exists(f"{O}/x.gltf") else "no x.gltf written"))
    no_qp = lambda code, text: "solve_qp internal failure" if "solve_qp" in text else None
    L.append(case("bad usage", "fg-filter --rate 16 (franka)", [T, "--envelope", env, ref, "--rate", 16, "-o", f"{O}/safe.csv"],
                  (0, 1, 2), outdir=O, check=no_qp))
    here = os.path.dirname(os.path.abspath(__file__))
    plate, through = (os.path.join(here, "..", "testdata", "filter", f) for f in ("plate.json", "ref_through.csv"))
    L.append(case("bad usage", "fg-filter --rate 16 (franka, testdata plate)", [T, "--envelope", plate, through, "--rate", 16,
                                                                               "-o", f"{O}/safe.csv"], (0, 1, 2), outdir=O, check=no_qp,
                  timeout=120))

    # Resource bounds: work multiplied by options.
    big_env = write(f"{W}/env20.json", envelope(lo, hi, copies=20))
    L.append(case("resource bounds", "fg-verify --export-level 8, 20 super-ellipsoids",
                  [V, "--mesh", mesh, "--envelope", big_env, "--volume-resolution", 16, "--export-level", 8,
                   "--export-envelope", f"{O}/x.stl", "-r", f"{O}/r.json"], (0, 1, 2), outdir=O))
    L.append(case("resource bounds", "fg-scene --chord-points 100000 --span-stations 100000",
                  [N, "--chord-points", 100000, "--span-stations", 100000, "-o", f"{O}/s.stl"], outdir=O))
    L.append(case("resource bounds", "fg-scene --cascade 1000 --span-stations 2000",
                  [N, "--cascade", 1000, "--span-stations", 2000, "--pitch", 0.2, "-o", f"{O}/s.stl"], outdir=O))
    L.append(case("resource bounds", "fg-cluster -k 30000000", [C, "-k", 30000000, lab, "-o", f"{O}/c.ply"], outdir=O))
    L.append(case("resource bounds", "fg-sample --cover-spacing 1e-7", [S, mesh, "--cover-spacing", "1e-7", "-o", f"{O}/s.ply"],
                  outdir=O))
    L.append(case("resource bounds", "fg-sample --max-edge 1e-6", [S, mesh, "--max-edge", "1e-6", "-o", f"{O}/s.ply"], outdir=O))
    L.append(case("resource bounds", "fg-verify --volume-resolution 4096", [V, "--mesh", mesh, "--envelope", env,
                                                                          "--volume-resolution", 4096, "-r", f"{O}/r.json"],
                  (0, 1, 2), outdir=O, timeout=60))
    safe = f"{W}/safe.csv"
    subprocess.run([T, "--robot", "point", "--envelope", env, ref, "-o", safe], stderr=subprocess.DEVNULL)
    L.append(case("resource bounds", "fg-plot endoscope 256 frames of 4096 x 4096",
                  [P, "endoscope", "--mesh", mesh, "--safe", safe, "--frames", 256, "--frame-width", 4096, "--frame-height", 4096,
                   "-o", f"{O}/e.png"], (0, 2), outdir=O, timeout=60))

    # Environment faults: signals during a write, a file size limit, long and non-UTF-8 names.
    for sig in (signal.SIGQUIT, signal.SIGALRM, signal.SIGUSR1, signal.SIGUSR2, signal.SIGTERM, signal.SIGKILL):
        delay = rng.uniform(0.3, 1.2)
        L.append(case("environment", f"fg-sample killed by {sig.name} after {delay:.2f} s",
                      [S, mesh, "--points", 3000000, "--ascii", "-o", f"{O}/s.ply"], (0,), outdir=O, send=(sig, delay)))
    fsz = rng.randrange(16, 256)

    def ulimit_f():
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsz * 1024, fsz * 1024))
    L.append(case("environment", f"fg-sample under ulimit -f {fsz}", [S, mesh, "--points", 200000, "-o", f"{O}/s.ply"], (2,),
                  outdir=O, pre=ulimit_f))
    for n in (249, 255):
        L.append(case("environment", f"fg-fit -o a {n}-character name", [F, lab, "-o", f"{O}/" + "e" * (n - 5) + ".json"], (0,),
                      outdir=O))
        L.append(case("environment", f"fg-sample -o a {n}-character name", [S, mesh, "-o", f"{O}/" + "s" * (n - 4) + ".ply"], (0,),
                      outdir=O))
    odd = os.fsdecode(b"m\xff\xfe%d.stl" % rng.randrange(100))
    shutil.copy(mesh, os.path.join(W, odd))
    L.append(case("environment", "fg-verify --mesh <name not UTF-8>", [V, "--mesh", os.path.join(W, odd), "--envelope", env,
                                                                     "--volume-resolution", 16, "-r", f"{O}/r.json"], (0, 1), outdir=O))
    L.append(case("environment", "fg-sample <name not UTF-8>", [S, os.path.join(W, odd), "-o", f"{O}/s.ply"], (0,), outdir=O))
    L.append(case("environment", "fg-sample -o missing/dir", [S, mesh, "-o", f"{O}/missing/s.ply"], outdir=O))
    L.append(case("environment", "fg-sample -o /dev/full", [S, mesh, "-o", "/dev/full"]))
    L.append(case("environment", "fg-cluster with stdin closed", [C, "-k", 2, "-o", f"{O}/c.ply"], stdin="closed", outdir=O))

    # Reproducibility: the same inputs and seed, the same bytes.
    seed = rng.randrange(1, 10 ** 9)
    for name, argv in (("fg-sample --points", [S, mesh, "--points", 2000]), ("fg-cluster", [C, "-k", 2, lab]),
                       ("fg-fit", [F, lab]), ("fg-sample", [S, mesh])):

        seeded = [] if name == "fg-fit" else ["--seed", str(seed)]  # fg-fit has no random choices (no --seed)

        def same(code, text, argv=[str(x) for x in argv], seeded=seeded):
            a = subprocess.run(argv + seeded, capture_output=True).stdout
            b = subprocess.run(argv + seeded, capture_output=True).stdout
            return None if a == b and a else "outputs differ"
        L.append(case("reproducibility", f"{name} {' '.join(seeded)} twice", argv + seeded + ["-o", f"{O}/r"], (0,), outdir=O,
                      check=same))
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="folder of the fg-* tools")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per case (a few cases have 60)")
    ap.add_argument("--set", choices=("base", "new", "all"), default="base",
                    help="base: this script's cases; new: scripts/audit_more.py's; all: both")
    ap.add_argument("--only", help="run only the cases whose name contains this text")
    ap.add_argument("--work", help="scratch folder (default: a fresh one under /tmp, removed at the end)")
    a = ap.parse_args()
    B = os.path.abspath(a.bin)
    W = a.work or tempfile.mkdtemp(prefix="fg-audit-")
    os.makedirs(W, exist_ok=True)
    rng = random.Random(a.seed)
    L = []
    if a.set in ("base", "all"):
        L += cases(B, W, rng)
    if a.set in ("new", "all"):
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import audit_more
        L += audit_more.cases_more(B, W, rng)
    if a.only:
        L = [c for c in L if a.only in c.name]
    by = collections.OrderedDict()
    broken = []
    cols = ["kept", "crash", "hang", "wrong exit", ">1GB", "left-over", "other"]
    for c in L:
        verdict, detail, code, secs, peak = run(c, a.timeout)
        by.setdefault(c.cls, collections.Counter())[verdict] += 1
        by[c.cls]["cases"] += 1
        print(f"{verdict:10s} {c.cls:16s} {c.name}: exit {code}, {secs:.2f} s, {peak // 1024} MB {detail}", file=sys.stderr)
        if verdict != "kept":
            broken.append((c.cls, c.name, verdict, detail))
    print("| class | cases | " + " | ".join(cols) + " |")
    print("| --- " * (len(cols) + 2) + "|")
    total = collections.Counter()
    for cls, n in by.items():
        total.update(n)
        print(f"| {cls} | {n['cases']} | " + " | ".join(str(n[k]) for k in cols) + " |")
    print(f"| all | {total['cases']} | " + " | ".join(str(total[k]) for k in cols) + " |")
    for cls, name, verdict, detail in broken:
        print(f"- {verdict}: {cls}: {name}: {detail}")
    if not a.work:
        shutil.rmtree(W, ignore_errors=True)
    return 0 if not broken else 1


if __name__ == "__main__":
    sys.exit(main())
