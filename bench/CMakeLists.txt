# Benchmarks: built on demand (target `benchmarks`), never run as tests.
add_custom_target(benchmarks)
file(GLOB _benches CONFIGURE_DEPENDS *_bench.cpp)
foreach(_b ${_benches})
  get_filename_component(_name ${_b} NAME_WE)
  add_executable(${_name} EXCLUDE_FROM_ALL ${_b})
  target_link_libraries(${_name} PRIVATE fg_envelope fg_safety fg_plot fg_formats benchmark::benchmark
    CGAL::CGAL fg::kdl ${FG_NLOPT} embree assimp::assimp fg_warnings)
  target_compile_definitions(${_name} PRIVATE FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(benchmarks ${_name})
endforeach()
