# The T-box, the unit table and the kitchen generator (tools/kitchen_gen).
somkb_add_test(somkb_ontology_test
  SRCS tbox_test.cc units_test.cc kitchen_gen_test.cc
  DEPS somkb::store somkb::kitchen_gen)

# The generator's command line: a bad knob is a clear error, the demo reports its counts.
add_test(NAME somkb_gen_kitchen.rejects_bad_knobs COMMAND somkb_gen_kitchen --objects 0)
set_tests_properties(somkb_gen_kitchen.rejects_bad_knobs PROPERTIES
  PASS_REGULAR_EXPRESSION "num_objects is 0: ask for at least 1 object" LABELS unit)
add_test(NAME somkb_gen_kitchen.demo COMMAND somkb_gen_kitchen --demo -o "${CMAKE_CURRENT_BINARY_DIR}/demo_kitchen.ttl")
set_tests_properties(somkb_gen_kitchen.demo PROPERTIES
  PASS_REGULAR_EXPRESSION "55 objects, 62 perceptions, 9 joints, 8 trajectories" LABELS unit)
