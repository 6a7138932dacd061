cmake_minimum_required(VERSION 3.20)
# C is enabled because PCL's config pulls in VTK, which probes MPI::MPI_C.
project(fghocbf VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Tests need GoogleTest, benchmarks Google Benchmark; a plain build of the tools needs neither:
#   cmake -S . -B build -DBUILD_TESTING=OFF   (CTest's standard option, default ON)
# Defined before any find_package: CGAL's config would define it OFF.
option(BUILD_TESTING "Build the unit and tool tests (needs GoogleTest)" ON)
option(FG_LONG_TESTS "Also register the long versions of the property tests (ctest -L long)" OFF)

# Robustness builds (docs/robustness.md); each in its own build folder.
#   FG_SANITIZE: ASan + UBSan on the whole project (scripts/sanitize.sh, build-asan/).
#   FG_FUZZ: libFuzzer targets for every reader, clang only (scripts/fuzz.sh, build-fuzz/).
# Both define EIGEN_MALLOC_ALREADY_ALIGNED=1: under ASan, Eigen would stop trusting malloc's
# alignment and use its own aligned allocator, while the packaged KDL (built without ASan) frees
# Eigen memory with plain free - a false bad-free in every KDL::ChainIkSolverPos_LMA destructor.
option(FG_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FG_FUZZ "Build the libFuzzer targets (clang; implies ASan + UBSan)" OFF)
# FG_SANITIZE_FAST: the whole-suite sanitizer build (scripts/sanitize.sh without --ci/--formats,
# build-asan-fast/). It leaves out four per-pointer checks that stop GCC from optimising Eigen's
# fixed-size expressions - ASan's use-after-scope (13x on the fit code) and UBSan's null,
# alignment and pointer-overflow (6x each; null dereferences still end in ASan's SEGV report).
# Both builds add float-cast-overflow (an out-of-range float-to-integer cast; not in -fsanitize=undefined).
# Measured: FitSuperellipsoid's EveryPoint.../3 takes 24.3 s in the full build, 1.21 s in this
# one, 0.83 s in Release (scripts/sanitizer_flags_bench.sh, docs/robustness.md). The full set
# stays in FG_SANITIZE alone (CI).
option(FG_SANITIZE_FAST "FG_SANITIZE without the four checks that cost 6-13x in Eigen code" OFF)
if(FG_SANITIZE OR FG_FUZZ)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # Debug information for file:line in the reports: the build type's own -g level where it has
  # one (scripts/sanitize.sh --ci: -g1, line tables only, a third less compile time than -g),
  # else -g.
  set(FG_SANITIZE_G -g)
  if(CMAKE_BUILD_TYPE MATCHES "^(RelWithDebInfo|Debug)$")
    set(FG_SANITIZE_G "")
  endif()
  if(FG_SANITIZE_FAST)
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                        -fno-sanitize=null,alignment,pointer-overflow
                        -fno-sanitize-address-use-after-scope -fno-omit-frame-pointer
                        -fno-sanitize-recover=all ${FG_SANITIZE_G})
    add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  else()
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                        -fno-sanitize-recover=all ${FG_SANITIZE_G})
    add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  endif()
endif()
if(FG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FG_FUZZ needs clang (CC=clang CXX=clang++ cmake -DFG_FUZZ=ON ...)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# fg_add_fuzzers(<lib> <dir>): one libFuzzer executable per <dir>/*_fuzz.cpp, into build/fuzz/.
function(fg_add_fuzzers lib dir)
  file(GLOB _fuzzers CONFIGURE_DEPENDS ${dir}/*_fuzz.cpp)
  foreach(_f ${_fuzzers})
    get_filename_component(_name ${_f} NAME_WE)
    add_executable(${_name} ${_f})
    target_link_libraries(${_name} PRIVATE ${lib})
    target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
    set_property(GLOBAL APPEND PROPERTY FG_FUZZERS ${_name})
  endforeach()
endfunction()

# Every dependency is found here, with an imported target, even before its first use.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)                       # Eigen3::Eigen
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search features)  # pcl_* targets
find_package(CGAL REQUIRED)                                        # CGAL::CGAL
find_package(assimp REQUIRED)                                      # assimp::assimp
# Debian ships two NLopt configs; the C++ API (nlopt.hpp) needs the nlopt_cxx one.
if(EXISTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx/NLoptConfig.cmake AND NOT NLopt_DIR)
  set(NLopt_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx CACHE PATH "NLopt C++ config")
endif()
find_package(NLopt REQUIRED)                                       # NLopt::nlopt_cxx
find_package(embree 3 REQUIRED)                                    # embree
find_package(CLI11 REQUIRED)                                       # CLI11::CLI11
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)  # opencv_*
find_package(TBB REQUIRED)                                         # TBB::tbb
find_package(orocos_kdl REQUIRED)                                  # no target: made below
find_package(nlohmann_json 3 REQUIRED)                             # nlohmann_json::nlohmann_json
if(BUILD_TESTING)
  find_package(GTest REQUIRED)                                     # GTest::gtest_main
endif()
find_package(benchmark QUIET)                                      # benchmark::benchmark
if(BUILD_TESTING OR benchmark_FOUND)
  set(_fg_bench_default ON)
else()
  set(_fg_bench_default OFF)
endif()
option(FG_BUILD_BENCHMARKS "Define the benchmark programs (target benchmarks; needs Google Benchmark)" ${_fg_bench_default})
if(FG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
find_package(Threads REQUIRED)

if(NOT TARGET fg::kdl)
  find_library(FG_KDL_LIBRARY NAMES orocos-kdl REQUIRED)
  add_library(fg::kdl INTERFACE IMPORTED)
  target_link_libraries(fg::kdl INTERFACE ${FG_KDL_LIBRARY} Eigen3::Eigen)
endif()
if(NOT TARGET fg::pcl)
  add_library(fg::pcl INTERFACE IMPORTED)
  target_link_libraries(fg::pcl INTERFACE ${PCL_LIBRARIES})
  target_include_directories(fg::pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(fg::pcl INTERFACE ${PCL_DEFINITIONS})
endif()
if(NOT TARGET fg::opencv)
  add_library(fg::opencv INTERFACE IMPORTED)
  target_link_libraries(fg::opencv INTERFACE ${OpenCV_LIBS})
  target_include_directories(fg::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
endif()
if(TARGET NLopt::nlopt_cxx)
  set(FG_NLOPT NLopt::nlopt_cxx)
else()
  set(FG_NLOPT NLopt::nlopt)
endif()

# Warnings as errors on our own code only (set per target, not globally).
add_library(fg_warnings INTERFACE)
# -Wrestrict: GCC 12 false positives in std::string operator+ (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(fg_warnings INTERFACE -Wall -Wextra -Werror -Wno-restrict)
else()  # clang (the fuzz build): its warnings differ from GCC's; reported, not fatal
  target_compile_options(fg_warnings INTERFACE -Wall -Wextra)
endif()
if(FG_SANITIZE)  # GCC's -fsanitize changes what its flow warnings see: reported, not fatal
  target_compile_options(fg_warnings INTERFACE -Wno-error)
endif()

if(BUILD_TESTING)
  enable_testing()
  include(GoogleTest)
endif()

# fg_add_gtests(<lib> <dir>): one test executable per tests/*_test.cpp file (none without
# BUILD_TESTING).
# The test executables share one precompiled header (gtest, Eigen, the standard library): it is
# parsed once instead of once per test file. Tests are compiled at -O1 in Release: the code they
# exercise is in the libraries (built -O3), and their own run time does not change.
if(BUILD_TESTING)
  # (an executable, so that it is compiled with the tests' flags, -fPIE included)
  file(WRITE ${PROJECT_BINARY_DIR}/fg_test_pch.cpp "int main() { return 0; }\n")
  add_executable(fg_test_pch ${PROJECT_BINARY_DIR}/fg_test_pch.cpp)
  target_link_libraries(fg_test_pch PRIVATE GTest::gtest Eigen3::Eigen fg_warnings)
  target_compile_options(fg_test_pch PRIVATE $<$<CONFIG:Release>:-O1>)
  target_compile_definitions(fg_test_pch PRIVATE
    FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FG_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_precompile_headers(fg_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense> <algorithm> <cmath>
                            <filesystem> <fstream> <random> <sstream> <string> <vector>)
endif()
function(fg_add_gtests lib dir)
  if(NOT BUILD_TESTING)
    return()
  endif()
  file(GLOB _tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    add_executable(${_name} ${_t})
    target_link_libraries(${_name} PRIVATE ${lib} GTest::gtest_main fg_warnings ${ARGN})
    target_compile_options(${_name} PRIVATE $<$<CONFIG:Release>:-O1>)
    target_precompile_headers(${_name} REUSE_FROM fg_test_pch)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")  # through a precompiled header, GCC 12 reports its
      # std::string false positives (GCC bug 105329) as if they were in our code
      target_compile_options(${_name} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
    endif()
    target_compile_definitions(${_name} PRIVATE
      FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FG_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 120
      PROPERTIES ENVIRONMENT "FG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()

set(FG_VERSION_STRING ${PROJECT_VERSION})

add_subdirectory(geometry)
add_subdirectory(formats)
add_subdirectory(libenvelope)
add_subdirectory(libsafety)
add_subdirectory(libplot)
add_subdirectory(tools)
if(FG_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FG_FUZZ)
  add_subdirectory(formats/fuzz)
  add_subdirectory(libenvelope/fuzz)
  add_subdirectory(libplot/fuzz)
  get_property(_fuzzers GLOBAL PROPERTY FG_FUZZERS)
  add_custom_target(fuzzers DEPENDS ${_fuzzers})
endif()
