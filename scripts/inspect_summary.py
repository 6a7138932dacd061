#!/usr/bin/env python3
"""inspect_summary.py DIR --mesh M --transform T --methods "m1 m2" [--tool-radius R --tool-length L]:
the inspection job's summary (markdown on stdout) from DIR/report-M.json (fg-filter),
DIR/check-M.json (scripts/check_trajectory.py), DIR/filter-M.rc and DIR/safe-M.csv. Per target and
method: reached, the closest distance, and during its dwell the clearance of the tip and of the
endoscope's surface to the real mesh triangles and to the envelope (mm), computed here from the q
columns by check_trajectory.py's own forward kinematics and exact distances, not by the project's
C++. Exit 1 unless every run exited 0 or 1, the checker found no link, tip or shaft inside the
envelope and no limit above 1, and every target but the blocked ones (the last ones, whose position
lies inside the tip's clearance set) was reached."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_trajectory as ct  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--transform", required=True)
    ap.add_argument("--methods", required=True)
    ap.add_argument("--tool-radius", type=float, default=0.004)
    ap.add_argument("--tool-length", type=float, default=0.10)
    a = ap.parse_args()
    d = a.dir
    env = ct.read_envelope(os.path.join(d, "envelope.json"))
    tris = ct.read_stl(a.mesh, 1.0, ct.parse_transform([a.transform]))
    blocks = ct.TriangleBlocks(tris)
    panda = ct.read_panda(ct.DEFAULT_PANDA)
    verify = json.load(open(os.path.join(d, "verify.json")))
    ok = True
    out = ["# The inspection job", "",
           "rotor37_sector5 placed as a sector of a horizontal engine (`pipelines/inspect.mk`), enveloped "
           "blade by blade (%d super-ellipsoids, coverage %s), an endoscope of radius %.1f mm and length %.0f mm "
           "moved into its passages to the targets of `reference.csv`. Clearances are the smallest over "
           "each target's dwell, from the written q columns, computed by `scripts/check_trajectory.py`'s "
           "own kinematics and exact distances (mm); \"mesh\" is the real blade triangles, \"envelope\" the "
           "super-ellipsoids." % (len(env), verify["coverage"]["covered_fraction"], a.tool_radius * 1e3,
                                  a.tool_length * 1e3), ""]
    for m in a.methods.split():
        rep = json.load(open(os.path.join(d, "report-%s.json" % m)))
        chk = json.load(open(os.path.join(d, "check-%s.json" % m)))
        rc = int(open(os.path.join(d, "filter-%s.rc" % m)).read())
        cols = ct.read_csv(os.path.join(d, "safe-%s.csv" % m), ["t", "x", "y", "z"] + ["q%d" % i for i in range(1, 8)])
        t = cols["t"]
        q = np.stack([cols["q%d" % i] for i in range(1, 8)], 1)
        F7 = ct.dh_frames(q, panda["dh"])[6]
        z7 = F7[:, :3, 2]
        flange = F7[:, :3, 3] + ct.FLANGE_D * z7
        tip = flange + a.tool_length * z7
        c = chk["checks"]
        out += ["## %s" % m, "",
                "fg-filter exit %d; checker: tip inside %d rows, shaft clearance to the envelope %.2f mm (required "
                "%.1f), link points inside %s, worst limit ratio %.3f (%s); fg-filter's verdict: collision free %s, "
                "within limits %s." % (rc, c["tip"]["inside_rows"], 1e3 * c["shaft"]["clearance_m"],
                                       1e3 * c["shaft"]["required_clearance_m"], c["links"].get("inside_samples", "?"),
                                       c["limits"]["worst_ratio"], c["limits"]["worst"],
                                       rep["collision_free"], rep["within_limits"]), "",
                "| target | position (m) | reached | closest (mm) | dwell held (s) | reason | tip to mesh | tip to envelope | shaft surface to mesh | shaft surface to envelope |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        targets = rep["task"]["targets"]
        for tg in targets:
            # the dwell's rows: from the target's first to its last row time, from the reference
            ref_rows = [r for r in open(os.path.join(d, "reference.csv")).read().split("\n")[1:] if r]
            times = [float(r.split(",")[0]) for r in ref_rows if int(r.split(",")[7]) == tg["id"]]
            sel = np.nonzero((t >= min(times) - 1e-9) & (t <= max(times) + 1e-9))[0]
            A, B, P = flange[sel], tip[sel], tip[sel]
            tip_mesh, _ = blocks.min_distance(P, P)
            shaft_mesh, _ = blocks.min_distance(A, B)
            lo_tip, _ = ct.distances_to_envelope(env, P, P)
            lo_shaft, _ = ct.distances_to_envelope(env, A, B)
            out.append("| %d | [%.4f, %.4f, %.4f] | %s | %.3f | %.2f | %s | %.2f | %.2f | %.2f | %.2f |" % (
                tg["id"], *tg["position"], "yes" if tg["reached"] else "**no**", 1e3 * tg["closest_distance"],
                tg["dwell_held"], tg["reason"] or "-", 1e3 * tip_mesh, 1e3 * lo_tip.min(),
                1e3 * (shaft_mesh - a.tool_radius), 1e3 * (lo_shaft.min() - a.tool_radius)))
        blocked = [tg for tg in targets if tg["reason"] == "inside the grown envelope"]
        reached_all_others = all(tg["reached"] for tg in targets if tg not in blocked)
        good = (rc in (0, 1) and reached_all_others and len(blocked) >= 1 and (rc == 1) == (len(blocked) > 0)
                and c["tip"]["pass"] and c["links"]["pass"] and c["limits"]["pass"] and c["shaft"]["pass"])
        if not good:
            ok = False
            print("inspect_summary: error: %s: the run does not show the job (exit %d, blocked %d, others reached %s, "
                  "checker tip %s links %s limits %s shaft %s)" % (m, rc, len(blocked), reached_all_others,
                  c["tip"]["pass"], c["links"]["pass"], c["limits"]["pass"], c["shaft"]["pass"]), file=sys.stderr)
        out.append("")
    out += ["Pictures: `arm-<method>.png` (the arm, the envelope and the blades at 4 instants, seen along the "
            "engine axis), `targets-<method>.png` (the distance to each target over time, its dwell shaded, the "
            "tolerance dashed), `section-fg-hocbf-<k>.png` (the cross-section at the tip in the middle of target "
            "k's dwell: mesh, envelope, endoscope shaft, with the smallest distances in mm).", ""]
    print("\n".join(out))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
