# One folder per module; each builds its benchmark binaries and registers a
# short smoke run with ctest (label "bench") so that they never rot. Every
# folder with a CMakeLists.txt is built; the PCL/OpenCV modules' only with
# SOMKB_WITH_MAPPING.
set(_somkb_mapping_benches mapping sim)
file(GLOB _somkb_bench_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT _somkb_bench_dirs)
foreach(module ${_somkb_bench_dirs})
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    continue()
  endif()
  if(module IN_LIST _somkb_mapping_benches AND NOT SOMKB_WITH_MAPPING)
    continue()
  endif()
  add_subdirectory(${module})
endforeach()
