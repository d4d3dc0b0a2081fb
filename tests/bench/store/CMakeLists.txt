# Store figures: bulk load vs rapper, point lookups, scans, reopen, memory.
somkb_add_tool(somkb_store_bench SRCS store_bench.cc DEPS somkb::store)
add_test(NAME store_bench_smoke COMMAND somkb_store_bench --triples 20000 --runs 1)
set_tests_properties(store_bench_smoke PROPERTIES LABELS bench TIMEOUT 60)
