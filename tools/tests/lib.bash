# Sourced by tool tests (not itself a test: ctest runs tools/tests/*.sh only):
#   . "$(dirname "$0")/lib.bash" NAME
# checks the ctest environment (FG_BIN, FG_SOURCE_DIR, FG_TMP), makes a fresh $T = $FG_TMP/NAME,
# and defines ok/bad (bad sets fail=1; the test ends with `exit $fail`) and blade FILE (a bundled
# mesh: testdata/FILE).
set -u
: "${FG_BIN:?}" "${FG_SOURCE_DIR:?}" "${FG_TMP:?}"
T="$FG_TMP/$1"; rm -rf "$T"; mkdir -p "$T"
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
blade() { echo "$FG_SOURCE_DIR/testdata/$1"; }
# small_inputs: valid inputs of every kind for the bad-input scripts (limits.sh, malformed.sh):
# MESH (rotor37), PLATE and REF (testdata/filter), and in $T cloud.ply (mesh vertices at 1 cm),
# lab.ply (K 2), env.json (its envelope) and safe.csv (a two-row trajectory). Exits 1 if the
# chain fails.
small_inputs() {
  MESH=$(blade rotor37_blade.stl)
  PLATE=$FG_SOURCE_DIR/testdata/filter/plate.json
  REF=$FG_SOURCE_DIR/testdata/filter/ref_through.csv
  "$FG_BIN/fg-sample" -q "$MESH" --mesh-vertices --max-edge 0.01 -o "$T/cloud.ply" &&
    "$FG_BIN/fg-cluster" -q -k 2 --alpha 0 "$T/cloud.ply" -o "$T/lab.ply" &&
    "$FG_BIN/fg-fit" -q "$T/lab.ply" -o "$T/env.json" || { bad "set-up chain"; exit 1; }
  printf 't,x,y,z\n0,0.5,0,0.5\n1,0.5,0.1,0.5\n' > "$T/safe.csv"
}
