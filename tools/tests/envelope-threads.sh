#!/usr/bin/env bash
# The default envelope chain (alpha search with its re-ranking and k-means restarts, fg-fit's
# refinement and boundary shifts) gives the same bytes on one core as on every core, and again on
# a second run; fg-fit --effort: every level gives the same bytes on one core, `default` is the
# default, `quick` still encloses every point and face, and a bad level is one error line, exit 2.
. "$(dirname "$0")/lib.bash" envelope-threads
MESH=$(blade rotor37_blade.stl)
"$FG_BIN/fg-sample" -q "$MESH" --max-edge 0.006 --seed 1 -o "$T/cloud.ply" || { bad "fg-sample"; exit 1; }
chain() {  # chain OUT_PREFIX [taskset args...]
  local p=$1; shift
  "$@" "$FG_BIN/fg-cluster" -q -k 4 --alpha search --seed 3 "$T/cloud.ply" -o "$T/$p.ply" &&
    "$@" "$FG_BIN/fg-fit" -q "$T/$p.ply" -o "$T/$p.json"
}
chain all || bad "the chain on every core"
chain one taskset -c 0 || bad "the chain on one core"
chain again || bad "the chain, second run"
cmp -s "$T/all.ply" "$T/one.ply" && cmp -s "$T/all.json" "$T/one.json" && ok "one core = every core, byte for byte" ||
  bad "one core differs from every core"
cmp -s "$T/all.ply" "$T/again.ply" && cmp -s "$T/all.json" "$T/again.json" && ok "second run identical" ||
  bad "second run differs"
grep -q "re-ranked alpha 0 k-means seed 4" <("$FG_BIN/fg-cluster" -v -k 4 --alpha search --seed 3 "$T/cloud.ply" -o /dev/null 2>&1) &&
  ok "the re-ranking refits a restart seed" || bad "no restart seed in the re-ranking"

for e in quick default thorough; do
  "$FG_BIN/fg-fit" -q "$T/all.ply" --effort $e -o "$T/e_$e.json" && taskset -c 0 "$FG_BIN/fg-fit" -q "$T/all.ply" --effort $e -o "$T/e1_$e.json" &&
    cmp -s "$T/e_$e.json" "$T/e1_$e.json" && ok "--effort $e: runs, one core = every core" || bad "--effort $e"
done
cmp -s "$T/e_default.json" "$T/all.json" && ok "--effort default is the default" || bad "--effort default differs from the default"
python3 "$FG_SOURCE_DIR/tools/tests/fit_check.py" "$T/e_quick.json" "$T/all.ply" >/dev/null 2>&1 &&
  ok "--effort quick: every point and face enclosed" || bad "--effort quick: not enclosed"
err=$("$FG_BIN/fg-fit" -q "$T/all.ply" --effort fast -o "$T/bad.json" 2>&1); rc=$?
[ $rc -eq 2 ] && [ "$(echo "$err" | grep -c 'error:')" = 1 ] && echo "$err" | grep -q -- "--effort" && [ ! -e "$T/bad.json" ] &&
  ok "a bad --effort: one error line, exit 2, no output" || bad "bad --effort: rc $rc: $err"
exit $fail
