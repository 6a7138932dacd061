#!/usr/bin/env bash
# The make pipelines (Makefile.examples, pipelines/) end to end on a REDUCED configuration in a
# scratch folder: two blades (copies of testdata meshes, so touching one does not touch the
# checkout), the Fig. 6 table on one blade for K = 2, 4, the paper's simulation 2 on the Franka
# with a coarser cloud; then the batch through make, GNU parallel (":" = this machine) and the
# README's xargs pipe. Checks: targets made and linked from out/README.md, independent
# points-outside counts of 0, a failing step fails make, second run a no-op (make -q), touching
# one mesh redoes exactly its dependents, a clean -j2 rerun byte-identical outside timing files,
# the three batch engines giving identical trees and summaries.
# Env: FG_BIN (tools), FG_SOURCE_DIR (checkout), FG_TMP (scratch).
set -u
S=${FG_SOURCE_DIR:?}; B=$(cd "${FG_BIN:?}" && pwd); T=${FG_TMP:?}/pipelines
rm -rf "$T" && mkdir -p "$T/meshes" "$T/batchmeshes" "$T/bad" || exit 2
cd "$S" || exit 2
pass=0; failn=0
ok() { pass=$((pass + 1)); echo "ok: $*"; }
bad() { failn=$((failn + 1)); echo "FAIL: $*"; }
check() { local what=$1; shift; if "$@"; then ok "$what"; else bad "$what"; fi; }

for m in rotor67_blade naca4412_twisted_blade cascade3_naca2406; do cp "testdata/$m.stl" "$T/meshes/"; done
for m in naca4412_twisted_blade naca2410_blade; do cp "testdata/$m.stl" "$T/batchmeshes/"; done
chmod u+w "$T"/meshes/* "$T"/batchmeshes/*
REDUCED=(BIN="$B" MESH_DIR="$T/meshes" BLADES="rotor67_blade naca4412_twisted_blade" SECTORS=cascade3_naca2406
         TABLE_MESHES=naca4412_twisted_blade TABLE_K="2 4"
         SAMPLE_ARGS="--mesh-vertices --max-edge 0.004" CLUSTER_ARGS="--evaluations 4")
mk() { make -f Makefile.examples --no-print-directory "${REDUCED[@]}" "$@"; }
O=$T/out

# 1. The whole chain, -j2.
if mk OUT="$O" -j2 > "$T/run1.log" 2>&1; then ok "make -j2 (reduced) exit 0"; else bad "make -j2 exit $? (tail: $(tail -3 "$T/run1.log"))"; fi
missing=""
for f in README.md envelope-table.csv envelope-table.md timing-envelope-table.csv envelope-sweep.png \
         filter-table.csv filter-table.md timing-filter-table.csv fig7.png endoscope.png arm.png \
         filter/verify.json filter/report-fg-hocbf.json filter/safe-apf.csv; do
  [ -s "$O/$f" ] || missing+=" $f"
done
for b in rotor67_blade naca4412_twisted_blade cascade3_naca2406; do
  for f in cloud.ply clustered.ply envelope.json verify.json envelope.png; do [ -s "$O/blades/$b/$f" ] || missing+=" blades/$b/$f"; done
done
check "every target made${missing:+ (missing:$missing)}" test -z "$missing"
links=$(grep -o '](\([^)]*\))' "$O/README.md" 2>/dev/null | sed 's/^](\(.*\))$/\1/' | sort -u)
dead=""; for l in $links; do [ -s "$O/$l" ] || dead+=" $l"; done
check "out/README.md links $(echo "$links" | wc -w) files, all present${dead:+ (dead:$dead)}" test -n "$links" -a -z "$dead"
# Independent check (scripts/fgpy.py, python) of one table envelope and the rows of the table.
check "check_envelope.py: optimal K=4 encloses its cloud" \
  python3 scripts/check_envelope.py "$O/blades/naca4412_twisted_blade/cloud.ply" "$O/table/naca4412_twisted_blade/optimal-k4.json"
check "envelope-table.csv: 10 rows (5 methods incl. mvee, K 2 and 4), every points_outside 0" \
  python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); sys.exit(not (len(r)==10 and all(x['points_outside']=='0' for x in r)))" "$O/envelope-table.csv"
check "filter-table.csv: 4 methods, FG-HOCBF (both guidances) and HOCBF safe, FG-HOCBF reaches the goal" \
  python3 -c "import csv,sys; r={x['method']:x for x in csv.DictReader(open(sys.argv[1]))}; sys.exit(not (sorted(r)==['apf','fg-hocbf','fg-hocbf-paper','hocbf'] and all(r[m]['safe']=='yes' and r[m]['fg_filter_safe']=='yes' for m in ('fg-hocbf','fg-hocbf-paper','hocbf')) and r['fg-hocbf']['goal_reached']=='yes'))" "$O/filter-table.csv"

check "cascade3_naca2406 (3 blades, K 6 = 2 per blade): both passages open in verify.json" \
  python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['free_space']; p=f['passages']; sys.exit(not (len(p)>=2 and all(q['free_gap']['min']>0 for q in p) and f['min_clearance']>0))" "$O/blades/cascade3_naca2406/verify.json"

# 2. A failing step fails make and leaves no partial target.
printf 'solid broken\n facet normal 0 0 1\n' > "$T/bad/broken.stl"
mk OUT="$T/badout" MESH_DIR="$T/bad" BLADES=broken blades > "$T/bad.log" 2>&1; rc=$?
check "broken mesh: make fails (exit $rc), tool error shown, no cloud left" \
  test "$rc" -ne 0 -a ! -e "$T/badout/blades/broken/cloud.ply" -a -n "$(grep '^fg-[a-z]*: error:' "$T/bad.log")"

# 3. Second run: nothing to do.
mk OUT="$O" -q; check "second run: make -q exit 0" test $? -eq 0
mk OUT="$O" > "$T/run2.log" 2>&1
check "second run executes no recipe" test -z "$(grep -v "Nothing to be done" "$T/run2.log")"

# 4. Touch one mesh: exactly its dependents are redone.
stamp() { find "$O" -type f ! -name 'timing*' -newer "$T/touch.ref" | sed "s|^$O/||" | LC_ALL=C sort; }
sleep 1; touch "$T/touch.ref"; sleep 1
touch "$T/meshes/naca4412_twisted_blade.stl"
mk OUT="$O" -j2 > "$T/run3.log" 2>&1; rc=$?
redone=$(stamp | tr '\n' ' ')
expect="README.md blades/naca4412_twisted_blade/cloud.ply blades/naca4412_twisted_blade/clustered.ply blades/naca4412_twisted_blade/envelope.json blades/naca4412_twisted_blade/envelope.png blades/naca4412_twisted_blade/verify.json envelope-sweep.png envelope-table.csv envelope-table.md table/naca4412_twisted_blade/mvee-k2.json table/naca4412_twisted_blade/mvee-k4.json table/naca4412_twisted_blade/mvse-k2.json table/naca4412_twisted_blade/mvse-k4.json table/naca4412_twisted_blade/optimal-k2.json table/naca4412_twisted_blade/optimal-k4.json table/naca4412_twisted_blade/paper-k2.json table/naca4412_twisted_blade/paper-k4.json table/naca4412_twisted_blade/sphere-k2.json table/naca4412_twisted_blade/sphere-k4.json "
check "touch naca4412 mesh: exit $rc, redone exactly its blade, its table runs, the table, sweep, index" \
  test "$rc" -eq 0 -a "$redone" = "$expect"
[ "$redone" = "$expect" ] || echo "  redone: $redone"
mk OUT="$O" -q; check "after the touch: make -q exit 0" test $? -eq 0

# 5. A clean -j2 rerun is byte-identical outside timing* files.
mv "$O" "$T/out1"
mk OUT="$O" -j2 > "$T/run4.log" 2>&1; rc=$?
# Both trees were made under the same OUT path, so paths written into outputs agree too.
check "clean rerun exit $rc, byte-identical to the first run (pipelines/compare.sh)" \
  pipelines/compare.sh "$T/out1" "$O"

# 6. The batch: make -j2, GNU parallel on this machine, the README's xargs pipe, each into the same
# folder $T/mb/batch (verify.json records its input paths), compared with the make result.
mk OUT="$T/mb" batch MESHES="$T/batchmeshes/" -j2 > "$T/batch.log" 2>&1; rc=$?
check "make batch: exit $rc, summary.csv with 2 meshes, both ok" \
  python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); sys.exit(not ([x['mesh'] for x in r]==['naca2410_blade','naca4412_twisted_blade'] and all(x['status']=='ok' and x['coverage']=='1.0' and x['union_volume'] for x in r)))" "$T/mb/batch/summary.csv"
check "make batch: timing-summary.csv has the times" test "$(wc -l < "$T/mb/batch/timing-summary.csv" 2>/dev/null)" = 3
mk OUT="$T/mb" batch MESHES="$T/batchmeshes/" -q; check "make batch second run: make -q exit 0" test $? -eq 0
cp -a "$T/mb/batch" "$T/batch.make"
if command -v parallel > /dev/null; then
  rm -rf "$T/mb/batch"
  (export BIN="$B" SAMPLE_ARGS="--mesh-vertices --max-edge 0.004" CLUSTER_ARGS="--evaluations 4"
   pipelines/parallel.sh "$T/batchmeshes" "$T/mb/batch" :) > "$T/parallel.log" 2>&1; rc=$?
  check "pipelines/parallel.sh (local ':'): exit $rc, tree identical to make batch" \
    pipelines/compare.sh "$T/batch.make" "$T/mb/batch"
  check "GNU parallel job log lists 2 jobs" test "$(awk 'NR > 1' "$T/mb/batch/timing-joblog.txt" 2>/dev/null | wc -l)" = 2
else
  bad "GNU parallel is not installed (Debian package parallel, scripts/deps.sh)"
fi
rm -rf "$T/mb/batch"
(export BIN="$B" SAMPLE_ARGS="--mesh-vertices --max-edge 0.004" CLUSTER_ARGS="--evaluations 4"
 pipelines/jobs.sh "$T/batchmeshes" "$T/mb/batch" | xargs -P 2 -I{} sh -c {} &&
 python3 scripts/batch_summary.py "$T/mb/batch" > "$T/mb/batch/summary.csv") > "$T/xargs.log" 2>&1; rc=$?
check "README xargs pipe: exit $rc, tree identical to make batch" pipelines/compare.sh "$T/batch.make" "$T/mb/batch"
# A broken mesh in the batch is listed 'failed' by the summary only after make has failed.
cp "$T/bad/broken.stl" "$T/batchmeshes/"
mk OUT="$T/mb" batch MESHES="$T/batchmeshes/" > "$T/batch2.log" 2>&1; rc=$?
check "make batch with a broken mesh: exit $rc (non-zero), FAILED marker, no verify.json" \
  test "$rc" -ne 0 -a -s "$T/mb/batch/broken/FAILED" -a ! -e "$T/mb/batch/broken/verify.json"

echo "$pass passed, $failn failed"
[ "$failn" -eq 0 ]
