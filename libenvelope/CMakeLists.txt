# libenvelope is split by area so that a change in one area does not rebuild the others and
# the slow headers stay in their own corner: PCL only in sample/, CGAL mostly in fit/, Embree
# only in embree/ (the device and mesh upload) and verify/. Folder = target = test folder: include/envelope/fit/x.hpp is declared by
# fg_envelope_fit, built from src/fit/, tested in tests/fit/. fg_envelope links all of them.
function(fg_envelope_part name dir)
  file(GLOB _src CONFIGURE_DEPENDS src/${dir}/*.cpp)
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC include)
  target_link_libraries(${name} PUBLIC fg_geometry fg_formats Eigen3::Eigen TBB::tbb PRIVATE fg_warnings ${ARGN})
endfunction()

# The Embree set-up (envelope/embree/): geometry and Embree only, so that libplot's endoscope view
# shares it with verify without linking the rest of libenvelope.
file(GLOB _embree_src CONFIGURE_DEPENDS src/embree/*.cpp)
add_library(fg_envelope_embree STATIC ${_embree_src})
target_include_directories(fg_envelope_embree PUBLIC include)
target_link_libraries(fg_envelope_embree PUBLIC fg_geometry embree PRIVATE fg_warnings)

fg_envelope_part(fg_envelope_core core assimp::assimp)
fg_envelope_part(fg_envelope_sample sample fg::pcl CGAL::CGAL)
fg_envelope_part(fg_envelope_fit fit CGAL::CGAL ${FG_NLOPT})
fg_envelope_part(fg_envelope_verify verify embree)
target_link_libraries(fg_envelope_sample PUBLIC fg_envelope_core)
target_link_libraries(fg_envelope_fit PUBLIC fg_envelope_core)
target_link_libraries(fg_envelope_verify PUBLIC fg_envelope_core PRIVATE fg_envelope_embree)

add_library(fg_envelope INTERFACE)
target_link_libraries(fg_envelope INTERFACE fg_envelope_core fg_envelope_sample fg_envelope_fit fg_envelope_verify)

# Tests: tests/<part>/*_test.cpp link only their part.
fg_add_gtests(fg_envelope_core tests/core assimp::assimp)
fg_add_gtests(fg_envelope_sample tests/sample CGAL::CGAL)
fg_add_gtests(fg_envelope_fit tests/fit CGAL::CGAL ${FG_NLOPT})
fg_add_gtests(fg_envelope_verify tests/verify embree)
fg_add_gtests(fg_envelope_embree tests/embree)

# The dominance test (optimal never larger than a baseline) makes its clouds with the sample part (mesh_cloud); its 100-shell and
# 2 mm versions are disabled in the default suite and run with `ctest -L long`.
if(BUILD_TESTING)
  target_link_libraries(optimal_dominates_test PRIVATE fg_envelope_sample)
  foreach(_long RandomBladeShells100 BundledBladesSplitClouds)
    add_test(NAME OptimalDominates.${_long}
      COMMAND optimal_dominates_test --gtest_also_run_disabled_tests --gtest_filter=OptimalDominates.DISABLED_${_long})
    set_tests_properties(OptimalDominates.${_long} PROPERTIES LABELS long ENVIRONMENT "FG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
