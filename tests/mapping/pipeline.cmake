# Pipeline tests: list(APPEND SOMKB_MAPPING_TEST_SRCS ..._test.cc)
