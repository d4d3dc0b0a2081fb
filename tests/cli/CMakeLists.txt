# Tests of the somkb command line: each case runs the built `somkb` binary on
# a temporary directory and asserts on its stdout, stderr and exit code.
if(TARGET somkb AND TARGET somkb_reason AND TARGET somkb_store)
  somkb_add_test(somkb_cli_test
    SRCS cli_test.cc limits_cli_test.cc
    DEPS somkb::base somkb::store
    LABELS cli)
  target_compile_definitions(somkb_cli_test PRIVATE SOMKB_EXE="$<TARGET_FILE:somkb>")
  add_dependencies(somkb_cli_test somkb)
endif()
