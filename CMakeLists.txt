# somkb: a knowledge base with an embedded Prolog-style reasoner for
# Semantic Object Maps (SOM+) of kitchens.
cmake_minimum_required(VERSION 3.22)
# C as well as CXX: Debian's PCL config pulls in VTK, whose MPI target needs C.
project(somkb VERSION 0.1.0 LANGUAGES C CXX)

option(SOMKB_BUILD_TESTS "Unit, golden and conformance tests" ON)
option(SOMKB_BUILD_BENCHMARKS "Google Benchmark suite and figure drivers" ON)
option(SOMKB_WITH_MAPPING "PCL/OpenCV/CGAL capture pipeline and simulator" ON)
option(SOMKB_WERROR "Treat warnings as errors" OFF)
set(SOMKB_SANITIZERS "" CACHE STRING "Sanitizers to build with, e.g. address;undefined")
# libFuzzer harnesses (tests/fuzz) with clang; use its own build folder (tools/fuzz).
option(SOMKB_FUZZ "Build the fuzz harnesses with -fsanitize=fuzzer,address,undefined (clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo keeps line tables and function names only (-g1, after
# CMake's -g): enough for backtraces and sanitizer reports, and it compiles
# the PCL/CGAL units 25-30% faster (icp.cc 17.9 -> 12.3 s CPU). Configure
# with -DCMAKE_BUILD_TYPE=Debug for variables in a debugger.
add_compile_options("$<$<AND:$<CONFIG:RelWithDebInfo>,$<COMPILE_LANGUAGE:CXX>>:-g1>")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Debian's PCL and VTK configs name some 200 shared libraries; link only the
# ones a binary really uses so that starting `somkb` does not map them all.
add_link_options(LINKER:--as-needed)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/tools/cmake")
include(SomkbHelpers)

find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(RAPTOR2 REQUIRED IMPORTED_TARGET raptor2)
# libccd: GJK/MPR convex-convex tests of point sets in src/geometry (convex.cc).
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
if(SOMKB_WITH_MAPPING)
  # Heavy stacks are used only inside src/mapping/.
  find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features filters registration surface segmentation sample_consensus)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
  find_package(CGAL REQUIRED)
  # Mesh export (glb, OBJ, PLY) of the mesh stage, inside src/mapping only.
  find_package(assimp REQUIRED)
  # Quadric edge collapse of the mesh stage (MIT), inside src/mapping only.
  find_package(meshoptimizer REQUIRED)
endif()

configure_file(include/somkb/config.h.in "${PROJECT_BINARY_DIR}/include/somkb/config.h")

add_subdirectory(src)
add_subdirectory(tools)

if(SOMKB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
