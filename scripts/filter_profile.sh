#!/usr/bin/env bash
# Where simulation 2's control loop spends its time: perf record (DWARF call graphs) of one
# fg-filter FG-HOCBF run on a main job's output, then the share of the loop's samples (those
# under run_filter, the set-up - reachability IK, guidance plan, filter construction - left out)
# by the two call levels below run_filter, and optionally below FUNCTION. Usage:
#   scripts/filter_profile.sh OUT [BIN=build/bin/fg-filter] [FUNCTION]
# e.g. scripts/filter_profile.sh out build/bin/fg-filter fg::WholeBodyRows::check
set -euo pipefail
OUT=$1 BIN=${2:-build/bin/fg-filter} FN=${3:-}
command -v perf >/dev/null || { echo "error: perf is not installed" >&2; exit 2; }
E=$OUT/filter
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
perf record -q -F 25000 --call-graph dwarf,32768 -o "$T/p.data" "$BIN" --envelope "$E/envelope.json" \
  --method fg-hocbf --robot franka --speed-limit 0.3 -q --report "$T/r.json" "$E/reference.csv" -o "$T/s.csv" \
  >/dev/null 2>&1
perf script -i "$T/p.data" -F comm,tid,ip,sym 2>/dev/null > "$T/p.txt"
python3 - "$T/p.txt" "$FN" <<'PY'
import collections, re, sys
samples, cur = [], []
for line in open(sys.argv[1]):
    if not line.startswith((' ', '\t')):
        if cur: samples.append(cur)
        cur = []
        continue
    parts = line.strip().split(None, 1)
    cur.append(parts[1] if len(parts) > 1 else '?')
if cur: samples.append(cur)
setup = ('make_plan', 'GuidancePlan::GuidancePlan', 'check_reference_reachable', 'FrankaFilterSide::FrankaFilterSide')
loop = [s for s in samples if any('fg::run_filter' in f for f in s) and not any(e in f for f in s for e in setup)]
n = max(len(loop), 1)
print('loop samples', len(loop), 'of', len(samples))
def clean(x): return re.sub(r'\(.*', '', x)[:60]
def table(target, depth, rows):
    c, m = collections.Counter(), 0
    for s in loop:
        ids = [k for k, f in enumerate(s) if target in f]
        if not ids: continue
        i, m = ids[-1], m + 1
        c[' > '.join(clean(x) for x in reversed(s[max(0, i - depth):i])) or '(self)'] += 1
    print('== below %s: %.1f%% of the loop' % (target, 100.0 * m / n))
    for k, v in c.most_common(rows): print('%5.1f%% %s' % (100.0 * v / max(m, 1), k))
table('fg::run_filter', 2, 20)
if sys.argv[2]: table(sys.argv[2], 3, 20)
PY
