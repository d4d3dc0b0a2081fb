# Test tree mirrors src/. Each module's folder is owned by that module and
# builds one gtest executable; bench/ holds Google Benchmark suites and the
# figure drivers (built with SOMKB_BUILD_BENCHMARKS, smoke-run by ctest).
foreach(module base store engine reason mapping server cli ontology golden conformance)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    if(module STREQUAL "mapping" AND NOT SOMKB_WITH_MAPPING)
      continue()
    endif()
    add_subdirectory(${module})
  endif()
endforeach()
if(SOMKB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
