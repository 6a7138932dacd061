file(GLOB FG_ENVELOPE_SRC CONFIGURE_DEPENDS src/*.cpp src/embree/*.cpp)
add_library(fg_envelope STATIC ${FG_ENVELOPE_SRC})
target_include_directories(fg_envelope PUBLIC include)
# PCL headers are slow: only src/estimate_normals.cpp includes them.
target_link_libraries(fg_envelope
  PUBLIC fg_formats Eigen3::Eigen TBB::tbb
  PRIVATE fg::pcl CGAL::CGAL assimp::assimp ${FG_NLOPT} embree fg_warnings)
fg_add_gtests(fg_envelope tests CGAL::CGAL ${FG_NLOPT} embree assimp::assimp)
