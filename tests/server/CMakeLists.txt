somkb_add_test(somkb_server_test
  SRCS protocol_test.cc server_test.cc kb_server_test.cc
  DEPS somkb::server)
