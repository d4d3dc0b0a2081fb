# Tests of the reason module: timeline, units, and (with the store
# and engine) the RDF predicates, perceptions and the KnowRob fixtures.
set(SOMKB_REASON_TEST_SRCS
  persistent_map_test.cc
  timeline_test.cc
  units_test.cc
)
# The KnowledgeBase tests need the engine's solver; they join the suite as soon
# as the engine target carries it (src/engine/machine.cc).
get_target_property(_somkb_engine_srcs somkb_engine SOURCES)
list(FILTER _somkb_engine_srcs INCLUDE REGEX "machine\\.cc$")
if(_somkb_engine_srcs)
  list(APPEND SOMKB_REASON_TEST_SRCS extension_test.cc knowledge_base_test.cc live_derived_test.cc
       live_kb_test.cc semweb_test.cc)
endif()
somkb_add_test(somkb_reason_test
  SRCS ${SOMKB_REASON_TEST_SRCS}
  DEPS somkb::reason)
