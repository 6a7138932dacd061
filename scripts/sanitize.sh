#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMake -DFG_SANITIZE=ON,
# GCC, RelWithDebInfo) in build-asan-fast/ (--ci, --formats: build-asan/), at nice 19. Any
# sanitizer report fails the test it happens in (halt_on_error, exit code 23 for ASan). Usage:
#   scripts/sanitize.sh            the whole project and every test (29 min with a fresh build on
#                                  2 cores)
#   scripts/sanitize.sh --short    formats unit tests and the tool tests
#   scripts/sanitize.sh --formats  the formats and geometry unit tests only (a fresh build of the
#                                  formats tests alone: 4 min 45 s here; the tools: about half an hour)
#   scripts/sanitize.sh --ci       what CI runs (.ci/run): the formats unit tests and the tool
#                                  tests of fg-filter, the one tool built without PCL and CGAL (a
#                                  fresh build and run of these at -O1 -g1: 5 min 5 s on 2 cores)
#   scripts/sanitize.sh ARGS...    ARGS passed to ctest (e.g. -R formats)
set -euo pipefail
cd "$(dirname "$0")/.."
# --ci and --formats build every check (FG_SANITIZE, build-asan/); the whole suite and --short
# build FG_SANITIZE_FAST (build-asan-fast/): without ASan's use-after-scope and UBSan's null,
# alignment and pointer-overflow checks, which make Eigen code 6-20x slower (CMakeLists.txt).
# --ci and --formats compile at -O1 -g1 (line tables only) instead of RelWithDebInfo's -O2 -g:
# the checks are the same (ASan's own recommended level), the reports keep file:line, and the
# build is shorter (--ci: 5 min 5 s with a fresh build on 2 cores).
OPT=()
case "${1:-}" in
  --ci|--formats) BUILD=${FG_ASAN_BUILD_DIR:-build-asan}; FAST=OFF
                  OPT=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG") ;;
  *) BUILD=${FG_ASAN_BUILD_DIR:-build-asan-fast}; FAST=ON ;;
esac
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:exitcode=23:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export FG_SANITIZED=1  # tools/tests/limits.sh: no wall-time / memory bounds under ASan
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Leaks inside system libraries we do not own (suppressions, one per line, documented there).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
[ -f "$BUILD/CMakeCache.txt" ] ||
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${OPT[@]}" -DFG_SANITIZE=ON -DFG_SANITIZE_FAST=$FAST >/dev/null
ARGS=("$@")
if [ "${1:-}" = --formats ] || [ "${1:-}" = --ci ]; then
  tests='envelope_json|examples|io|ply|ply_metadata|trajectory_csv'
  # --formats adds the geometry unit tests; CI leaves them out (about two more minutes of build)
  [ "$1" = --formats ] && tests="$tests|clearance|ray_superellipsoid|superellipsoid|tessellate|whole_power"
  targets=$(cd "$BUILD" && make help | grep -o -E '[a-z_]+_test$' | grep -E "^($tests)_test\$" | tr '\n' ' ')
  [ "$1" = --ci ] && targets="$targets fg-filter"
  nice -n 19 cmake --build "$BUILD" -j"${FG_JOBS:-2}" --target $targets
  cd "$BUILD"
  fail=0
  for t in $targets; do
    [ "$t" = fg-filter ] && continue
    exe=formats/$t
    [ -x "$exe" ] || exe=geometry/$t
    [ -x "$exe" ] || { echo "FAIL $t: not built"; fail=1; continue; }
    nice -n 19 "./$exe" --gtest_brief=1 || { echo "FAIL $t"; fail=1; }
  done
  if [ "$1" = --ci ]; then  # fg-filter's two main tool tests (every Franka and point-robot run, bad input);
    # the targets and re-timing tests run in the Release suite only
    nice -n 19 ctest --output-on-failure --timeout 600 -R '^tool\.fg-filter(-franka)?$' || fail=1
  fi
  exit $fail
elif [ "${1:-}" = --short ]; then
  # formats unit tests and the tool tests: the tools and the formats tests only.
  targets=$(cd "$BUILD" && make help | grep -o -E '(fg-[a-z]+|[a-z_]+_test)$' |
            grep -E '^fg-|^(envelope_json|examples|io|ply|trajectory_csv)_test$' | tr '\n' ' ')
  nice -n 19 cmake --build "$BUILD" -j"${FG_JOBS:-2}" --target $targets
  cd "$BUILD"
  fail=0
  for t in formats/*_test; do nice -n 19 "./$t" --gtest_brief=1 || { echo "FAIL $t"; fail=1; }; done
  # tool.regress checks volumes and coverage only here (FG_SANITIZED); FG_TOOL_TESTS narrows the set.
  nice -n 19 ctest --output-on-failure -j"${FG_JOBS:-2}" --timeout 3000 -R "${FG_TOOL_TESTS:-^tool\.}" || fail=1
  exit $fail
else
  nice -n 19 cmake --build "$BUILD" -j"${FG_JOBS:-2}"
fi
cd "$BUILD"
nice -n 19 ctest --output-on-failure -j"${FG_JOBS:-2}" --timeout 3000 "${ARGS[@]}"
