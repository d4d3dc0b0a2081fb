# Tests of the somkb command line: each case runs the built `somkb` binary on
# a temporary directory and asserts on its stdout, stderr and exit code.
if(TARGET somkb AND TARGET somkb_reason AND TARGET somkb_store)
  set(_somkb_cli_test_srcs cli_test.cc)
  if(TARGET somkb_cogmap)
    list(APPEND _somkb_cli_test_srcs cogmap_cli_test.cc)  # cogmap run --kb, its predicates
  endif()
  somkb_add_test(somkb_cli_test
    SRCS ${_somkb_cli_test_srcs}
    DEPS somkb::base somkb::store
    LABELS cli)
  target_compile_definitions(somkb_cli_test PRIVATE SOMKB_EXE="$<TARGET_FILE:somkb>")
  add_dependencies(somkb_cli_test somkb)
endif()
