# Tests of the reason module: geometry, timeline, units, and (with the store
# and engine) the RDF predicates, perceptions and the KnowRob fixtures.
set(SOMKB_REASON_TEST_SRCS
  spatial_test.cc
  units_test.cc
)
somkb_add_test(somkb_reason_test
  SRCS ${SOMKB_REASON_TEST_SRCS}
  DEPS somkb::reason)
