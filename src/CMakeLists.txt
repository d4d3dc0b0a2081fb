# Module order follows the dependency graph:
#   base <- geometry, som <- store, engine <- reason <- mapping, sim, cogmap <- server <- cli
# store and engine know nothing of each other; geometry and som are small
# shared modules (Eigen only); mapping and sim need PCL/OpenCV/CGAL and are
# left out with -DSOMKB_WITH_MAPPING=OFF. A module folder without a
# CMakeLists.txt is skipped, so a module can be added by adding its folder.
set(_somkb_modules base geometry som store engine reason mapping sim cogmap server cli)
set(_somkb_mapping_modules mapping sim)
foreach(module ${_somkb_modules})
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    continue()
  endif()
  if(module IN_LIST _somkb_mapping_modules AND NOT SOMKB_WITH_MAPPING)
    continue()
  endif()
  add_subdirectory(${module})
endforeach()
