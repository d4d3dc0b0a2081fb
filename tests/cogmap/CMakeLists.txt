# Tests of the cogmap module (issue 19).
set(_somkb_cogmap_test_srcs
  place_graph_test.cc concepts_test.cc laser_doors_test.cc carmen_log_test.cc mapper_test.cc
  office_sim_test.cc place_structure_test.cc)
set(_somkb_cogmap_test_deps somkb::cogmap)
if(TARGET somkb_reason)
  # The map in the KB and its predicates through the query path.
  list(APPEND _somkb_cogmap_test_srcs cogmap_kb_test.cc)
  list(APPEND _somkb_cogmap_test_deps somkb::reason)
endif()
somkb_add_test(somkb_cogmap_test SRCS ${_somkb_cogmap_test_srcs} DEPS ${_somkb_cogmap_test_deps})
