# Figures of issue 4 (reason): paper query latency, all-pairs containment,
# swipl peer. Needs the engine's solver and the kitchen generator library.
get_target_property(_somkb_engine_srcs somkb_engine SOURCES)
list(FILTER _somkb_engine_srcs INCLUDE REGEX "machine\\.cc$")
if(_somkb_engine_srcs AND TARGET somkb_kitchen_gen)
  somkb_add_tool(somkb_reason_bench SRCS reason_bench.cc DEPS somkb::reason somkb::kitchen_gen)
  add_test(NAME reason_bench_smoke COMMAND somkb_reason_bench --smoke)
  set_tests_properties(reason_bench_smoke PROPERTIES LABELS bench TIMEOUT 60)
  # Issue 12: asks right after tells on a durable KB, against the rebuild peer.
  somkb_add_tool(somkb_live_bench SRCS live_bench.cc DEPS somkb::reason somkb::kitchen_gen)
  add_test(NAME live_bench_smoke COMMAND somkb_live_bench --smoke)
  set_tests_properties(live_bench_smoke PROPERTIES LABELS bench TIMEOUT 60)
  if(TARGET somkb_server)
    # The same over the socket: robots telling at 10 Hz while clients ask.
    somkb_add_tool(somkb_live_socket SRCS live_socket_driver.cc
                   DEPS somkb::reason somkb::kitchen_gen somkb::server CLI11::CLI11)
    add_test(NAME live_socket_smoke
             COMMAND somkb_live_socket --objects 100 --robots 2 --clients 2 --seconds 1)
    set_tests_properties(live_socket_smoke PROPERTIES LABELS bench TIMEOUT 60)
  endif()
endif()
