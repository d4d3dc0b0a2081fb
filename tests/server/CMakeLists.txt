somkb_add_test(somkb_server_test
  SRCS protocol_test.cc server_test.cc kb_server_test.cc isolation_test.cc faults_test.cc
  DEPS somkb::server)

# somkb serve/ask/tell through the real binary (output as `somkb query`).
if(TARGET somkb)
  somkb_add_test(somkb_server_cli_test
    SRCS cli_server_test.cc
    DEPS somkb::server)
  target_compile_definitions(somkb_server_cli_test PRIVATE SOMKB_EXE="$<TARGET_FILE:somkb>")
  add_dependencies(somkb_server_cli_test somkb)
endif()
