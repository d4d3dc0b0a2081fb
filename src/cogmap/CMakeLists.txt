# Module cogmap: the object-based cognitive map of places (issue 19): places
# joined by doors, probabilistic object graphs, place concepts, classification,
# recognition, map update, laser door detection, CARMEN logs, the office-floor
# simulator. Eigen only (zlib reads gzip logs and writes the PNG picture).
find_package(ZLIB REQUIRED)
somkb_add_library(cogmap
  SRCS place_graph.cc
       concepts.cc
       recognition.cc
       laser_doors.cc
       carmen_log.cc
       office_sim.cc
       mapper.cc
       map_image.cc
  DEPS somkb::base Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB)
