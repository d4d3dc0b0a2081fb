# Pipeline tests: capture readers, preprocessing, registration, import.
list(APPEND SOMKB_MAPPING_TEST_SRCS
  ${CMAKE_CURRENT_LIST_DIR}/capture_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/registration_test.cc)
