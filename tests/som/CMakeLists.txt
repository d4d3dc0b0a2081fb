# Tests of the som module: the writer alone, and its statements read back
# through a KnowledgeBase's rule engine (som's reader is what reason uses).
set(SOMKB_SOM_TEST_SRCS writer_test.cc)
set(SOMKB_SOM_TEST_DEPS somkb::som)
if(TARGET somkb_reason AND TARGET somkb_engine)
  list(APPEND SOMKB_SOM_TEST_SRCS round_trip_test.cc)
  list(APPEND SOMKB_SOM_TEST_DEPS somkb::reason)
endif()
somkb_add_test(somkb_som_test
  SRCS ${SOMKB_SOM_TEST_SRCS}
  DEPS ${SOMKB_SOM_TEST_DEPS})
