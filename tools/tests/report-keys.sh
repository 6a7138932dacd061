#!/usr/bin/env bash
# Every key of fresh fg-verify and fg-filter reports on bundled data is documented: named in
# formats/README.md or the tool's page (scripts/check_report_keys.py lists the others).
. "$(dirname "$0")/lib.bash" report-keys
S=$FG_SOURCE_DIR
check() {  # report, docs...
  local r=$1; shift
  if out=$(python3 "$S/scripts/check_report_keys.py" "$r" "$@"); then ok "$(basename "$r"): every key documented"
  else bad "$(basename "$r"): undocumented keys: $(echo $out)"; fi
}
# fg-verify: a multi-blade mesh with both checks, and an envelope that leaves part of a blade out.
"$FG_BIN/fg-sample" -q "$S/testdata/cascade3_naca2406.stl" --max-edge 0.01 |
  "$FG_BIN/fg-cluster" -q -k 2 --k-per-part --alpha 0 | "$FG_BIN/fg-fit" -q --refine 0 -o "$T/c3.json" &&
  "$FG_BIN/fg-verify" -q --mesh "$S/testdata/cascade3_naca2406.stl" --envelope "$T/c3.json" \
    --require-coverage 1 --require-clearance 0.001 -r "$T/verify.json" || bad "fg-verify on cascade3"
python3 - "$T/c3.json" "$T/small.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
for s in e['superellipsoids']: s['semi_axes'] = [a * 0.9 for a in s['semi_axes']]
json.dump(e, open(sys.argv[2], 'w'))
PY
"$FG_BIN/fg-verify" -q --mesh "$S/testdata/cascade3_naca2406.stl" --envelope "$T/small.json" -r "$T/verify-incomplete.json"
for r in verify.json verify-incomplete.json; do check "$T/$r" "$S/formats/README.md" "$S/docs/tools/fg-verify.md"; done

# fg-filter: the Franka with each guidance, the point robot, APF.
E=$S/testdata/filter/plate.json R=$S/testdata/filter/ref_through.csv
"$FG_BIN/fg-filter" -q --envelope "$E" "$R" -o /dev/null --report "$T/franka-plan.json" --allow-unfinished 2>/dev/null
"$FG_BIN/fg-filter" -q --envelope "$E" "$R" -o /dev/null --guidance paper --report "$T/franka-paper.json" --allow-unfinished 2>/dev/null
"$FG_BIN/fg-filter" -q --robot point --envelope "$E" "$R" -o /dev/null --report "$T/point.json" --allow-unfinished 2>/dev/null
"$FG_BIN/fg-filter" -q --method apf --envelope "$E" "$R" -o /dev/null --report "$T/apf.json" --allow-unfinished --allow-unsafe 2>/dev/null
for r in franka-plan franka-paper point apf; do
  [ -s "$T/$r.json" ] || { bad "fg-filter $r: no report"; continue; }
  check "$T/$r.json" "$S/formats/README.md" "$S/docs/tools/fg-filter.md"
done
exit $fail
