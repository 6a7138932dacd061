# libFuzzer target for the mesh readers without assimp (-DFG_FUZZ=ON, scripts/fuzz.sh).
fg_add_fuzzers(fg_envelope_core ${CMAKE_CURRENT_SOURCE_DIR})
