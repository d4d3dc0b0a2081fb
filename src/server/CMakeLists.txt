# Module server: the tell/ask socket service, its protocol codec and client.
# somkb_server_core needs only base (the tests' fake backends use it);
# somkb_server adds the backend over reason::KnowledgeBase, the REPL and the
# HTTP server with the map page (cpp-httplib; three.js from tools/web).
find_library(SOMKB_READLINE_LIBRARY readline REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
somkb_add_library(server_core
  SRCS protocol.cc server.cc client.cc
  DEPS somkb::base nlohmann_json::nlohmann_json Threads::Threads)

# The map page: tools/web/page and three.js (npm, tools/bootstrap installs it
# in tools/web/node_modules), embedded into the binary at build time.
option(SOMKB_WITH_WEB_PAGE "Embed the map page (needs tools/web/node_modules: run tools/bootstrap)" ON)
set(_web "${PROJECT_SOURCE_DIR}/tools/web")
set(_three "${_web}/node_modules/three")
set(_web_manifest "${CMAKE_CURRENT_BINARY_DIR}/web_assets.txt")
set(_web_files "")
if(SOMKB_WITH_WEB_PAGE)
  if(NOT EXISTS "${_three}/build/three.module.min.js")
    message(FATAL_ERROR "three.js is missing from ${_web}/node_modules: run tools/bootstrap "
      "(it runs npm ci in tools/web), or configure with -DSOMKB_WITH_WEB_PAGE=OFF to build "
      "somkb without its map page")
  endif()
  set(_web_assets
    "/|text/html|${_web}/page/index.html"
    "/assets/app.js|application/javascript|${_web}/page/app.js"
    "/assets/style.css|text/css|${_web}/page/style.css"
    "/assets/three.module.min.js|application/javascript|${_three}/build/three.module.min.js"
    "/assets/jsm/controls/OrbitControls.js|application/javascript|${_three}/examples/jsm/controls/OrbitControls.js"
    "/assets/jsm/loaders/GLTFLoader.js|application/javascript|${_three}/examples/jsm/loaders/GLTFLoader.js"
    "/assets/jsm/loaders/PLYLoader.js|application/javascript|${_three}/examples/jsm/loaders/PLYLoader.js"
    "/assets/jsm/renderers/CSS2DRenderer.js|application/javascript|${_three}/examples/jsm/renderers/CSS2DRenderer.js"
    "/assets/jsm/utils/BufferGeometryUtils.js|application/javascript|${_three}/examples/jsm/utils/BufferGeometryUtils.js")
  string(REPLACE ";" "\n" _lines "${_web_assets}")
  file(WRITE "${_web_manifest}.in" "${_lines}\n")
  foreach(a IN LISTS _web_assets)
    string(REPLACE "|" ";" _parts "${a}")
    list(GET _parts 2 _f)
    list(APPEND _web_files "${_f}")
  endforeach()
else()
  file(WRITE "${_web_manifest}.in" "")
endif()
configure_file("${_web_manifest}.in" "${_web_manifest}" COPYONLY)
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc"
  COMMAND ${CMAKE_COMMAND} -DMANIFEST=${_web_manifest} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          -P "${_web}/embed.cmake"
  DEPENDS "${_web}/embed.cmake" "${_web_manifest}" ${_web_files}
  COMMENT "Embedding the map page and three.js"
  VERBATIM)

somkb_add_library(server
  SRCS kb_backend.cc repl.cc map_view.cc http_server.cc "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc"
  DEPS somkb::server_core somkb::reason
  PRIVATE_DEPS ${SOMKB_READLINE_LIBRARY} PkgConfig::HTTPLIB)
