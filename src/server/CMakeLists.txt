# Module server: the tell/ask socket service, its protocol codec and client.
set(SOMKB_SERVER_SRCS protocol.cc server.cc client.cc)
somkb_add_library(server
  SRCS ${SOMKB_SERVER_SRCS}
  DEPS somkb::base nlohmann_json::nlohmann_json Threads::Threads)
