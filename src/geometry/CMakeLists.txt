# Module geometry: poses, oriented boxes, the qualitative spatial relations,
# the box index and world states; Eigen only, plus libccd (C, no further deps)
# for convex-convex tests of point sets. Used by reason, mapping and sim.
somkb_add_library(geometry
  SRCS pose.cc oriented_box.cc relations.cc spatial_index.cc world_state.cc convex.cc
  DEPS somkb::base Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::CCD)
