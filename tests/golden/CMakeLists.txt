# Golden queries: queries/*.pl with their .expected answers on data/kitchen.ttl.
# They need the engine's solver (src/engine/machine.cc) and the demo kitchen.
get_target_property(_somkb_engine_srcs somkb_engine SOURCES)
list(FILTER _somkb_engine_srcs INCLUDE REGEX "machine\\.cc$")
file(GLOB _somkb_expected "${PROJECT_SOURCE_DIR}/queries/*.expected")
if(_somkb_engine_srcs AND _somkb_expected AND EXISTS "${PROJECT_SOURCE_DIR}/data/kitchen.ttl")
  somkb_add_test(somkb_golden_test
    SRCS golden_test.cc
    DEPS somkb::reason
    LABELS golden)
endif()
