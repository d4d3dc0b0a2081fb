# The T-box, the unit table and the kitchen generator (tools/kitchen_gen).
somkb_add_test(somkb_ontology_test
  SRCS tbox_test.cc units_test.cc kitchen_gen_test.cc
  DEPS somkb::store somkb::kitchen_gen)
