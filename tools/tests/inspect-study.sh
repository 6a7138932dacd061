#!/usr/bin/env bash
# One small inspection case that is not in the repository, end to end (scripts/inspect_study.py
# --quick): rotor37_sector5 placed by a seeded random transform, enveloped, fg-verify --transform
# accepted, a reachable target on a passage centreline and a blocked one, short dwells at the
# start, the target, between and the end; fg-hocbf reaches the target within 1 mm over its dwell
# (the tip from the q columns), reports the blocked one missed ("inside the grown envelope",
# exit 1), keeps the tip, shaft and links outside the envelope and the shaft's surface >= 1 mm
# from it (scripts/check_trajectory.py), its path with the dwells is within 1 mm of its path
# without them (fg-filter --tracking decoupled, the study's default), and the dwells change its
# path by no more than 1 mm beyond hocbf's change (the guidance keeps working through them).
set -u
BIN=${FG_BIN:?}
SRC=${FG_SOURCE_DIR:?}
T=${FG_TMP:-/tmp}/inspect-study.$$
mkdir -p "$T"
trap 'rm -rf "$T"' EXIT
PY=/usr/bin/python3  # numpy (python3-numpy, scripts/deps.sh)
if ! "$PY" -c "import numpy" 2> /dev/null; then echo "FAIL: $PY has no numpy (scripts/deps.sh installs python3-numpy)"; exit 1; fi
if ! "$BIN/fg-filter" --help 2>&1 | grep -q franka; then echo "skip: no franka"; exit 0; fi
"$PY" "$SRC/scripts/inspect_study.py" --quick --cases 1 --seed 7 --bin "$BIN" --out "$T/w" --mesh-stride 50 \
  --stride 50 > "$T/out.txt" 2>&1
rc=$?
cat "$T/out.txt"
fail=0
if [ $rc -ne 0 ]; then echo "FAIL: inspect_study.py --quick exit $rc (want 0: every verdict holds)"; fail=1; fi
for v in "reachable targets within 1 mm over the dwell" "blocked target missed, reason, exit 1" \
         "tip, shaft, links outside; shaft >= 1 mm; limits" \
         "dwells: fg-hocbf's path with dwells within 1 mm of its path without" \
         "dwells: fg-hocbf's path difference within 1 mm of hocbf's" \
         "fg-verify --transform accepted"; do
  if grep -F -- "- $v" "$T/out.txt" | grep -q ": yes$"; then echo "ok: $v"; else echo "FAIL: $v"; fail=1; fi
done
[ $fail -eq 0 ] || exit 1
echo "ok: one unseen inspection case end to end"
