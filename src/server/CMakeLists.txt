# Module server: the tell/ask socket service, its protocol codec and client.
# somkb_server_core needs only base (the tests' fake backends use it);
# somkb_server adds the backend over reason::KnowledgeBase, the REPL and the
# HTTP server with the map page (cpp-httplib; three.js from tools/web).
find_library(SOMKB_READLINE_LIBRARY readline REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The page's lighter .glb (page_glb.cc): its PNG atlas read by libpng and
# written again by libjpeg(-turbo).
pkg_check_modules(SOMKB_PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(SOMKB_JPEG REQUIRED IMPORTED_TARGET libjpeg)
somkb_add_library(server_core
  SRCS protocol.cc server.cc client.cc
  DEPS somkb::base nlohmann_json::nlohmann_json Threads::Threads)

# The map page: tools/web/page and three.js (npm, tools/bootstrap installs it
# in tools/web/node_modules), bundled into one minified script by esbuild
# (npm, tools/web's devDependency) with only the parts of three.js the page
# imports, and embedded into the binary at build time.
option(SOMKB_WITH_WEB_PAGE "Embed the map page (needs tools/web/node_modules: run tools/bootstrap)" ON)
set(_web "${PROJECT_SOURCE_DIR}/tools/web")
set(_three "${_web}/node_modules/three")
set(_esbuild "${_web}/node_modules/.bin/esbuild")
set(_web_manifest "${CMAKE_CURRENT_BINARY_DIR}/web_assets.txt")
set(_web_bundle "${CMAKE_CURRENT_BINARY_DIR}/web/app.js")
set(_web_files "")
if(SOMKB_WITH_WEB_PAGE)
  if(NOT EXISTS "${_three}/build/three.module.js" OR NOT EXISTS "${_esbuild}")
    message(FATAL_ERROR "three.js or esbuild is missing from ${_web}/node_modules: run tools/bootstrap "
      "(it runs npm ci in tools/web), or configure with -DSOMKB_WITH_WEB_PAGE=OFF to build "
      "somkb without its map page")
  endif()
  # The page's module with what it imports from three.js and its addons,
  # tree-shaken; the licence comments stay (at the end of the file).
  file(GLOB _three_addons "${_three}/examples/jsm/controls/*.js" "${_three}/examples/jsm/loaders/*.js"
       "${_three}/examples/jsm/renderers/*.js" "${_three}/examples/jsm/utils/*.js")
  add_custom_command(
    OUTPUT "${_web_bundle}"
    COMMAND "${_esbuild}" "${_web}/page/app.js" --bundle --minify --format=esm --target=es2020
            --log-level=warning "--outfile=${_web_bundle}"
    WORKING_DIRECTORY "${_web}"
    DEPENDS "${_web}/page/app.js" "${_three}/build/three.module.js" ${_three_addons} "${_web}/package-lock.json"
    COMMENT "Bundling the map page with three.js (esbuild)"
    VERBATIM)
  set(_web_assets
    "/|text/html|${_web}/page/index.html"
    "/assets/app.js|application/javascript|${_web_bundle}")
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
  SRCS kb_backend.cc repl.cc map_view.cc http_server.cc page_glb.cc
       "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc"
  DEPS somkb::server_core somkb::reason
  PRIVATE_DEPS ${SOMKB_READLINE_LIBRARY} PkgConfig::HTTPLIB PkgConfig::SOMKB_PNG PkgConfig::SOMKB_JPEG)
