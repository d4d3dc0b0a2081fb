# Helper programs under tools/ (generators, drivers). Each folder that has a
# CMakeLists.txt is built.
file(GLOB _somkb_tool_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${_somkb_tool_dirs})
  if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${dir}" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt" AND NOT dir STREQUAL "cmake")
    add_subdirectory(${dir})
  endif()
endforeach()
