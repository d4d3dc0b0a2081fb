# Tests of the cogmap module (issue 19).
somkb_add_test(somkb_cogmap_test
  SRCS place_graph_test.cc
       concepts_test.cc
       laser_doors_test.cc
       carmen_log_test.cc
       mapper_test.cc
       office_sim_test.cc
  DEPS somkb::cogmap)
