include(GNUInstallDirs)
file(GLOB FG_COMMON_SRC CONFIGURE_DEPENDS common/*.cpp)
add_library(fg_common STATIC ${FG_COMMON_SRC})
target_include_directories(fg_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(fg_common PUBLIC fg_formats CLI11::CLI11 PRIVATE fg_warnings)
target_compile_definitions(fg_common PRIVATE FG_VERSION="${FG_VERSION_STRING}")

# One executable per tools/<name>/main.cpp, each linking only the library part it calls (so
# that fg-filter carries no PCL, CGAL, Embree or OpenCV, and only fg-plot carries OpenCV).
set(FG_TOOL_LIBS_fg-sample fg_envelope_sample)
set(FG_TOOL_LIBS_fg-cluster fg_envelope_fit)
set(FG_TOOL_LIBS_fg-fit fg_envelope_fit)
set(FG_TOOL_LIBS_fg-verify fg_envelope_verify)
set(FG_TOOL_LIBS_fg-filter fg_safety)
set(FG_TOOL_LIBS_fg-plot fg_plot fg_envelope_core fg_safety)  # fg_safety: the Franka FK for the arm picture and the endoscope camera
set(FG_TOOL_LIBS_fg-scene fg_envelope_core)
file(GLOB FG_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fg-*)
foreach(_dir ${FG_TOOL_DIRS})
  if(EXISTS ${_dir}/main.cpp)
    get_filename_component(_tool ${_dir} NAME)
    file(GLOB _src CONFIGURE_DEPENDS ${_dir}/*.cpp)
    add_executable(${_tool} ${_src})
    if(NOT DEFINED FG_TOOL_LIBS_${_tool})
      message(FATAL_ERROR "tools/CMakeLists.txt: say which libraries ${_tool} links (FG_TOOL_LIBS_${_tool})")
    endif()
    target_link_libraries(${_tool} PRIVATE fg_common ${FG_TOOL_LIBS_${_tool}} fg_warnings)
    set_target_properties(${_tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
    list(APPEND FG_TOOLS ${_tool})
  endif()
endforeach()
# `cmake --install build --prefix P` puts the seven tools in P/bin; they read nothing from the
# source or build tree at run time (the Franka data is compiled into libsafety).
install(TARGETS ${FG_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
fg_add_gtests(fg_common common/tests)

# Tools are tested as binaries: tools/tests/<name>.sh, run with the bin folder and sources.
if(BUILD_TESTING)
  file(GLOB _tool_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.sh)
  foreach(_t ${_tool_tests})
    get_filename_component(_name ${_t} NAME_WE)
    add_test(NAME tool.${_name} COMMAND bash ${_t})
    set_tests_properties(tool.${_name} PROPERTIES ENVIRONMENT
      "FG_BIN=${PROJECT_BINARY_DIR}/bin;FG_SOURCE_DIR=${PROJECT_SOURCE_DIR};FG_TMP=${PROJECT_BINARY_DIR}/tooltests;FG_BUILD_DIR=${PROJECT_BINARY_DIR}" TIMEOUT 600)
  endforeach()
  # The regression gate compares time ratios: it runs alone, not beside another test (ctest -j).
  set_tests_properties(tool.regress PROPERTIES RUN_SERIAL TRUE)
endif()
