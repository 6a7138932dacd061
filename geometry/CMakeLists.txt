# The dependency-free geometry core: the super-ellipsoid (implicit function, derivatives, volume,
# support, rays, clearance, tessellation), the one triangle mesh type, reproducible random
# streams. Eigen only; libenvelope, libsafety, libplot and formats build on it.
file(GLOB FG_GEOMETRY_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(fg_geometry STATIC ${FG_GEOMETRY_SRC})
target_include_directories(fg_geometry PUBLIC include)
target_link_libraries(fg_geometry PUBLIC Eigen3::Eigen PRIVATE fg_warnings)
fg_add_gtests(fg_geometry tests)
