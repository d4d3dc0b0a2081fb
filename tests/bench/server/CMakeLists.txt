# server_load: the issue-5 figures (ask throughput/latency, durable tell rate).
somkb_add_tool(server_load SRCS load_driver.cc DEPS somkb::server CLI11::CLI11)
add_test(NAME bench_server_load_smoke
         COMMAND server_load --clients 2 --asks 20 --tell-batches 2 --batch 100 --max-seconds 10)
set_tests_properties(bench_server_load_smoke PROPERTIES LABELS bench TIMEOUT 60)

# server_faults: the issue-13 load and fault figures (64 clients mixing asks
# and tells, kill -9 amid 8 tell streams, a full disk, damaged .db files).
somkb_add_tool(server_faults SRCS fault_driver.cc DEPS somkb::server CLI11::CLI11)
add_test(NAME bench_server_faults_smoke
         COMMAND server_faults --clients 4 --seconds 2 --rounds 2)
set_tests_properties(bench_server_faults_smoke PROPERTIES LABELS bench TIMEOUT 240)
