# Module cogmap: the object-based cognitive map of places (issue 19): places
# joined by doors, probabilistic object graphs, place concepts, classification,
# recognition, map update, laser door detection, CARMEN logs, the office-floor
# simulator. Eigen only (zlib reads gzip logs and writes the PNG picture); the
# KB part (cogmap_kb.cc: the map asserted, its predicates) writes and asks
# through reason's API, never mapping's.
find_package(ZLIB REQUIRED)
set(_somkb_cogmap_srcs
  place_graph.cc concepts.cc recognition.cc laser_doors.cc carmen_log.cc office_sim.cc mapper.cc
  map_image.cc place_structure.cc concept_learning.cc)
set(_somkb_cogmap_deps somkb::base Eigen3::Eigen)
if(TARGET somkb_reason)
  list(APPEND _somkb_cogmap_srcs cogmap_kb.cc)
  list(APPEND _somkb_cogmap_deps somkb::reason somkb::som)
endif()
somkb_add_library(cogmap
  SRCS ${_somkb_cogmap_srcs}
  DEPS ${_somkb_cogmap_deps}
  PRIVATE_DEPS ZLIB::ZLIB)
