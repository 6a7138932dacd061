#!/usr/bin/env bash
# fg-verify as a binary: coverage gate (exit 0 / 1), report contents, determinism, bad input
# (exit 2, one "error:" line, nothing written). Data made here: a small box OBJ and envelopes.
set -u
V="$FG_BIN/fg-verify"
T="$FG_TMP/fg-verify"
rm -rf "$T" && mkdir -p "$T" && cd "$T" || exit 2
fail() { echo "FAIL: $*"; exit 1; }

# Box [-0.02,0.02] x [-0.01,0.01] x [-0.005,0.005] m, 12 triangles, outward.
cat > box.obj <<'OBJ'
v -0.02 -0.01 -0.005
v 0.02 -0.01 -0.005
v 0.02 0.01 -0.005
v -0.02 0.01 -0.005
v -0.02 -0.01 0.005
v 0.02 -0.01 0.005
v 0.02 0.01 0.005
v -0.02 0.01 0.005
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
OBJ
# The same box without its top face: open.
head -n 10 box.obj > open.obj && sed -n '13,20p' box.obj >> open.obj

env() {  # env FILE "se,se,..."
  printf '{"format":"fghocbf.envelope","version":1,"units":"m","method":"test","alpha":0.3,"superellipsoids":[%s],"total_volume":0}\n' "$2" > "$1"
}
se() {  # se cx cy cz a b c n
  printf '{"center":[%s,%s,%s],"rotation":[[1,0,0],[0,1,0],[0,0,1]],"semi_axes":[%s,%s,%s],"exponent":%s,"points":0,"volume":0}' "$@"
}
env cover.json "$(se 0 0 0 0.03 0.015 0.008 2)"
env left.json "$(se -0.01 0 0 0.016 0.015 0.008 2)"
env far.json "$(se 10 0 0 0.03 0.015 0.008 2)"
env empty.json ""
env negative.json "$(se 0 0 0 0.03 -0.015 0.008 2)"
echo '{"format":"fghocbf.envelope","version":1,' > broken.json

# 1. Covered: exit 0, complete, certified, tessellation exported.
"$V" --mesh box.obj --envelope cover.json -r cover.report.json --require-coverage 1.0 \
  --timing cover.timing.json --export-envelope cover.stl 2> cover.err
rc=$?; [ $rc -eq 0 ] || fail "covered box: exit $rc: $(cat cover.err)"
python3 - <<'PY' || fail "covered report"
import json
r = json.load(open("cover.report.json"))
c = r["coverage"]
assert c["complete"] is True and c["covered_fraction"] == 1.0, c
assert abs(c["certified_fraction"] - 1.0) < 1e-12, c
assert r["checks"]["coverage"]["pass"] is True
v = r["volume"]
assert abs(v["blade_volume"] / (0.04 * 0.02 * 0.01) - 1) < 1e-6, v  # float vertices in the loader
assert v["union_volume"] > v["blade_volume"] and 0 < v["tightness"] < 1, v
assert "timing" not in r
assert json.load(open("cover.timing.json"))["seconds"] >= 0
PY
[ -s cover.stl ] || fail "no exported envelope"
grep -q "coverage 1 (complete" cover.err || fail "summary line: $(cat cover.err)"

# 2. Determinism: same inputs and seed, byte-identical report.
"$V" --mesh box.obj --envelope cover.json -r again.report.json --require-coverage 1.0 --timing t2.json -q \
  || fail "second run"
cmp -s cover.report.json again.report.json || fail "report not byte-identical across runs"

# 3. Half the box outside: exit 1 after writing the report, region reported.
"$V" --mesh box.obj --envelope left.json -r left.report.json --require-coverage 1.0 2> left.err
rc=$?; [ $rc -eq 1 ] || fail "uncovered box: exit $rc, want 1: $(cat left.err)"
grep -q "^fg-[a-z]*: error: coverage" left.err || fail "uncovered message: $(cat left.err)"
python3 - <<'PY' || fail "uncovered report"
import json
c = json.load(open("left.report.json"))["coverage"]
assert c["complete"] is False and c["covered_fraction"] < 1.0, c
assert c["region_count"] >= 1 and c["regions"][0]["centroid"][0] > 0.0, c["regions"][0]
# The right end x = 0.02 is 0.014 m beyond the super-ellipsoid's x extent (-0.01 + 0.016);
# distances along a ray are upper bounds of the Euclidean one, and the corners lie farther.
assert 0.013 < c["worst_outside"] <= 0.02, c["worst_outside"]
assert c["worst_point"][0] > 0.006
PY
# Without a requirement the same run passes.
"$V" --mesh box.obj --envelope left.json -q > left.stdout.json || fail "no requirement: exit $?"
python3 -c "import json; assert json.load(open('left.stdout.json'))['coverage']['complete'] is False" || fail "stdout report"

# 4. Open mesh: volume figures say so, coverage still works.
"$V" --mesh open.obj --envelope cover.json -r open.report.json --require-coverage 1.0 -q || fail "open mesh: exit $?"
python3 - <<'PY' || fail "open mesh report"
import json
r = json.load(open("open.report.json"))
assert r["volume"]["blade_volume"] == "open mesh" and "tightness" not in r["volume"], r["volume"]
assert r["coverage"]["complete"] is True and r["mesh"]["closed"] is False
PY

# 5. Bad input: exit 2, exactly one line starting "error:" naming the file, nothing written.
bad() {  # bad NAME SUBSTRING args...
  local name=$1 sub=$2; shift 2
  rm -f bad.report.json
  "$V" "$@" -r bad.report.json 2> bad.err
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, want 2: $(cat bad.err)"
  [ "$(wc -l < bad.err)" -eq 1 ] || fail "$name: want one stderr line, got: $(cat bad.err)"
  grep -q "^fg-[a-z]*: error: .*$sub" bad.err || fail "$name: want '$sub' in: $(cat bad.err)"
  [ ! -e bad.report.json ] || fail "$name: report written"
}
bad far "far.json: envelope does not overlap the mesh: they are in different frames" --mesh box.obj --envelope far.json
bad scale "cover.json: envelope and mesh sizes differ by a factor .*: different units or frames" --mesh box.obj --envelope cover.json --scale 1000
bad empty "empty.json" --mesh box.obj --envelope empty.json
bad negative "negative.json: superellipsoids\[0\].semi_axes\[1\]" --mesh box.obj --envelope negative.json
bad broken "broken.json" --mesh box.obj --envelope broken.json
bad nomesh "nothere.obj" --mesh nothere.obj --envelope cover.json
bad noenv "nothere.json" --mesh box.obj --envelope nothere.json
bad clearance "require-clearance" --mesh box.obj --envelope cover.json --require-clearance 0.001
bad usage "envelope" --mesh box.obj
echo "fg-verify: all checks passed"
