#!/usr/bin/env bash
# Side by side speed of two fg-filter builds on the main job's simulation 2 (the FG-HOCBF run of
# pipelines/filter-table.mk, whole-body and joint-limit rows): ROUNDS interleaved runs of each,
# one line per run from fg-filter's --timing JSON (the 10 s loop's CPU time, realtime factor on
# it and on the run's wall time, step / control step / QP step medians in us), then the medians of each build and their
# ratio. Timing only: the outputs go to a temporary folder. Usage:
#   scripts/filter_ab.sh OUT BIN_A BIN_B [ROUNDS=3]
# OUT: a main job's output folder (make -f Makefile.examples OUT=...), BIN_A/B: fg-filter binaries
# (e.g. a copy of build/bin/fg-filter built at an older commit, and the current one).
# FG_CPU=N pins every run to CPU N (taskset): on this machine's two vCPUs the same binary runs
# at different speeds, so compare on one CPU.
set -euo pipefail
OUT=$1 A=$2 B=$3 ROUNDS=${4:-3}
E=$OUT/filter
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for r in $(seq "$ROUNDS"); do
  for X in A B; do
    BIN=${!X}
    ${FG_CPU:+taskset -c "$FG_CPU"} "$BIN" --envelope "$E/envelope.json" --method fg-hocbf --robot franka --speed-limit 0.3 -q \
      --report "$T/r.json" --timing "$T/t.json" "$E/reference.csv" -o "$T/s.csv"
    python3 - "$T/t.json" "$X" "$T/$X.txt" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
# realtime_factor_run: simulated time on the wall time of loop + verification (builds before the
# verification thread have no key: their steps' wall sum, which held the inline check, stands in)
row = (t['loop_cpu_s'] * 1e3, t['realtime_factor_cpu'], t.get('realtime_factor_run', t['realtime_factor']),
       t['step_median_us'], t['control_step_median_us'], t['qp_median_us'])
open(sys.argv[3], 'a').write(' '.join(map(str, row)) + '\n')
print('%s loop CPU %.1f ms  realtime (CPU) %.1fx  realtime (run wall) %.1fx  step %.2f us  control %.2f us  QP %.2f us' % ((sys.argv[2],) + row))
PY
  done
done
python3 - "$T/A.txt" "$T/B.txt" <<'PY'
import statistics, sys
a, b = ([list(map(float, l.split())) for l in open(f)] for f in sys.argv[1:3])
names = ['loop CPU ms', 'realtime (CPU) x', 'realtime (wall) x', 'step us', 'control us', 'QP us']
for i, n in enumerate(names):
    ma, mb = statistics.median(r[i] for r in a), statistics.median(r[i] for r in b)
    print('median %-17s A %8.2f  B %8.2f  B/A %.3f' % (n, ma, mb, mb / ma))
PY
