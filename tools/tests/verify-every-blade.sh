#!/usr/bin/env bash
# The coverage gate on every bundled mesh (testdata/*.stl, single blades and sectors): the main job's
# chain (mesh cloud, 4 mm edges here for speed, K 4 per blade part) gives an envelope that
# fg-verify --require-coverage 1.0 accepts (exit 0, coverage 1.0); the same envelope with one
# super-ellipsoid deleted (the one enclosing most faces) is rejected: exit 1, coverage < 1, the
# missing region reported (region count > 0, a worst point outside by > 0 m), and the stderr
# summary says so.
. "$(dirname "$0")/lib.bash" verify-every-blade
n=0
for mesh in "$FG_SOURCE_DIR"/testdata/*.stl; do
  b=$(basename "$mesh" .stl); n=$((n + 1))
  if ! { "$FG_BIN/fg-sample" "$mesh" --mesh-vertices --max-edge 0.004 -q |
         "$FG_BIN/fg-cluster" -k 4 --k-per-part --alpha search --evaluations 6 --seed 1 -q |
         "$FG_BIN/fg-fit" -q -o "$T/$b.json"; }; then
    bad "$b: chain failed"; continue
  fi
  "$FG_BIN/fg-verify" --mesh "$mesh" --envelope "$T/$b.json" --require-coverage 1.0 -q -r "$T/$b.verify.json"
  rc=$?
  cov=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['coverage']['covered_fraction'])" "$T/$b.verify.json")
  [ $rc = 0 ] && [ "$cov" = 1.0 ] && ok "$b: coverage 1.0, exit 0" || bad "$b: exit $rc, coverage $cov"
  # Delete the super-ellipsoid that encloses most faces.
  python3 - "$T/$b.json" "$T/$b.minus.json" <<'EOF'
import json, sys
e = json.load(open(sys.argv[1]))
ses = e['superellipsoids']
i = max(range(len(ses)), key=lambda j: (ses[j].get('faces', ses[j]['points']), -j))
del ses[i]
e['total_volume'] = sum(s['volume'] for s in ses)
e['k'] = len(ses)
json.dump(e, open(sys.argv[2], 'w'))
EOF
  "$FG_BIN/fg-verify" --mesh "$mesh" --envelope "$T/$b.minus.json" --require-coverage 1.0 -r "$T/$b.minus.verify.json" \
    2>"$T/$b.err"
  rc=$?
  if [ $rc = 1 ] && python3 - "$T/$b.minus.verify.json" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))['coverage']
print('    covered %.4f, %d regions, worst %.4g m outside' % (c['covered_fraction'], c['region_count'], c['worst_outside']))
sys.exit(0 if c['covered_fraction'] < 1.0 and not c['complete'] and c['region_count'] > 0 and c['worst_outside'] > 0 else 1)
EOF
  then ok "$b: one super-ellipsoid deleted: exit 1, coverage < 1, region reported ($(tail -1 "$T/$b.err"))"
  else bad "$b: one super-ellipsoid deleted: exit $rc, report $(head -c 300 "$T/$b.minus.verify.json")"; fi
done
[ $n -ge 7 ] && ok "$n bundled meshes checked" || bad "only $n meshes in testdata"
exit $fail
