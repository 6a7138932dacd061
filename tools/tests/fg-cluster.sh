#!/usr/bin/env bash
# fg-cluster as a binary: `fg-sample | fg-cluster -k 6 --alpha search --seed 1 | fg-fit` on the
# bundled blades (every point and mesh point inside by an independent Python sigma, closed-form
# volumes, byte-identical reruns), comments passed through, and bad inputs (exit 2, nothing written).
. "$(dirname "$0")/lib.bash" fg-cluster
check_py="$FG_SOURCE_DIR/tools/tests/fit_check.py"

for b in rotor37_blade.stl rotor67_blade.stl; do
  m=$(blade "$b")
  for run in 1 2; do
    "$FG_BIN/fg-sample" -q --cover-spacing 0.003 "$m" | "$FG_BIN/fg-cluster" -q -k 6 --alpha search --evaluations 6 --seed 1 --ascii > "$T/$b.$run.ply" &&
      "$FG_BIN/fg-fit" -q "$T/$b.$run.ply" > "$T/$b.$run.json" || bad "$b: chain failed (run $run)"
  done
  cmp -s "$T/$b.1.ply" "$T/$b.2.ply" && cmp -s "$T/$b.1.json" "$T/$b.2.json" && ok "$b: byte-identical" || bad "$b: reruns differ"
  grep -q "^comment fghocbf cover_radius" "$T/$b.1.ply" && ok "$b: sampler comments kept" || bad "$b: comments lost"
  line=$(grep "^comment fghocbf cluster k 6 alpha" "$T/$b.1.ply")
  [[ "$line" == *" seed 1 normals "*" evaluations "*" volume "* ]] && ok "$b: $line" || bad "$b: cluster comment '$line'"
  if out=$(python3 "$check_py" "$T/$b.1.json" "$T/$b.1.ply" "$m"); then ok "$b: $out"; else bad "$b: $out"; fi
done

m=$(blade rotor37_blade.stl)
"$FG_BIN/fg-sample" -q --cover-spacing 0.003 "$m" > "$T/cloud.ply"
# --objective: fast (proxy, default, with the re-ranking of the best 2 alphas and alpha 0 by the
# full fit) and full are both recorded; same seed and budget.
for obj in "fast rerank 2" full; do
  o=${obj%% *}
  "$FG_BIN/fg-cluster" -q -k 4 --alpha search --population 2 --generations 2 --objective $o "$T/cloud.ply" > "$T/obj_$o.ply" 2>/dev/null &&
    grep -q "^comment fghocbf cluster .* objective $obj\$" "$T/obj_$o.ply" && ok "--objective $obj recorded" || bad "--objective $obj"
done
"$FG_BIN/fg-cluster" -q -k 4 --alpha search --population 2 --generations 2 --rerank 0 "$T/cloud.ply" > "$T/obj_r0.ply" 2>/dev/null &&
  grep -q "^comment fghocbf cluster .* objective fast\$" "$T/obj_r0.ply" && ok "--rerank 0 recorded" || bad "--rerank 0"
# With re-ranking the recorded volume is the full fit's: fg-fit on the output without refinement
# gives it exactly; fg-fit's default (Lloyd on volume after the fit) is never larger.
v_rec=$(grep -a -o ' volume [^ ]*' "$T/obj_fast.ply" | head -1 | cut -d' ' -f3)
total_volume() { python3 -c "import json, sys; print(repr(json.load(sys.stdin)['total_volume']))"; }
v_fit=$("$FG_BIN/fg-fit" -q --refine 0 "$T/obj_fast.ply" | total_volume)
[ -n "$v_rec" ] && python3 -c "import sys; sys.exit(float(sys.argv[1]) != float(sys.argv[2]))" "$v_rec" "$v_fit" && ok "re-ranked volume = fg-fit --refine 0's ($v_fit)" || bad "re-ranked volume $v_rec vs fg-fit $v_fit"
v_def=$("$FG_BIN/fg-fit" -q "$T/obj_fast.ply" | total_volume)
[ -n "$v_def" ] && python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)" "$v_def" "$v_fit" &&
  ok "fg-fit's default (refined) $v_def <= $v_fit" || bad "refined volume $v_def vs unrefined $v_fit"
# The re-ranked winner's full fit goes down the pipe (fit_cache.hpp): one 'fghocbf fit' line per
# cluster; fg-fit takes it and writes the bytes of a cold fit (the same cloud without the lines).
[ "$(grep -a -c '^comment fghocbf fit [0-9a-f]\{16\} ' "$T/obj_fast.ply")" -eq 4 ] && ok "4 fit lines after re-ranking" || bad "fit lines"
grep -a -q '^comment fghocbf fit ' "$T/obj_r0.ply" && bad "fit lines without re-ranking" || ok "no fit lines with --rerank 0"
python3 - "$T/obj_fast.ply" "$T/obj_cold.ply" <<'EOF'
import sys
b = open(sys.argv[1], 'rb').read(); e = b.index(b'end_header\n') + 11
h = [l for l in b[:e].decode().split('\n') if not l.startswith('comment fghocbf fit ')]
open(sys.argv[2], 'wb').write('\n'.join(h).encode() + b[e:])
EOF
"$FG_BIN/fg-fit" -q "$T/obj_fast.ply" -o "$T/fit_cached.json" && "$FG_BIN/fg-fit" -q "$T/obj_cold.ply" -o "$T/fit_cold.json" &&
  cmp -s "$T/fit_cached.json" "$T/fit_cold.json" && ok "fg-fit with the search's fits = cold fit, byte for byte" || bad "cached fit differs"
# Determinism independent of the thread count: one core against all of them.
taskset -c 0 "$FG_BIN/fg-cluster" -q -k 4 --alpha search --population 2 --generations 2 "$T/cloud.ply" > "$T/obj_1core.ply" 2>/dev/null &&
  cmp -s "$T/obj_fast.ply" "$T/obj_1core.ply" && ok "fg-cluster on one core: the same bytes" || bad "fg-cluster on one core differs"
taskset -c 0 "$FG_BIN/fg-fit" -q "$T/obj_cold.ply" -o "$T/fit_1core.json" && cmp -s "$T/fit_cold.json" "$T/fit_1core.json" &&
  ok "fg-fit on one core: the same bytes" || bad "fg-fit on one core differs"
expect2() {
  local name="$1" sub="$2"; shift 2
  rm -f "$T/out.ply"
  "$@" -o "$T/out.ply" 2> "$T/err.txt" > /dev/null; local rc=$?
  if [ $rc -eq 2 ] && grep -q "^fg-[a-z]*: error: .*$sub" "$T/err.txt" && [ ! -e "$T/out.ply" ] && [ "$(grep -c '^fg-[a-z]*: error:' "$T/err.txt")" -eq 1 ]; then ok "bad input: $name"
  else bad "bad input: $name (rc $rc: $(cat "$T/err.txt"))"; fi
}
expect2 "K > the envelope limit" "a finite number in" "$FG_BIN/fg-cluster" -k 99999999 "$T/cloud.ply"
expect2 "K = 0" "a finite number in" "$FG_BIN/fg-cluster" -k 0 "$T/cloud.ply"
"$FG_BIN/fg-sample" -q --points 20 --seed 1 "$m" > "$T/small.ply"
expect2 "K > points" "K = 30" "$FG_BIN/fg-cluster" -k 30 "$T/small.ply"
expect2 "alpha > 1" "alpha" "$FG_BIN/fg-cluster" --alpha 1.5 "$T/cloud.ply"
expect2 "alpha text" "alpha" "$FG_BIN/fg-cluster" --alpha abc "$T/cloud.ply"
expect2 "bad normals mode" "normals" "$FG_BIN/fg-cluster" --normals sideways "$T/cloud.ply"
expect2 "bad search" "search" "$FG_BIN/fg-cluster" --search annealing "$T/cloud.ply"
expect2 "bad objective" "objective" "$FG_BIN/fg-cluster" --objective quick "$T/cloud.ply"
expect2 "negative rerank" "rerank" "$FG_BIN/fg-cluster" --rerank -1 "$T/cloud.ply"
expect2 "bad weights" "weights" "$FG_BIN/fg-cluster" --weights heavy "$T/cloud.ply"
expect2 "area weights without faces" "needs a mesh cloud" "$FG_BIN/fg-cluster" --weights area "$T/cloud.ply"

# --weights area on a mesh cloud: recorded in the cluster comment, the labels differ from the
# unweighted ones, and fg-fit's envelope holds every point and triangle (independent check).
mesh_cloud="$T/meshcloud.ply"
"$FG_BIN/fg-sample" -q "$m" > "$mesh_cloud"
"$FG_BIN/fg-cluster" -q -k 6 --alpha 0.3 --weights area --ascii "$mesh_cloud" > "$T/area.ply" &&
  "$FG_BIN/fg-cluster" -q -k 6 --alpha 0.3 --ascii "$mesh_cloud" > "$T/noweights.ply" &&
  "$FG_BIN/fg-fit" -q "$T/area.ply" > "$T/area.json" || bad "--weights area chain failed"
grep -q '^comment fghocbf cluster k 6 alpha 0.3 .* weights area' "$T/area.ply" && ok "--weights area recorded" || bad "--weights area not recorded"
grep -q '^comment fghocbf cluster .*weights' "$T/noweights.ply" && bad "weights recorded without --weights" || ok "no weights key by default"
cmp -s "$T/area.ply" "$T/noweights.ply" && bad "--weights area changed nothing" || ok "--weights area changes the clustering"
if out=$(python3 "$check_py" "$T/area.json" "$T/area.ply" "$m"); then ok "--weights area: $out"; else bad "--weights area: $out"; fi
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nend_header\n' > "$T/empty.ply"
expect2 "empty cloud" "empty" "$FG_BIN/fg-cluster" "$T/empty.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nend_header\n0 0 0 0 0 0\n1 0 0 0 0 1\n0 1 0 0 0 1\n' > "$T/zero.ply"
expect2 "zero normal" "normal" "$FG_BIN/fg-cluster" -k 1 --alpha 0.5 "$T/zero.ply"
# --restarts-at: zero-and-best is the default's bytes and refits a superset of zero's candidates,
# so its recorded (full, re-ranked) volume is never larger; a bad value is one error line, exit 2.
n=$(blade naca2410_blade.stl)
"$FG_BIN/fg-sample" -q --points 5000 --seed 1 "$n" > "$T/naca.ply"
for mode in default zero zero-and-best; do
  a=(); [ $mode = default ] || a=(--restarts-at $mode)
  "$FG_BIN/fg-cluster" -q -k 6 --seed 3 "${a[@]}" "$T/naca.ply" > "$T/ra_$mode.ply" || bad "--restarts-at $mode failed"
done
cmp -s "$T/ra_default.ply" "$T/ra_zero-and-best.ply" && ok "--restarts-at zero-and-best: the default's bytes" ||
  bad "--restarts-at zero-and-best differs from the default"
rv() { grep -a -o '^comment fghocbf cluster .* volume [^ ]*' "$1" | sed 's/.* volume //'; }
python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(not b <= a)" "$(rv "$T/ra_zero.ply")" "$(rv "$T/ra_zero-and-best.ply")" &&
  ok "--restarts-at zero-and-best: re-ranked volume $(rv "$T/ra_zero-and-best.ply") <= zero's $(rv "$T/ra_zero.ply")" ||
  bad "--restarts-at zero-and-best: re-ranked volume larger than zero's"
expect2 "--restarts-at bogus" "restarts-at" "$FG_BIN/fg-cluster" --restarts-at bogus "$T/naca.ply"
exit $fail
