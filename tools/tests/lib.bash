# Sourced by tool tests (not itself a test: ctest runs tools/tests/*.sh only):
#   . "$(dirname "$0")/lib.bash" NAME
# checks the ctest environment (FG_BIN, FG_SOURCE_DIR, FG_TMP), makes a fresh $T = $FG_TMP/NAME,
# and defines ok/bad (bad sets fail=1; the test ends with `exit $fail`) and blade FILE (a bundled
# mesh: testdata/FILE, else the shared copy).
set -u
: "${FG_BIN:?}" "${FG_SOURCE_DIR:?}" "${FG_TMP:?}"
T="$FG_TMP/$1"; rm -rf "$T"; mkdir -p "$T"
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
blade() { local f="$FG_SOURCE_DIR/testdata/$1"; [ -f "$f" ] || f="/work/shared/blades/meshes/$1"; echo "$f"; }
