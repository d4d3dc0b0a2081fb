# One folder per module; each builds its benchmark binaries and registers a
# short smoke run with ctest (label "bench") so that they never rot.
foreach(module store engine reason mapping server)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    if(module STREQUAL "mapping" AND NOT SOMKB_WITH_MAPPING)
      continue()
    endif()
    add_subdirectory(${module})
  endif()
endforeach()
