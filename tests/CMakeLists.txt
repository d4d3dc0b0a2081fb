# Test tree mirrors src/. Each module's folder is owned by that module and
# builds one gtest executable; bench/ holds Google Benchmark suites and the
# figure drivers (built with SOMKB_BUILD_BENCHMARKS, smoke-run by ctest).
# Every folder with a CMakeLists.txt is a test module; those of the PCL/OpenCV
# modules are left out with -DSOMKB_WITH_MAPPING=OFF.
set(_somkb_mapping_tests mapping sim)
file(GLOB _somkb_test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT _somkb_test_dirs)
foreach(module ${_somkb_test_dirs})
  if(module STREQUAL "bench" OR NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    continue()
  endif()
  if(module IN_LIST _somkb_mapping_tests AND NOT SOMKB_WITH_MAPPING)
    continue()
  endif()
  add_subdirectory(${module})
endforeach()
if(SOMKB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
