# libFuzzer target for the sweep table reader (-DFG_FUZZ=ON, scripts/fuzz.sh).
fg_add_fuzzers(fg_plot ${CMAKE_CURRENT_SOURCE_DIR})
