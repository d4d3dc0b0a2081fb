# Mapping tests: the simulator's (simulator.cmake) and the pipeline's
# (pipeline.cmake) sources go into one executable, somkb_mapping_test.
set(SOMKB_MAPPING_TEST_SRCS "")
include(${CMAKE_CURRENT_SOURCE_DIR}/simulator.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline.cmake)
if(SOMKB_MAPPING_TEST_SRCS AND TARGET somkb_mapping)
  somkb_add_test(somkb_mapping_test SRCS ${SOMKB_MAPPING_TEST_SRCS} DEPS somkb::mapping)
endif()
