#!/usr/bin/env python3
"""limit_study.py: fg-filter on random plate scenes (limit_scenes.py scene), each run's limits
checked from its written columns by limit_scenes.py check, and the verdict compared with them.

  limit_study.py FG_FILTER OUTDIR FIRST_SEED COUNT [METHOD ...] [-- FG_FILTER_ARGS ...]
  (methods: fg-hocbf hocbf apf; the arguments after -- go to every fg-filter run)

Per run one line: seed, method, exit code, the worst ratio of each limit (the independent
check) and the joint of the worst of them, the report's within_limits, infeasible steps and relaxed rows listed, the re-timing
delay (s), the stop time, the highest relaxation tier, the filter runs made, collision_free, and
"consistent" when exit 0 <=> every ratio <= 1, feasible, no relaxation, no stop, collision free
and task done (exit 1 otherwise), and within_limits <=> every ratio <= 1. Then a markdown table
per method.
"""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
KEYS = ("q", "dq", "ddq", "jerk", "tau", "dtau")


def main():
    if len(sys.argv) < 5:
        sys.stderr.write("error: usage: limit_study.py FG_FILTER OUTDIR FIRST_SEED COUNT [METHOD ...]\n")
        sys.exit(2)
    bin_, out, first, count = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    rest = sys.argv[5:]
    extra = rest[rest.index("--") + 1:] if "--" in rest else []
    methods = (rest[:rest.index("--")] if "--" in rest else rest) or ["fg-hocbf", "hocbf"]
    agg = {m: {"runs": 0, "max": {k: 0.0 for k in KEYS}, "over": 0, "infeasible": 0, "relaxed": 0,
               "delay": 0.0, "retimed": 0, "stopped": 0, "inconsistent": 0, "done": 0, "collide": 0, "tier": 0,
               "runs_made": 0} for m in methods}
    print("seed method exit " + " ".join(KEYS) + " worst_joint within_limits infeasible relaxed delay stop tier runs "
          "collision_free consistent")
    for seed in range(first, first + count):
        d = os.path.join(out, "s%d" % seed)
        subprocess.run([sys.executable, os.path.join(HERE, "limit_scenes.py"), "scene", str(seed), d], check=True)
        for m in methods:
            csv, rep = os.path.join(d, m + ".csv"), os.path.join(d, m + ".json")
            p = subprocess.run([bin_, "--envelope", os.path.join(d, "env.json"), "--method", m,
                                os.path.join(d, "ref.csv"), "-o", csv, "--report", rep, "-q"] + extra,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if p.returncode == 2 or not os.path.exists(rep):
                print("%d %s exit %d (input refused: %s)" % (seed, m, p.returncode, p.stderr.strip()[:120]))
                continue
            chk = json.loads(subprocess.run([sys.executable, os.path.join(HERE, "limit_scenes.py"), "check", csv],
                                            check=True, capture_output=True, text=True).stdout)
            r = json.load(open(rep))
            qp = r.get("qp", {})
            rt = r.get("retime", {})
            relaxed = len(qp.get("relaxations", []))
            stop = rt.get("stop", {}).get("t") if rt.get("stop") else None
            ok_all = (chk["worst"] <= 1.0 and qp.get("infeasible_steps", 0) == 0 and relaxed == 0 and stop is None
                      and r["collision_free"] and r["task_done"])
            consistent = (p.returncode == 0) == ok_all and p.returncode in (0, 1) and \
                (r["within_limits"] == (chk["worst"] <= 1.0 + 1e-9))
            a = agg[m]
            a["runs"] += 1
            for k in KEYS:
                a["max"][k] = max(a["max"][k], chk[k])
            a["over"] += chk["worst"] > 1.0
            a["infeasible"] += qp.get("infeasible_steps", 0) > 0
            a["relaxed"] += relaxed > 0
            a["delay"] = max(a["delay"], rt.get("delay", 0.0))
            a["retimed"] += rt.get("delay", 0.0) > 0.0
            a["stopped"] += stop is not None
            a["inconsistent"] += not consistent
            a["done"] += bool(r["task_done"])
            a["collide"] += not r["collision_free"]
            rm = qp.get("relaxed_max", {})
            tier = max([i for i in (1, 2, 3) if rm.get("tier%d" % i, 0) > 0] or [0])
            a["tier"] = max(a["tier"], tier)
            a["runs_made"] = max(a["runs_made"], rt.get("runs", 1))
            worst_key = max(KEYS, key=lambda k: chk[k])
            print("%d %s %d %s %d %s %d %d %.4f %s %d %d %s %s" % (
                seed, m, p.returncode, " ".join("%.3f" % chk[k] for k in KEYS), chk["where"][worst_key][0],
                r["within_limits"],
                qp.get("infeasible_steps", 0), relaxed, rt.get("delay", 0.0), stop, tier, rt.get("runs", 1),
                r["collision_free"], "yes" if consistent else "NO"), flush=True)
    print()
    print("| method | runs | " + " | ".join("max " + k for k in KEYS) +
          " | runs over a limit | runs infeasible | runs relaxed | highest tier | runs re-timed | most filter runs | max delay (s) | runs stopped | task done | runs colliding | verdict inconsistent |")
    print("|" + " --- |" * (len(KEYS) + 13))
    for m in methods:
        a = agg[m]
        print("| %s | %d | %s | %d | %d | %d | %d | %d | %d | %.3f | %d | %d | %d | %d |" % (
            m, a["runs"], " | ".join("%.3f" % a["max"][k] for k in KEYS), a["over"], a["infeasible"], a["relaxed"],
            a["tier"], a["retimed"], a["runs_made"], a["delay"], a["stopped"], a["done"], a["collide"], a["inconsistent"]))


if __name__ == "__main__":
    main()
