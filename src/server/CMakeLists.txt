# Module server: the tell/ask socket service, its protocol codec and client.
# somkb_server_core needs only base (the tests' fake backends use it);
# somkb_server adds the backend over reason::KnowledgeBase and the REPL.
find_library(SOMKB_READLINE_LIBRARY readline REQUIRED)
somkb_add_library(server_core
  SRCS protocol.cc server.cc client.cc
  DEPS somkb::base nlohmann_json::nlohmann_json Threads::Threads)
somkb_add_library(server
  SRCS kb_backend.cc repl.cc
  DEPS somkb::server_core somkb::reason
  PRIVATE_DEPS ${SOMKB_READLINE_LIBRARY})
