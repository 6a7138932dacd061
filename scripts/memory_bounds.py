#!/usr/bin/env python3
"""Peak memory of every tool against the size of its input, or the work an option implies
(docs/robustness.md "Memory bounds"). Each run's peak RSS comes from wait4 (the ru_maxrss that
/usr/bin/time -v prints as "Maximum resident set size").

  python3 scripts/memory_bounds.py --bin build/bin            # every series, then the table
  python3 scripts/memory_bounds.py --bin build/bin --only fg-scene

For each series (a tool, a measure of its input: megabytes of the file, or millions of points,
triangles, steps or pixels an option asks for) it prints every run (measure, peak MB, seconds),
the least-squares line peak = A + B x measure, the largest ratio (peak - A0) / measure over the
runs, and whether every run is within the documented bound "peak <= A MB + B MB x measure"
(BOUNDS below, the same numbers as the docs). Exit 0 when every run is within its bound.

Inputs: testdata's meshes (62 KB to 2.3 MB) and copies of rotor37_sector5 tiled 2x and 4x (4.6 and
9.1 MB), the clouds fg-sample --mesh-vertices makes of them, one ellipsoid around each mesh
(fg-verify), references of 1,000 to 200,000 rows (fg-filter), picture sizes (fg-plot), station
counts (fg-scene)."""
import argparse, json, os, struct, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
TESTDATA = os.path.join(HERE, "..", "testdata")
MESHES = ["naca4412_twisted_blade.stl", "cascade3_naca2406.stl", "naca2410_blade.stl", "rotor67_blade.stl",
          "rotor37_blade.stl", "hecc_impeller_sector3.stl", "rotor37_sector5.stl"]

# Documented bounds (docs/robustness.md "Memory bounds"): series -> (A MB, B MB per unit, unit).
BOUNDS = {
    "fg-sample --mesh-vertices": (20, 10, "MB of STL"),
    "fg-sample (default: split to max-edge)": (25, 10, "MB of STL"),
    "fg-sample --points N": (25, 50, "million points"),
    "fg-cluster": (15, 40, "MB of PLY"),
    "fg-fit": (15, 20, "MB of PLY"),
    "fg-verify": (25, 10, "MB of STL"),
    "fg-verify --export-envelope .stl": (25, 300, "million triangles"),
    "fg-scene": (15, 300, "million triangles"),
    "fg-filter (point)": (10, 700, "million steps"),
    "fg-plot envelope": (90, 6, "million pixels"),
    "fg-plot endoscope": (90, 10, "million pixels"),
}


def peak(argv, timeout=300):
    """(peak RSS MB, seconds, exit code) of one run, measured by /usr/bin/time (%M: the child's
    ru_maxrss; a child forked from this Python process would count Python's own pages too)."""
    with tempfile.NamedTemporaryFile("r") as t:
        t0 = time.monotonic()
        try:
            p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", t.name] + argv, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, timeout=timeout)
            code, err = p.returncode, p.stderr.decode(errors="replace")
        except subprocess.TimeoutExpired:
            code, err = -9, "timeout"
        secs = time.monotonic() - t0
        lines = [l for l in open(t.name).read().split() if l.isdigit()]
    if code not in (0, 1):
        print(f"  run failed ({code}): {' '.join(argv)}: {err.strip()[:200]}", file=sys.stderr)
    return (int(lines[-1]) / 1024.0 if lines else float("nan")), secs, code


def read_stl(path):
    b = open(path, "rb").read()
    n = struct.unpack_from("<I", b, 80)[0]
    return b, n


def tiled_stl(src, copies, dst):
    b, n = read_stl(src)
    out = bytearray(b[:80] + struct.pack("<I", n * copies))
    for c in range(copies):
        for i in range(n):
            rec = bytearray(b[84 + 50 * i:84 + 50 * (i + 1)])
            for k in range(3):
                x, y, z = struct.unpack_from("<3f", rec, 12 + 12 * k)
                struct.pack_into("<3f", rec, 12 + 12 * k, x + 0.5 * c, y, z)
            out += rec
    open(dst, "wb").write(out)
    return dst


def ellipsoid_around(stl_path, dst):
    b, n = read_stl(stl_path)
    lo, hi = [1e30] * 3, [-1e30] * 3
    for i in range(n):
        for k in range(3):
            p = struct.unpack_from("<3f", b, 84 + 50 * i + 12 + 12 * k)
            lo = [min(lo[j], p[j]) for j in range(3)]
            hi = [max(hi[j], p[j]) for j in range(3)]
    c = [(lo[j] + hi[j]) / 2 for j in range(3)]
    a = [max((hi[j] - lo[j]) / 2 * 1.8, 1e-3) for j in range(3)]
    json.dump({"format": "fghocbf.envelope", "version": 1, "units": "m", "method": "memory_bounds",
               "superellipsoids": [{"center": c, "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": a, "exponent": 2}]},
              open(dst, "w"))
    return dst


def fit_line(pts):
    n = len(pts)
    mx = sum(x for x, _ in pts) / n
    my = sum(y for _, y in pts) / n
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    b = sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else 0.0
    return my - b * mx, b


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--only", help="series whose name contains this text")
    ap.add_argument("--work", help="scratch folder (default: a fresh one, removed at the end)")
    a = ap.parse_args()
    B = os.path.abspath(a.bin)
    W = a.work or tempfile.mkdtemp(prefix="fg-mem-")
    os.makedirs(W, exist_ok=True)
    S, V, F, C, T, P, N = (f"{B}/fg-{x}" for x in ("sample", "verify", "fit", "cluster", "filter", "plot", "scene"))
    meshes = [os.path.join(TESTDATA, m) for m in MESHES]
    big = os.path.join(TESTDATA, "rotor37_sector5.stl")
    meshes += [tiled_stl(big, 2, f"{W}/sector5x2.stl"), tiled_stl(big, 4, f"{W}/sector5x4.stl")]
    mb = lambda p: os.path.getsize(p) / 1e6
    series = {}

    def want(name):
        return not a.only or a.only in name
    if want("fg-sample"):
        series["fg-sample --mesh-vertices"] = [(mb(m), [S, m, "--mesh-vertices", "-o", f"{W}/s.ply"]) for m in meshes]
        series["fg-sample (default: split to max-edge)"] = [(mb(m), [S, m, "-o", f"{W}/s.ply"]) for m in meshes]
        series["fg-sample --points N"] = [(n / 1e6, [S, meshes[4], "--points", n, "-o", f"{W}/s.ply"])
                                          for n in (10000, 100000, 1000000, 5000000)]
    clouds = []
    if want("fg-cluster") or want("fg-fit"):
        for m in meshes[:6]:
            c = f"{W}/{os.path.basename(m)}.ply"
            subprocess.run([S, m, "--mesh-vertices", "-o", c], stderr=subprocess.DEVNULL)
            clouds.append(c)
    if want("fg-cluster"):
        series["fg-cluster"] = [(mb(c), [C, "-k", 2, "--parts", "whole", c, "-o", f"{W}/c.ply"]) for c in clouds]
    if want("fg-fit"):
        labelled = []
        for c in clouds:
            lab = c + ".lab.ply"
            subprocess.run([C, "-q", "-k", "2", "--parts", "whole", c, "-o", lab], stderr=subprocess.DEVNULL)
            labelled.append(lab)
        series["fg-fit"] = [(mb(c), [F, c, "-o", f"{W}/e.json"]) for c in labelled if os.path.exists(c)]
    if want("fg-verify"):
        series["fg-verify"] = [(mb(m), [V, "--mesh", m, "--envelope", ellipsoid_around(m, f"{W}/{os.path.basename(m)}.json"),
                                        "-r", f"{W}/r.json"]) for m in meshes]
    if want("fg-scene"):
        series["fg-scene"] = [(4 * cp * (ss + 1) / 1e6, [N, "--chord-points", cp, "--span-stations", ss, "-o", f"{W}/s.stl"])
                              for cp, ss in ((48, 24), (200, 200), (500, 499), (1000, 749))]
    if want("fg-verify --export"):
        runs = []
        for copies, level in ((1, 4), (1, 6), (4, 7), (9, 7)):
            e = ellipsoid_around(meshes[0], f"{W}/exp{copies}.json")
            j = json.load(open(e))
            j["superellipsoids"] *= copies
            json.dump(j, open(e, "w"))
            runs.append((20 * 4 ** level * copies / 1e6, [V, "--mesh", meshes[0], "--envelope", e, "--export-level", level,
                                                          "--export-envelope", f"{W}/x.stl", "-r", f"{W}/r.json"]))
        series["fg-verify --export-envelope .stl"] = runs
    env = os.path.join(TESTDATA, "filter", "plate.json")
    if want("fg-filter"):
        runs = []
        for rows in (1000, 10000, 100000, 200000):
            ref = f"{W}/ref{rows}.csv"
            with open(ref, "w") as f:  # a slow straight line beside the plate, 1 kHz
                f.write("t,x,y,z\n" + "".join(f"{i / 1000.0!r},{0.3 + 0.1 * i / rows!r},0.2,0.6\n" for i in range(rows)))
            runs.append((rows / 1e6, [T, "--robot", "point", "--envelope", env, ref, "-o", f"{W}/safe.csv"]))
        series["fg-filter (point)"] = runs
    if want("fg-plot"):
        cloud = clouds[0] if clouds else None
        e1 = os.path.join(TESTDATA, "formats", "one.json")
        series["fg-plot envelope"] = [(w * h / 1e6, [P, "envelope", "--envelope", e1, "--cloud", os.path.join(TESTDATA, "formats", "tiny.ply"),
                                                     "--width", w, "--height", h, "-o", f"{W}/p.png"])
                                      for w, h in ((800, 600), (1600, 1200), (3200, 2400), (4096, 4096))]
        safe = f"{W}/plot_safe.csv"
        subprocess.run([T, "--robot", "point", "--envelope", env, os.path.join(TESTDATA, "filter", "ref_through.csv"), "-o", safe],
                       stderr=subprocess.DEVNULL)
        blade = os.path.join(TESTDATA, "naca2410_blade.stl")
        series["fg-plot endoscope"] = [(fr * w * h / 1e6, [P, "endoscope", "--mesh", blade, "--safe", safe, "--frames", fr,
                                                           "--frame-width", w, "--frame-height", h, "-o", f"{W}/e.png"])
                                       for fr, w, h in ((4, 320, 240), (16, 640, 480), (32, 1024, 768), (64, 1024, 1024))]
    ok = True
    table = []
    for name, runs in series.items():
        A, Bd, unit = BOUNDS[name]
        pts = []
        print(f"{name} ({unit}):", file=sys.stderr)
        for x, argv in runs:
            m, secs, code = peak([str(v) for v in argv])
            pts.append((x, m))
            inside = m <= A + Bd * x
            ok &= inside
            print(f"  {x:10.4f} {unit}: {m:8.1f} MB, {secs:6.2f} s, exit {code}{'' if inside else '  OVER THE BOUND'}", file=sys.stderr)
        a0, b0 = fit_line(pts)
        base = min(m for _, m in pts)
        ratio = max((m - base) / x for x, m in pts if x > 0 and m > base) if any(x > 0 and m > base for x, m in pts) else 0.0
        worst = max(m / (A + Bd * x) for x, m in pts)
        table.append((name, unit, len(pts), pts[0][0], pts[-1][0], min(m for _, m in pts), max(m for _, m in pts), a0, b0, ratio, A, Bd, worst))
    print("| series | measure | runs | measure range | peak MB range | fit A + B x | largest (peak - smallest) / measure | documented bound | largest peak / bound |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, unit, n, x0, x1, m0, m1, a0, b0, ratio, A, Bd, worst in table:
        print(f"| {name} | {unit} | {n} | {x0:.3g} - {x1:.3g} | {m0:.0f} - {m1:.0f} | {a0:.0f} + {b0:.1f} x | {ratio:.1f} MB per unit | "
              f"{A} MB + {Bd} MB x | {worst:.2f} |")
    if not a.work:
        import shutil
        shutil.rmtree(W, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
