# libenvelope is split by area so that a change in one area does not rebuild the others and
# the slow headers stay in their own corner: PCL only in sample/, CGAL mostly in fit/, Embree
# only in verify/. Headers are flat in include/envelope/. fg_envelope links all of them.
function(fg_envelope_part name dir)
  file(GLOB _src CONFIGURE_DEPENDS src/${dir}/*.cpp)
  if(NOT _src)
    set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src/empty.cpp)
  endif()
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC include)
  target_link_libraries(${name} PUBLIC fg_formats Eigen3::Eigen TBB::tbb PRIVATE fg_warnings ${ARGN})
endfunction()

fg_envelope_part(fg_envelope_core core assimp::assimp)
fg_envelope_part(fg_envelope_sample sample fg::pcl CGAL::CGAL)
fg_envelope_part(fg_envelope_fit fit CGAL::CGAL ${FG_NLOPT})
fg_envelope_part(fg_envelope_verify verify embree)
fg_envelope_part(fg_envelope_plot plot fg::opencv)
target_link_libraries(fg_envelope_sample PUBLIC fg_envelope_core)
target_link_libraries(fg_envelope_fit PUBLIC fg_envelope_core)
target_link_libraries(fg_envelope_verify PUBLIC fg_envelope_core)
target_link_libraries(fg_envelope_plot PUBLIC fg_envelope_core)

add_library(fg_envelope INTERFACE)
target_link_libraries(fg_envelope INTERFACE fg_envelope_core fg_envelope_sample fg_envelope_fit fg_envelope_verify fg_envelope_plot)

# Tests: tests/<part>/*_test.cpp link only their part.
fg_add_gtests(fg_envelope_core tests/core assimp::assimp)
fg_add_gtests(fg_envelope_sample tests/sample CGAL::CGAL)
fg_add_gtests(fg_envelope_fit tests/fit CGAL::CGAL ${FG_NLOPT})
fg_add_gtests(fg_envelope_verify tests/verify embree)
fg_add_gtests(fg_envelope_plot tests/plot fg::opencv)
