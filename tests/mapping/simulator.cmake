# Simulator tests: list(APPEND SOMKB_MAPPING_TEST_SRCS sim_..._test.cc)
