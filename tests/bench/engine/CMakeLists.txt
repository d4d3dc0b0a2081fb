# Engine figures (issue 3): somkb_bench_engine runs programs/*.pl in the
# somkb engine and in swipl in the same run and prints medians and ratios.
# The ctest is a smoke run with tiny sizes (label bench).
somkb_add_tool(somkb_bench_engine
  SRCS engine_vs_swipl.cc
  DEPS somkb::engine)
add_test(NAME somkb_bench_engine_smoke COMMAND somkb_bench_engine --smoke)
set_tests_properties(somkb_bench_engine_smoke PROPERTIES LABELS bench TIMEOUT 60)
