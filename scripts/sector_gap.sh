#!/usr/bin/env bash
# The narrowest envelope gap of a sector under different clusterings (docs/envelope.md):
#   scripts/sector_gap.sh [BIN] [MESH] [OUT] -- "-k 6" "-k 20" "-k 6 --k-per-part" ...
# For each fg-cluster argument set: the default chain (fg-sample | fg-cluster ARGS --alpha search
# --seed 1 | fg-fit), then fg-verify query on it: per neighbouring pair the true narrowest gap and
# the envelope's gap there (m), the super-ellipsoid count, and the verify report's min clearance.
set -euo pipefail
BIN=${1:-build/bin}
MESH=${2:-testdata/rotor37_sector5.stl}
OUT=${3:-out/sector_gap}
shift 3 || true
[ "${1:-}" = "--" ] && shift
[ $# -gt 0 ] || set -- "-k 6" "-k 20" "-k 6 --k-per-part"
mkdir -p "$OUT"
"$BIN/fg-sample" "$MESH" -q -o "$OUT/cloud.ply"
echo "clustering | super-ellipsoids | min clearance (m) | per neighbouring pair: true gap / envelope gap (m)"
for args in "$@"; do
  tag=$(echo "$args" | tr -c 'a-z0-9' '_')
  # shellcheck disable=SC2086
  "$BIN/fg-cluster" "$OUT/cloud.ply" $args --alpha search --seed 1 -q 2>"$OUT/$tag.warn" | "$BIN/fg-fit" -q -o "$OUT/$tag.json"
  "$BIN/fg-verify" --mesh "$MESH" --envelope "$OUT/$tag.json" -q -r "$OUT/$tag.report.json"
  "$BIN/fg-verify" query --mesh "$MESH" --envelope "$OUT/$tag.json" --stations 0 -q -r "$OUT/$tag.query.json"
  python3 - "$args" "$OUT/$tag.json" "$OUT/$tag.report.json" "$OUT/$tag.query.json" <<'PY'
import json, sys
args, env, rep, q = sys.argv[1:]
n = len(json.load(open(env))["superellipsoids"])
mc = json.load(open(rep))["free_space"]["min_clearance"]
pairs = ", ".join("%d-%d %.4f / %.4f" % (p["blades"][0], p["blades"][1], p["narrowest"]["width"], p["narrowest"]["envelope_gap"])
                  for p in json.load(open(q))["passages"])
print("%s | %d | %.4f | %s" % (args, n, mc, pairs))
PY
done
