# Tests of the somkb command line: each case runs the built `somkb` binary on
# a temporary directory and asserts on its stdout, stderr and exit code.
if(TARGET somkb AND TARGET somkb_reason AND TARGET somkb_store)
  set(_somkb_cli_test_srcs cli_test.cc limits_cli_test.cc)
  # serve --http's flags through the binary, with httplib as the client.
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  list(APPEND _somkb_cli_test_srcs http_cli_test.cc)
  if(TARGET somkb_cogmap)
    list(APPEND _somkb_cli_test_srcs cogmap_cli_test.cc)  # cogmap run --kb, its predicates
  endif()
  somkb_add_test(somkb_cli_test
    SRCS ${_somkb_cli_test_srcs}
    DEPS somkb::base somkb::store PkgConfig::HTTPLIB
    LABELS cli)
  target_compile_definitions(somkb_cli_test PRIVATE SOMKB_EXE="$<TARGET_FILE:somkb>")
  add_dependencies(somkb_cli_test somkb)
endif()

# KnowRob hydro's plunit suites on somkb (tools/knowrob-tests); skips when
# ../shared/knowrob-prolog is absent.
if(TARGET somkb)
  add_test(NAME somkb_knowrob_tests
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/knowrob_tests_test.sh $<TARGET_FILE:somkb>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(somkb_knowrob_tests PROPERTIES SKIP_RETURN_CODE 77 LABELS "cli;knowrob"
                       TIMEOUT 900)
endif()
