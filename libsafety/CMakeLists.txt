file(GLOB FG_SAFETY_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(fg_safety STATIC ${FG_SAFETY_SRC})
target_include_directories(fg_safety PUBLIC include)
target_link_libraries(fg_safety PUBLIC fg_geometry fg_formats Eigen3::Eigen PRIVATE fg::kdl ${FG_NLOPT} Threads::Threads fg_warnings)
fg_add_gtests(fg_safety tests fg::kdl ${FG_NLOPT})

# The Franka Panda data (testdata/franka/panda.json) is embedded at build time, so that the
# tools need no data file at run time. Re-configures when the JSON changes.
set(FG_PANDA_JSON ${PROJECT_SOURCE_DIR}/testdata/franka/panda.json)
file(READ ${FG_PANDA_JSON} FG_PANDA_JSON_TEXT)
configure_file(src/franka_panda_json.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/franka_panda_json.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FG_PANDA_JSON})
target_include_directories(fg_safety PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The full 300-scene whole-body property run (about 90 s): not in the default suite, which runs
# its first 100 (WholeBodyProperty.FrankaPlates100); run it with `ctest -L long`.
add_test(NAME WholeBodyProperty.FrankaPlates300
  COMMAND whole_body_property_test --gtest_also_run_disabled_tests --gtest_filter=WholeBodyProperty.DISABLED_FrankaPlates300)
# COST: ctest -j starts the longest tests first (a clean clone has no timing data of its own).
set_tests_properties(WholeBodyProperty.FrankaPlates300 PROPERTIES LABELS long COST 70
  ENVIRONMENT "FG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# The 300-scene guidance comparison (FG-HOCBF vs HOCBF; with FG_GUIDANCE_CSV also the
# paper's guidance and APF): ctest -L long.
add_test(NAME GuidanceComparison.Scenes300
  COMMAND whole_body_property_test --gtest_also_run_disabled_tests --gtest_filter=GuidanceComparison.DISABLED_Scenes300)
set_tests_properties(GuidanceComparison.Scenes300 PROPERTIES LABELS long COST 220)

# The Franka's link meshes (assimp, CGAL hull volume) for the capsule fitter and its certificate
# test; fg_safety itself does not read meshes. `fit_franka_links` (build/bin, not in `all`)
# prints the bodies table of src/franka_bodies.cpp.
add_library(fg_link_mesh STATIC linkmesh/link_mesh.cpp)
target_include_directories(fg_link_mesh PUBLIC linkmesh)
target_link_libraries(fg_link_mesh PUBLIC Eigen3::Eigen PRIVATE assimp::assimp CGAL::CGAL fg_warnings)
add_executable(fit_franka_links EXCLUDE_FROM_ALL linkmesh/fit_franka_links.cpp)
target_link_libraries(fit_franka_links PRIVATE fg_safety fg_link_mesh fg_warnings)
set_target_properties(fit_franka_links PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
fg_add_gtests(fg_safety tests/links fg_link_mesh)
