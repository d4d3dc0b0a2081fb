# Tests of the geometry module: poses, boxes, relations, the box index, world
# states, and the libccd convex tests against the exact separating-axis test.
somkb_add_test(somkb_geometry_test
  SRCS pose_test.cc oriented_box_test.cc relations_test.cc convex_test.cc
  DEPS somkb::geometry)
