# libFuzzer targets for the readers of formats/ (configure with -DFG_FUZZ=ON and clang; see
# scripts/fuzz.sh and docs/robustness.md). One executable per *_fuzz.cpp.
fg_add_fuzzers(fg_formats ${CMAKE_CURRENT_SOURCE_DIR})
