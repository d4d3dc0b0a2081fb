# Figures of issue 4 (reason): paper query latency, all-pairs containment,
# swipl peer. Needs the engine's solver and the kitchen generator library.
get_target_property(_somkb_engine_srcs somkb_engine SOURCES)
list(FILTER _somkb_engine_srcs INCLUDE REGEX "machine\\.cc$")
if(_somkb_engine_srcs AND TARGET somkb_kitchen_gen)
  somkb_add_tool(somkb_reason_bench SRCS reason_bench.cc DEPS somkb::reason somkb::kitchen_gen)
  add_test(NAME reason_bench_smoke COMMAND somkb_reason_bench --smoke)
  set_tests_properties(reason_bench_smoke PROPERTIES LABELS bench TIMEOUT 60)
endif()
