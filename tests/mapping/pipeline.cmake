# Pipeline tests: capture readers, preprocessing, registration, import.
list(APPEND SOMKB_MAPPING_TEST_SRCS
  ${CMAKE_CURRENT_LIST_DIR}/capture_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/registration_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/import_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/interpret_test.cc)
# The CLI tests run the real somkb executable (simulate, import) on temp folders.
if(TARGET somkb)
  list(APPEND SOMKB_MAPPING_TEST_SRCS ${CMAKE_CURRENT_LIST_DIR}/cli_test.cc)
  function(_somkb_cli_test_deps)
    if(TARGET somkb_mapping_test)
      add_dependencies(somkb_mapping_test somkb)
      target_compile_definitions(somkb_mapping_test PRIVATE SOMKB_CLI_BINARY="$<TARGET_FILE:somkb>")
    endif()
  endfunction()
  cmake_language(DEFER CALL _somkb_cli_test_deps)
endif()
